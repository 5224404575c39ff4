#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan) and runs each for SECONDS
# (default 30), one after another, on a working copy of its seed corpus fuzz/corpus/<target>.
# Findings are written to BUILD/fuzz-artifacts/<target>/; the script fails if any target
# finds one. Usage: scripts/fuzz.sh [seconds] [build-dir]     (default: 30, build-fuzz)
# ICUTTER_FUZZ_TARGETS="obj ply" picks targets (default: obj off ply stl cutfile pipeline serve).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-30}
BUILD_DIR=${2:-build-fuzz}
read -r -a TARGETS <<< "${ICUTTER_FUZZ_TARGETS:-obj off ply stl cutfile pipeline serve}"

mkdir -p "$BUILD_DIR"
CC=${FUZZ_CC:-clang} CXX=${FUZZ_CXX:-clang++} cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DICUTTER_FUZZ=ON -DICUTTER_BUILD_TESTS=OFF > "$BUILD_DIR/configure.log" 2>&1 ||
  { cat "$BUILD_DIR/configure.log"; exit 1; }
cmake --build "$BUILD_DIR" -j2 --target "${TARGETS[@]/#/fuzz_}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for target in "${TARGETS[@]}"; do
  corpus=$BUILD_DIR/fuzz-corpus/$target
  artifacts=$BUILD_DIR/fuzz-artifacts/$target
  mkdir -p "$corpus" "$artifacts"
  cp -n fuzz/corpus/"$target"/* "$corpus"/ 2> /dev/null || true
  max_len=4096
  [ "$target" = pipeline ] && max_len=16384
  [ "$target" = serve ] && max_len=8192
  echo "fuzz: $target for ${SECONDS_EACH}s"
  if ! nice -n 10 "$BUILD_DIR/fuzz/fuzz_$target" -max_total_time="$SECONDS_EACH" -max_len=$max_len -timeout=20 \
    -rss_limit_mb=3000 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" \
    > "$BUILD_DIR/fuzz-$target.log" 2>&1; then
    failed+=("$target")
    tail -40 "$BUILD_DIR/fuzz-$target.log"
  fi
  grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$BUILD_DIR/fuzz-$target.log" | tail -2 || true
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]} (see $BUILD_DIR/fuzz-artifacts/)"
  exit 1
fi
echo "fuzz: ${TARGETS[*]}: no findings in ${SECONDS_EACH}s each"
