#!/usr/bin/env bash
# The studio in a real browser: starts `reebrig serve` on a free port of
# localhost, runs scripts/studio_browser.mjs (playwright-core driving
# Debian's chromium) on the fox and a 50k-vertex mesh, then stops the server
# with SIGINT (Ctrl+C) and checks that it exits 0.
# Usage: scripts/check_studio.sh REEBRIG_BIN SHARED_DIR [SHOTS_DIR]
#   SHARED_DIR holds rigged/fox.obj and meshes/tosca_michael0.off;
#   SHOTS_DIR (default: a temporary folder) receives the screenshots.
# Installs chromium (apt-get) and the pinned npm packages (npm ci) when
# missing. About a minute once they are installed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${1:?usage: check_studio.sh REEBRIG_BIN SHARED_DIR [SHOTS_DIR]}"
shared="${2:?usage: check_studio.sh REEBRIG_BIN SHARED_DIR [SHOTS_DIR]}"
work="$(mktemp -d)"
shots="${3:-$work}"
mkdir -p "$shots"
fox="$shared/rigged/fox.obj"
large="$shared/meshes/tosca_michael0.off"
for f in "$fox" "$large"; do
  [ -f "$f" ] || { echo "check_studio: $f not found" >&2; exit 1; }
done
if [ ! -x /usr/bin/chromium ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq chromium >/dev/null
fi
if [ ! -d "$here/node_modules/playwright-core" ] || [ ! -d "$here/node_modules/gltf-validator" ]; then
  npm ci --prefix "$here" --no-audit --no-fund >/dev/null
fi

"$bin" serve --port 0 >"$work/serve.out" 2>"$work/serve.err" &
server=$!
cleanup() {
  kill "$server" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
url=""
for _ in $(seq 100); do
  url="$(grep -o 'http://[^ ]*' "$work/serve.out" || true)"
  [ -n "$url" ] && break
  sleep 0.1
done
[ -n "$url" ] || { echo "check_studio: the server did not start" >&2; cat "$work/serve.err" >&2; exit 1; }

status=0
node "$here/studio_browser.mjs" "$url" "$fox" "$large" "$shots" || status=1

# Ctrl+C: the server stops cleanly (exit 0).
kill -INT "$server"
code=0
wait "$server" || code=$?
if [ "$code" -ne 0 ]; then
  echo "check_studio: the server exited $code after SIGINT" >&2
  status=1
else
  echo "check_studio: the server stopped cleanly on SIGINT"
fi
trap 'rm -rf "$work"' EXIT
exit $status
