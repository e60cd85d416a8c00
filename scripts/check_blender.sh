#!/usr/bin/env bash
# Imports every GLB of a folder in headless Blender and checks the armature,
# the vertex groups and a posed bone (scripts/blender_check.py).
# Usage: scripts/check_blender.sh DIR
# Needs Debian's Blender (apt-get install -y blender python3-numpy, about
# 60 s and 780 MB): kept out of the default CI path for that reason.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir="${1:?usage: check_blender.sh DIR_WITH_GLBS}"
command -v blender >/dev/null || { echo "check_blender: blender is not installed" >&2; exit 1; }
mapfile -t files < <(find "$dir" -maxdepth 1 -name '*.glb' -type f | sort)
if [ "${#files[@]}" -eq 0 ]; then
  echo "check_blender: no .glb in $dir" >&2
  exit 1
fi
# --python-exit-code 1: without it Blender exits 0 even when the script fails.
blender -b --factory-startup --python-exit-code 1 \
  --python "$here/blender_check.py" -- "${files[@]}" 2>&1 \
  | grep -v -e '^Read prefs' -e '^Blender quit' -e 'start creating Blender stuff' -e 'import finished' \
    -e 'parsing bvh' -e 'importing to blender' -e '^[0-9.]*$' -e '^$'
exit "${PIPESTATUS[0]}"
