#!/usr/bin/env bash
# Fuzz every loader for SECONDS each (default 60): `fuzz/run.sh [SECONDS] [TARGET...]`.
#
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`).
# Each target starts from its seed corpus (fuzz/seeds/T, checked in) and
# every input that ever failed (fuzz/regressions/T, checked in), and grows
# its working corpus in fuzz/work/T (ignored by git). Limits as the policy
# (crates/lumo-io/src/limits.rs) states them: 4 GiB of memory, 10 s per
# input. A crash, timeout or out-of-memory leaves its input in
# fuzz/artifacts/T and makes the script exit non-zero at the end: copy it
# to fuzz/regressions/T, fix the loader, and the stable test
# crates/lumo-io/tests/fuzz_corpus.rs replays it from then on.
#
# Prints per target: the seconds fuzzed, executions, corpus size, and the
# verdict; docs/reliability.md records the totals.
set -uo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
shift || true
all=(hdr exr ktx2 ktx1 png_mask scene_toml sh_json lights_json gltf)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
jobs="${FUZZ_JOBS:-1}"

cargo +nightly fuzz build -O >/dev/null 2>&1 || { cargo +nightly fuzz build -O; exit 2; }

failed=0
for t in "${targets[@]}"; do
  mkdir -p "work/$t" "seeds/$t" "regressions/$t" "artifacts/$t"
  extra=()
  [ -f "dict/$t.dict" ] && extra+=("-dict=dict/$t.dict")
  [ "$jobs" -gt 1 ] && extra+=("-jobs=$jobs" "-workers=$jobs")
  log="work/$t.log"
  start=$(date +%s)
  cargo +nightly fuzz run -O "$t" "work/$t" "seeds/$t" "regressions/$t" -- \
    -max_total_time="$seconds" -rss_limit_mb=4096 -malloc_limit_mb=4096 -timeout=10 \
    -max_len=1048576 -print_final_stats=1 \
    -artifact_prefix="artifacts/$t/" "${extra[@]}" >"$log" 2>&1
  rc=$?
  took=$(( $(date +%s) - start ))
  execs=$(grep -E 'stat::number_of_executed_units' "$log" | awk '{s+=$2} END {print s+0}')
  corpus=$(ls "work/$t" | wc -l)
  if [ $rc -eq 0 ]; then
    verdict="ok"
  else
    verdict="FAILED (rc $rc): $(grep -m1 -E '^==[0-9]+==|deadly signal|panicked|out-of-memory|timeout' "$log" | cut -c1-160)"
    failed=1
  fi
  printf 'fuzz %-12s %5ss %10s execs  corpus %5s  %s\n' "$t" "$took" "$execs" "$corpus" "$verdict"
done
exit $failed
