#!/usr/bin/env bash
# Smoke test of `icutter eval`: a few simulated strokes on the PSB, the last line's format,
# and a sane success rate. Skips (exit 77) when the PSB folder is absent.
# Usage: eval_smoke.sh ICUTTER_BINARY
set -euo pipefail
bin=$1
data=${ICUTTER_DATA:-${ICUTTER_SOURCE_DIR:-$(dirname "$0")/../..}/../shared/data}
if [ ! -d "$data/psb/off" ]; then
  echo "skipped: $data/psb not found (set ICUTTER_DATA to the shared data folder)"
  exit 77
fi
out=$("$bin" eval "$data/psb" --limit 10 -q -j2)
echo "$out"
last=$(echo "$out" | tail -n 1)
re='^psb: success=([0-9]+\.[0-9]+) medianIoU=([0-9]+\.[0-9]+) RIerr=([0-9]+\.[0-9]+) cases=10 failures=([0-9]+) balanced=([0-9]+\.[0-9]+)$'
if [[ ! $last =~ $re ]]; then
  echo "FAIL: last line has the wrong form: $last"
  exit 1
fi
success=${BASH_REMATCH[1]} failures=${BASH_REMATCH[4]}
# The first ten strokes (Human 1 and Cup 21) gave 0.5 with the defaults when this was written; a broken
# pipeline gives 0.
if ! awk -v s="$success" -v f="$failures" 'BEGIN { exit !(s >= 0.3 && s <= 1 && f == 10 - int(s * 10 + 0.5)) }'; then
  echo "FAIL: success $success with $failures failures of 10 is not sane"
  exit 1
fi
echo "ok: $last"
# The simulated user's zoom: another view gives a valid run; a zoom of 0 is refused.
zoomed=$("$bin" eval "$data/psb" --limit 10 -q -j2 --no-full --view-fill 0.25 | tail -n 1)
if [[ ! $zoomed =~ $re ]]; then
  echo "FAIL: --view-fill 0.25: last line has the wrong form: $zoomed"
  exit 1
fi
if "$bin" eval "$data/psb" --limit 10 -q --view-fill 0 >/dev/null 2>&1; then
  echo "FAIL: --view-fill 0 was accepted"
  exit 1
fi
echo "ok: --view-fill"
# The judging half: only models with (id - 1) % 20 in 4..7 (Human 5 first).
judge=$("$bin" eval "$data/psb" --limit 10 -j2 --no-full --split judge 2>&1)
if ! grep -qE '^model 5 ' <<< "$judge" || grep -qE '^model (1|2|3|4|21) ' <<< "$judge"; then
  echo "FAIL: --split judge ran other models:"; grep '^model' <<< "$judge"; exit 1
fi
if [[ ! $(tail -n 1 <<< "$judge") =~ $re ]]; then
  echo "FAIL: --split judge: last line has the wrong form"; exit 1
fi
if "$bin" eval "$data/psb" --limit 10 -q --split half >/dev/null 2>&1; then
  echo "FAIL: --split half was accepted"; exit 1
fi
echo "ok: --split"
