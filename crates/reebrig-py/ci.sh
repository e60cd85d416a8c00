#!/usr/bin/env bash
# CI of the Python package: a fresh virtual environment, `pip install` of
# crates/reebrig-py (the README's command), then its pytest suite, among it
# the comparison with the CLI on the shared meshes and the batch on a local
# Ray.
#
# Usage: crates/reebrig-py/ci.sh MESH_DIR REEBRIG_BIN
#   MESH_DIR     the shared meshes (the folder holding MANIFEST.tsv)
#   REEBRIG_BIN  the CLI built by `cargo build --release` (target/release/reebrig)
# Environment: CARGO_TARGET_DIR (default: the root's target/, so that the
# release dependencies `cargo build --release` built there are reused);
# PYTHON (default: python3, 3.9 or later).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mesh_dir="$(cd "${1:?usage: ci.sh MESH_DIR REEBRIG_BIN}" && pwd)"
bin="$(cd "$(dirname "${2:?usage: ci.sh MESH_DIR REEBRIG_BIN}")" && pwd)/$(basename "$2")"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

venv="$(mktemp -d)/venv"
trap 'rm -rf "$(dirname "$venv")"' EXIT
"${PYTHON:-python3}" -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
echo "== pip install ./crates/reebrig-py"
"$venv/bin/pip" install --quiet "$here"
echo "== test dependencies"
"$venv/bin/pip" install --quiet pytest "ray[data]" pyarrow trimesh matplotlib

echo "== pytest (shared meshes: $mesh_dir)"
# Run from the tests' folder so that `import reebrig` is the installed package.
cd "$here/tests"
REEBRIG_SHARED_MESHES="$mesh_dir" REEBRIG_BIN="$bin" "$venv/bin/python" -m pytest -q -p no:cacheprovider .

echo "== the example script"
out="$(dirname "$venv")/skeleton.png"
first_mesh="$(ls "$mesh_dir"/*.obj | head -n 1)"
"$venv/bin/python" "$here/examples/rig_and_draw.py" "$first_mesh" -o "$out"
test -s "$out"
