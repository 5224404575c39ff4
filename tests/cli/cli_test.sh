#!/usr/bin/env bash
# The icutter command as a script would use it (FORMATS.md contract): outputs, exit codes
# and one-line errors. Usage: cli_test.sh ICUTTER_BINARY
set -u
BIN=$1
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
passed=0
failed=0
check() {  # check NAME CONDITION...
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $name"; fi
}
expect_exit() {  # expect_exit CODE PATTERN -- command...
  local code=$1 pattern=$2
  shift 3
  "$@" > "$DIR/out" 2> "$DIR/err"
  local got=$?
  [ "$got" -eq "$code" ] || { echo "  exit $got, wanted $code: $*"; cat "$DIR/err"; return 1; }
  [ -z "$pattern" ] || grep -qE "$pattern" "$DIR/err" || { echo "  stderr lacks /$pattern/:"; cat "$DIR/err"; return 1; }
}

# The demo writes a mesh, a cut file, labels, a result and parts.
check "demo runs" expect_exit 0 "" -- "$BIN" demo --out "$DIR/demo" --resolution 64 -q
check "demo files" test -s "$DIR/demo/demo.obj" -a -s "$DIR/demo/demo_cuts.json" -a -s "$DIR/demo/demo.seg" -a -s "$DIR/demo/parts/part_0.obj"
MESH=$DIR/demo/demo.obj
CUTS=$DIR/demo/demo_cuts.json
faces=$(grep -c '^f ' "$MESH")

check "cut with every output" expect_exit 0 "" -- "$BIN" cut "$MESH" --strokes "$CUTS" --labels "$DIR/l.seg" \
  --json "$DIR/r.json" --parts "$DIR/parts" --parts-format ply --cap -q
check "one label per input face" test "$(wc -l < "$DIR/l.seg")" -eq "$faces"
check "labels 0..k" test "$(sort -n "$DIR/l.seg" | uniq | wc -l)" -eq "$(( $(grep -c '"camera"' "$CUTS") + 1 ))"
check "result json keys" grep -q '"timings_ms"' "$DIR/r.json"
check "result json per-cut timings" grep -q '"isolines"' "$DIR/r.json"
check "ply parts" test -s "$DIR/parts/part_1.ply"
check "per-pair method" expect_exit 0 "" -- "$BIN" cut "$MESH" --strokes "$CUTS" --method naive -q

# Errors: one line "error: <what> (<file>)" and exit 1.
check "missing mesh" expect_exit 1 "^error: .*\(/nonexistent.obj\)$" -- "$BIN" cut /nonexistent.obj --strokes "$CUTS"
echo "garbage" > "$DIR/bad.obj"
check "unreadable mesh" expect_exit 1 "^error: .*bad.obj\)$" -- "$BIN" cut "$DIR/bad.obj" --strokes "$CUTS"
echo "solid x" > "$DIR/bad.xyz"
check "unknown format" expect_exit 1 "^error: " -- "$BIN" cut "$DIR/bad.xyz" --strokes "$CUTS"
echo "{ not json" > "$DIR/bad.json"
check "bad cut file" expect_exit 1 "^error: .*bad.json\)$" -- "$BIN" cut "$MESH" --strokes "$DIR/bad.json"
echo '{"camera": {"width": 100, "height": 100, "eye": [0,0,1], "target": [0,0,1], "up": [0,1,0], "fov_y_deg": 40}, "strokes": []}' > "$DIR/cam.json"
check "degenerate camera" expect_exit 1 "^error: .*camera" -- "$BIN" cut "$MESH" --strokes "$DIR/cam.json"
echo '{"camera": {"width": 100, "height": 100, "eye": [0,0,30], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40}, "strokes": [[[1,1],[5,1],[9,1]]]}' > "$DIR/miss.json"
check "stroke off the mesh" expect_exit 1 "^error: cut 1: the stroke does not cross the mesh" -- "$BIN" cut "$MESH" --strokes "$DIR/miss.json"
# A square of two triangles and a third left unwelded beside it (no soup, so not welded
# in auto mode): a refused cut says what may help.
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\nf 5 6 7\n' > "$DIR/seam.obj"
check "weld hint" expect_exit 1 "^error: cut 1: the stroke does not cross the mesh.*2 vertices lie exactly on another one.*try --weld on \(.*miss.json\)$" -- "$BIN" cut "$DIR/seam.obj" --strokes "$DIR/miss.json"
check "unwritable output" expect_exit 1 "^error: " -- "$BIN" cut "$MESH" --strokes "$CUTS" --labels /nonexistent/dir/x.seg -q
check "error is one line" test "$(wc -l < "$DIR/err")" -eq 1
truncate -s 500M "$DIR/big.obj"  # sparse: the size limit refuses it before reading
check "500 MB mesh" expect_exit 1 "^error: cannot load the mesh: .*500 MiB.*limit of 256 MiB.*--max-file-mb" -- "$BIN" cut "$DIR/big.obj" --strokes "$CUTS"
check "--max-file-mb" expect_exit 1 "limit of 1 MiB" -- "$BIN" cut "$MESH" --strokes "$CUTS" --max-file-mb 1

# Usage errors exit 2; --help exits 0 and explains.
check "no arguments" expect_exit 2 "" -- "$BIN"
check "missing --strokes" expect_exit 2 "" -- "$BIN" cut "$MESH"
check "bad method" expect_exit 2 "" -- "$BIN" cut "$MESH" --strokes "$CUTS" --method fastest
check "help" expect_exit 0 "" -- "$BIN" cut --help
check "help text" grep -q -- "--strokes" "$DIR/out"

# serve beyond loopback: a warning, and a token every route needs; --no-token refused there.
check "--no-token beyond loopback" expect_exit 2 "^error: --no-token" -- "$BIN" serve --host 0.0.0.0 --no-token
"$BIN" serve "$MESH" --host 0.0.0.0 --port 0 --no-autosave > "$DIR/serve.out" 2> "$DIR/serve.err" &
SERVE_PID=$!
for _ in $(seq 100); do grep -q "open http" "$DIR/serve.out" && break; sleep 0.1; done
url=$(grep -o 'http://[^ ]*' "$DIR/serve.out")
port=$(echo "$url" | sed -E 's|http://[^/]*:([0-9]+)/.*|\1|')
token=$(echo "$url" | sed -E 's|.*\?token=([0-9a-f]+)$|\1|')
check "serve warns beyond loopback" grep -q "warning: listening on 0.0.0.0" "$DIR/serve.err"
check "the address carries a token" test "${#token}" -eq 32
status() { curl -s -o /dev/null -w '%{http_code}' "$@"; }
check "no token: 401" test "$(status "http://127.0.0.1:$port/api/state")" = 401
check "wrong token: 401" test "$(status -H "Authorization: Bearer x$token" "http://127.0.0.1:$port/api/state")" = 401
check "bearer token: 200" test "$(status -H "Authorization: Bearer $token" "http://127.0.0.1:$port/api/state")" = 200
check "the printed address: 303" test "$(status "http://127.0.0.1:$port/?token=$token")" = 303
kill "$SERVE_PID"
wait "$SERVE_PID"
check "serve stops on SIGTERM with status 0" test $? -eq 0

echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
