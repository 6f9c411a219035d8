#!/usr/bin/env bash
# Build lumo's browser viewer (crates/lumo-web) into web/dist: lumo_web.wasm,
# its wasm-bindgen glue lumo_web.js, index.html and worker.js (the bake's
# Web Worker, which loads the same wasm) — static files any
# server can serve (web/serve.sh). Needs the wasm32 target, clang (zstd's C
# code for wasm32) and wasm-bindgen-cli at the version of the wasm-bindgen
# crate in Cargo.lock:
#   rustup target add wasm32-unknown-unknown
#   apt-get install clang llvm
#   cargo install wasm-bindgen-cli --version "$(bash web/build.sh --bindgen-version)"
set -euo pipefail
cd "$(dirname "$0")/.."
bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock
}
if [ "${1:-}" = "--bindgen-version" ]; then
  bindgen_version
  exit 0
fi
want=$(bindgen_version)
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  echo "web/build.sh: wasm-bindgen-cli $want is needed (found: ${have:-none}); cargo install wasm-bindgen-cli --version $want" >&2
  exit 1
fi
profile=${LUMO_WEB_PROFILE:-release}
cargo build -p lumo-web --target wasm32-unknown-unknown --profile "$profile"
dir=$profile
[ "$profile" = dev ] && dir=debug
rm -rf web/dist
wasm-bindgen --target web --no-typescript --out-dir web/dist "target/wasm32-unknown-unknown/$dir/lumo_web.wasm"
cp web/index.html web/worker.js web/dist/
bytes=$(stat -c %s web/dist/lumo_web_bg.wasm)
gz=$(gzip -9 -c web/dist/lumo_web_bg.wasm | wc -c)
echo "web/dist: lumo_web_bg.wasm $((bytes / 1024)) KiB ($((gz / 1024)) KiB gzip -9); serve it with: bash web/serve.sh"
