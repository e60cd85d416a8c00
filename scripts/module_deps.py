#!/usr/bin/env python3
"""Lists import cycles between the top-level modules of crates/reebrig/src.

A module is a top-level file `X.rs` or folder `X/`. Module Y depends on X
when Y's non-test code names `crate::X` (test code is a `tests.rs` file or
a file's `#[cfg(test)]` from that line on; comment lines are skipped). Prints the edges of every
strongly connected component of more than one module, and exits 1 if
there is any.

Usage: module_deps.py [SRC_DIR]   (default: crates/reebrig/src)
"""
import os
import re
import sys

USE = re.compile(r"\bcrate::(\w+)")


def modules(src):
    """The top-level module names and the files of each."""
    out = {}
    for name in sorted(os.listdir(src)):
        path = os.path.join(src, name)
        if name.endswith(".rs") and name != "lib.rs":
            out[name[:-3]] = [path]
        elif os.path.isdir(path):
            files = []
            for root, _, fs in os.walk(path):
                files += [os.path.join(root, f) for f in fs if f.endswith(".rs")]
            out[name] = sorted(files)
    return out


def non_test_text(path):
    """The file's text before its first `#[cfg(test)]` (none for tests.rs)."""
    if os.path.basename(path) == "tests.rs":
        return ""
    text = open(path, encoding="utf-8").read()
    cut = text.find("#[cfg(test)]")
    text = text if cut < 0 else text[:cut]
    # Doc links and comments name modules without importing them.
    return "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("//"))


def edges(mods):
    """module -> set of modules it names."""
    dep = {m: set() for m in mods}
    for m, files in mods.items():
        for f in files:
            for x in USE.findall(non_test_text(f)):
                if x in mods and x != m:
                    dep[m].add(x)
    return dep


def components(dep):
    """Strongly connected components (Tarjan), each a sorted list."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(dep[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            c = []
            while True:
                w = stack.pop()
                on.discard(w)
                c.append(w)
                if w == v:
                    break
            out.append(sorted(c))

    for v in sorted(dep):
        if v not in index:
            visit(v)
    return out


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "crates/reebrig/src"
    dep = edges(modules(src))
    cycles = [c for c in components(dep) if len(c) > 1]
    for c in cycles:
        print("cycle: " + " ".join(c))
        for a in c:
            for b in sorted(dep[a] & set(c)):
                print(f"  {a} -> {b}")
    if not cycles:
        print("no import cycles")
    return 1 if cycles else 0


if __name__ == "__main__":
    sys.exit(main())
