#!/usr/bin/env bash
# Runs the real glTF clients on every GLB of a folder:
#   the Khronos glTF validator (0 errors AND 0 warnings required) and
#   three.js GLTFLoader (a SkinnedMesh with one bone per skin joint, a posed
#   bone moves its vertices and only them).
# Usage: scripts/check_clients.sh DIR   (called from .ci/run)
# Needs node >= 20; installs the pinned npm packages with `npm ci` when
# scripts/node_modules is missing. Exits 1 if any file fails.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir="${1:?usage: check_clients.sh DIR_WITH_GLBS}"
if [ ! -d "$here/node_modules/gltf-validator" ] || [ ! -d "$here/node_modules/three" ]; then
  npm ci --prefix "$here" --no-audit --no-fund >/dev/null
fi
mapfile -t files < <(find "$dir" -maxdepth 1 -name '*.glb' -type f | sort)
if [ "${#files[@]}" -eq 0 ]; then
  echo "check_clients: no .glb in $dir" >&2
  exit 1
fi
status=0
node "$here/validate_glb.mjs" "${files[@]}" || status=1
node "$here/three_load.mjs" "${files[@]}" || status=1
echo "check_clients: ${#files[@]} file(s), $([ $status -eq 0 ] && echo OK || echo FAILED)"
exit $status
