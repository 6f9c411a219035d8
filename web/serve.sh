#!/usr/bin/env bash
# Serve web/dist (web/build.sh's output) on http://localhost:${1:-8080}/.
# Any static server does; Python's serves .wasm as application/wasm.
set -euo pipefail
cd "$(dirname "$0")/dist"
exec python3 -m http.server "${1:-8080}" --bind 127.0.0.1
