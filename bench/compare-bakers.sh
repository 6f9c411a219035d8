#!/usr/bin/env bash
# lumo bake against Filament's cmgen on the same 1024×512 input: CPU time
# (user + sys), wall time and peak memory from /usr/bin/time -v, and the
# error of each tool's mips against the ground truth of its own filter
# (`lumo bake-check`, see crates/lumo-cli/src/bake_check.rs).
#
#   bench/compare-bakers.sh [MAP] [RUNS]     MAP: a CC0 map of
#                                            /work/shared/assets/envmaps (sunrise)
#
# cmgen comes from Debian's libfilament-tools, installed here at run time
# (apt-get, as root); nothing of it is committed. Its runs:
#   - the issue's command, `cmgen --size=256 --ibl-ld=DIR INPUT.hdr`
#     (5 levels 256²…16², 1024…8192 samples, 8-bit PNG faces), for time;
#   - the same with `--format=exr`, whose half-float faces the error is
#     measured on (PNG faces are display-referred and clipped at 1).
# lumo's runs: `lumo bake INPUT -o X.ktx2` (256², the full 9-mip chain, SH9,
# 64² DFG table, RGBA16F) and `--mips 5 --mapping filament` (cmgen's levels
# and roughness per level, so that the errors compare mip for mip).
# Timings are the median of RUNS runs, the tools taking turns.
set -euo pipefail

MAP=${1:-sunrise}
RUNS=${2:-3}
ASSETS=${ASSETS:-/work/shared/assets/envmaps}
WORK=${WORK:-/tmp/lumo-compare-bakers}
ROOT=$(cd "$(dirname "$0")/.." && pwd)

say() { printf '%s\n' "$*" >&2; }

# ---------------------------------------------------------------- tools
if ! command -v cmgen >/dev/null; then
    say "installing cmgen (Debian package libfilament-tools)"
    apt-get update -qq >/dev/null
    if ! DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libfilament-tools >/dev/null; then
        say "libfilament-tools is not installable here; packages that mention filament or cmgen:"
        apt-cache search filament >&2 || true
        apt-cache search cmgen >&2 || true
        exit 1
    fi
fi
if [ ! -x /usr/bin/time ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq time >/dev/null
fi
CMGEN_VERSION=$(dpkg-query -W -f='${Version}' libfilament-tools 2>/dev/null || echo unknown)

(cd "$ROOT" && cargo build --release -q -p lumo-cli)
LUMO="$ROOT/target/release/lumo"

# ---------------------------------------------------------------- input
rm -rf "$WORK"
mkdir -p "$WORK"
SRC="$ASSETS/$MAP.hdr"
[ -f "$SRC" ] || { say "$SRC: no such map"; exit 1; }
# Both tools read the same Radiance file. The CC0 maps are stored at
# 1024×512 already; any other size would be refused rather than resampled
# behind the reader's back.
DIMS=$("$LUMO" info "$SRC" | awk '/^size/ {print $2 "x" $4}')
[ "$DIMS" = "1024x512" ] || { say "$SRC is $DIMS, expected 1024x512"; exit 1; }
cp "$SRC" "$WORK/input.hdr"
INPUT="$WORK/input.hdr"

# ---------------------------------------------------------------- timing
# run NAME CMD...: one timed run, appends "user sys wall maxrss_kb" to NAME.t
run() {
    local name=$1
    shift
    /usr/bin/time -v -o "$WORK/$name.time" "$@" >/dev/null 2>"$WORK/$name.err" || {
        say "$name failed:"
        cat "$WORK/$name.err" >&2
        exit 1
    }
    awk -F': ' '
        /User time/ {u = $2} /System time/ {s = $2} /Maximum resident/ {m = $2}
        /Elapsed \(wall clock\)/ {n = split($2, p, ":"); w = 0; for (i = 1; i <= n; i++) w = w * 60 + p[i]}
        END {printf "%.3f %.3f %.3f %d\n", u, s, w, m}' "$WORK/$name.time" >>"$WORK/$name.t"
}

for i in $(seq "$RUNS"); do
    say "run $i/$RUNS"
    rm -rf "$WORK/cmgen-png" "$WORK/cmgen-exr"
    run cmgen cmgen --size=256 --ibl-ld="$WORK/cmgen-png" "$INPUT"
    run lumo "$LUMO" bake "$INPUT" -o "$WORK/lumo.ktx2" -q
    run cmgen-exr cmgen -q --format=exr --size=256 --ibl-ld="$WORK/cmgen-exr" "$INPUT"
    run lumo-filament "$LUMO" bake "$INPUT" -o "$WORK/lumo-filament.ktx2" --mips 5 --mapping filament -q
    run lumo-nolut "$LUMO" bake "$INPUT" -o "$WORK/lumo-nolut.ktx2" --lut-size 4 -q
done

# median NAME COLUMN (1 user, 2 sys, 3 wall, 4 rss; 5 = user + sys)
median() {
    awk -v c="$2" '{v = (c == 5) ? $1 + $2 : $c; print v}' "$WORK/$1.t" | sort -g |
        awk '{a[NR] = $1} END {m = (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2; print m}'
}

# ---------------------------------------------------------------- errors
say "errors against each filter's ground truth (lumo bake-check)"
"$LUMO" bake-check "$WORK/lumo.ktx2" >"$WORK/lumo.check"
"$LUMO" bake-check "$WORK/lumo-filament.ktx2" >"$WORK/lumo-filament.check"
"$LUMO" bake-check "$WORK/cmgen-exr/input" --mapping filament >"$WORK/cmgen.check"

# ---------------------------------------------------------------- report
cpu_cmgen=$(median cmgen 5)
echo "## $MAP.hdr (1024×512) → 256² cube, median of $RUNS runs"
echo
echo "cmgen: libfilament-tools $CMGEN_VERSION; lumo: $("$LUMO" --version); $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo
echo "| tool, configuration | CPU (user+sys) | wall | peak RSS | CPU vs cmgen |"
echo "|---|---|---|---|---|"
row() {
    local name=$1 label=$2
    local cpu wall rss
    cpu=$(median "$name" 5)
    wall=$(median "$name" 3)
    rss=$(median "$name" 4)
    local ratio="—"
    case $name in lumo*) ratio=$(awk -v a="$cpu_cmgen" -v b="$cpu" 'BEGIN {printf "%.1f× less", a / b}') ;; esac
    printf '| %s | %.2f s | %.2f s | %.0f MB | %s |\n' "$label" "$cpu" "$wall" "$(awk -v k="$rss" 'BEGIN {print k / 1024}')" "$ratio"
}
row cmgen "cmgen --size=256 --ibl-ld (5 levels, PNG faces)"
row cmgen-exr "cmgen … --format=exr (5 levels, EXR faces)"
row lumo "lumo bake (9 mips + SH9 + 64² DFG, RGBA16F KTX2)"
row lumo-filament "lumo bake --mips 5 --mapping filament (+ SH9 + DFG)"
row lumo-nolut "lumo bake --lut-size 4 (9 mips + SH9, DFG table's cost left out)"
echo
for t in cmgen lumo-filament lumo; do
    case $t in
    cmgen) echo "### cmgen (EXR faces; roughness per level r = 1 − √(1 − m/4))" ;;
    lumo-filament) echo "### lumo bake --mips 5 --mapping filament (cmgen's levels)" ;;
    lumo) echo "### lumo bake (defaults: 9 mips, r = m/8)" ;;
    esac
    echo
    grep -E '^\||^mean' "$WORK/$t.check"
    echo
done
