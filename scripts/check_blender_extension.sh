#!/usr/bin/env bash
# CI of the Blender extension: builds it (scripts/build-blender-extension),
# installs Blender 4.5 as a Python module (bpy 4.5.18, about 1 GB, into a
# virtual environment of its own, kept in a cache folder), then runs
# scripts/blender_extension_test.py headless: the extension installed from
# its zip, both operators on shared meshes against the CLI, errors, undo,
# and the two renders of docs/blender.md.
#
# Usage: scripts/check_blender_extension.sh MESH_DIR REEBRIG_BIN [--write-docs]
#   MESH_DIR     the shared meshes (../shared/rigged is read beside it)
#   REEBRIG_BIN  the CLI built by `cargo build --release`
#   --write-docs copy the renders to docs/img/ (else they stay in a temp dir)
# Environment: REEBRIG_BPY_VENV (default: ~/.cache/reebrig/bpy-4.5.18);
# PYTHON311 (default: python3.11, what bpy 4.5 needs).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
mesh_dir="$(cd "${1:?usage: check_blender_extension.sh MESH_DIR REEBRIG_BIN [--write-docs]}" && pwd)"
rigged_dir="$(cd "$mesh_dir/../rigged" && pwd)"
bin="$(cd "$(dirname "${2:?usage: check_blender_extension.sh MESH_DIR REEBRIG_BIN}")" && pwd)/$(basename "$2")"
write_docs="${3:-}"

cd "$root"
echo "== build the extension"
scripts/build-blender-extension
zip="$(ls dist/reebrig-blender-*.zip | head -n 1)"

venv="${REEBRIG_BPY_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/reebrig/bpy-4.5.18}"
if ! "$venv/bin/python" -c "import bpy" >/dev/null 2>&1; then
    echo "== bpy 4.5.18 into $venv"
    "${PYTHON311:-python3.11}" -m venv "$venv"
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet "bpy==4.5.18"
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "== the extension in Blender $("$venv/bin/python" -c 'import bpy; print(bpy.app.version_string)' 2>/dev/null | tail -n 1)"
# A user folder of its own: the extension is installed there, not in ~/.config.
BLENDER_USER_RESOURCES="$tmp/user" "$venv/bin/python" "$here/blender_extension_test.py" \
    "$zip" "$rigged_dir" "$mesh_dir" "$bin" "$tmp/renders"
if [ "$write_docs" = "--write-docs" ]; then
    mkdir -p docs/img
    cp "$tmp/renders"/blender-fox-*.png docs/img/
    echo "renders written to docs/img/"
fi
