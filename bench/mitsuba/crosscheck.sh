#!/usr/bin/env bash
# Same scene in lumo (`--mode reference`) and Mitsuba 3: renders the one-sphere
# scene with both at $SPP spp and prints compare.py's JSON for each case.
#
#   bash bench/mitsuba/install.sh            # once
#   bash bench/mitsuba/crosscheck.sh [ENV.exr ...]
#
# Environment: LUMO (binary, default target/release/lumo), LUMO_MITSUBA_VENV,
# DRJIT_LIBLLVM_PATH (default: the one install.sh unpacks), SPP (1024),
# OUT (folder for images and scenes, default /tmp/lumo-mitsuba-crosscheck),
# CASES (default "lambert ggx:0.2 ggx:0.2:smith-separable mirror").
set -euo pipefail

HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
VENV="${LUMO_MITSUBA_VENV:-/tmp/lumo-mitsuba}"
PY="$VENV/bin/python"
LUMO="${LUMO:-$ROOT/target/release/lumo}"
SPP="${SPP:-1024}"
OUT="${OUT:-/tmp/lumo-mitsuba-crosscheck}"
CASES="${CASES:-lambert ggx:0.2 ggx:0.2:smith-separable mirror}"
if [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
    DRJIT_LIBLLVM_PATH="$(find "$VENV/llvm" -name 'libLLVM*.so*' -type f | sort | head -n 1)"
    export DRJIT_LIBLLVM_PATH
fi
[ "$#" -gt 0 ] || set -- /work/shared/assets/envmaps/studio.exr /work/shared/assets/envmaps/sunrise.exr
mkdir -p "$OUT"

for env in "$@"; do
    name="$(basename "${env%.*}")"
    for case in $CASES; do
        IFS=: read -r mat alpha shadowing <<<"$case"
        alpha="${alpha:-0.2}"
        tag="${name}_${mat}${shadowing:+_$shadowing}"
        "$PY" "$HERE/lumo_scene.py" --env "$env" --material "$mat" --alpha "$alpha" \
            ${shadowing:+--shadowing "$shadowing"} -o "$OUT/$tag.toml"
        "$LUMO" render --scene "$OUT/$tag.toml" --mode reference --spp "$SPP" -o "$OUT/$tag.lumo.exr" 2>"$OUT/$tag.lumo.log"
        mts="$OUT/${name}_${mat}.mitsuba.exr"   # Mitsuba's G is separable Smith either way
        [ -f "$mts" ] || "$PY" "$HERE/sphere.py" --env "$env" --material "$mat" --alpha "$alpha" \
            --spp "$SPP" --seed 0 --output "$mts" >"$OUT/${name}_${mat}.mitsuba.json"
        echo "== $tag (lumo: $(tail -n 1 "$OUT/$tag.lumo.log" | grep -o '[0-9.]* s)' || true); mitsuba: $(grep -o '"seconds": [0-9.]*' "$OUT/${name}_${mat}.mitsuba.json"))"
        "$PY" "$HERE/compare.py" "$OUT/$tag.lumo.exr" "$mts"
    done
done
