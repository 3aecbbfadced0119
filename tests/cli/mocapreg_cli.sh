#!/usr/bin/env bash
# mocapreg end to end on a small generated case: demo, register, evaluate, info, and clean
# failures (exit 2, one line naming the file, no output left behind) on bad input.
# Usage: mocapreg_cli.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$1/mocapreg"
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The demo writes its cases where asked and prints the per-pose table.
"$bin" demo --vertices 4000 --keep "$work/demo" -q > "$work/demo.txt" 2>&1 || { cat "$work/demo.txt"; fail "demo"; }
for row in rest arms_raised walk arms_down crouch "walk, 3 missing" "walk, 12 frames fused" "walk, 1.90 m" all left_foot; do
  grep -q "^$row " "$work/demo.txt" || fail "demo table has no row '$row'"
done
case=$work/demo/body_175
for f in body.obj trial.c3d priors.json truth.json skeleton.asf motion.amc result_0.json; do
  [ -s "$case/$f" ] || fail "demo did not write $f"
done

# register: all 41 markers, positions, steps; the PLY has the mesh and two points per marker.
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --frame 2 -o "$work/r.json" --export-ply "$work/r.ply" --export-glb "$work/r.glb" 2> "$work/log" ||
  { cat "$work/log"; fail "register"; }
[ "$(head -c 4 "$work/r.glb")" = glTF ] || fail "--export-glb did not write a glTF binary"
"$bin" info "$work/r.glb" 2>&1 | grep -q "LELB vertex" || fail "the glTF scene lacks a sphere per marker"
[ "$(grep -c '"prior_vertex"' "$work/r.json")" = 41 ] || fail "RESULT.json does not list 41 markers"
grep -q '"position"' "$work/r.json" && grep -q '"timing_s"' "$work/r.json" || fail "RESULT.json fields"
grep -q '"frame": 2' "$work/r.json" || fail "RESULT.json frame"
grep -q "step 1/" "$work/log" || fail "no progress on stderr"
head -c 3 "$work/r.ply" | grep -q ply || fail "PLY header"
# --frame auto and the skeleton path.
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --skeleton "$case/skeleton.asf" --motion "$case/motion.amc" -q -o "$work/auto.json" || fail "register --frame auto with skeleton"
grep -q '"frame_choice": "auto"' "$work/auto.json" || fail "frame auto not recorded"

# Several frames fused: spread and frame counts per marker; the articulated method's confidence.
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --frames 6:18:3 --method articulated -q -o "$work/fused.json" || fail "register --frames"
grep -q '"spread_mm"' "$work/fused.json" && grep -q '"frames": \[' "$work/fused.json" || fail "fused fields"
grep -q '"confidence"' "$work/fused.json" && grep -q '"trusted"' "$work/fused.json" || fail "confidence"
# --frames auto:N: three diverse poses of the demo trial, with the skeleton.
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --skeleton "$case/skeleton.asf" --motion "$case/motion.amc" --frames auto:3 -q -o "$work/diverse.json" \
  || fail "register --frames auto:3"
tr -d ' \n' < "$work/diverse.json" | grep -qE '"inputs":\{[^}]*"frames":\[[0-9]+,[0-9]+,[0-9]+\]' \
  || fail "--frames auto:3 did not register 3 frames"
"$bin" evaluate "$work/fused.json" --truth "$case/truth.json" --mesh "$case/body.obj" | grep -q "area under the ROC" || fail "evaluate AUC"

# evaluate: per-marker lines and the summary.
"$bin" evaluate "$work/r.json" --truth "$case/truth.json" --mesh "$case/body.obj" > "$work/eval.txt" || fail "evaluate"
grep -q "^CLAV " "$work/eval.txt" && grep -q "^all " "$work/eval.txt" || fail "evaluate output"

# info on each kind of file.
for f in trial.c3d body.obj skeleton.asf; do
  "$bin" info "$case/$f" > /dev/null || fail "info $f"
done

# Bad input: exit 2, a message naming the file, the old output untouched.
echo old > "$work/keep.json"
expect_error() {  # expect_error WHAT-IN-MESSAGE ARGS...
  local what=$1; shift
  "$bin" "$@" > /dev/null 2> "$work/err"; local rc=$?
  [ $rc = 2 ] || fail "exit $rc (expected 2) for: $* ($(cat "$work/err"))"
  [ "$(wc -l < "$work/err")" = 1 ] || fail "not one line for: $*: $(cat "$work/err")"
  grep -q -- "$what" "$work/err" || fail "message does not name '$what': $(cat "$work/err")"
  [ "$(cat "$work/keep.json")" = old ] || fail "output overwritten by a failed run: $*"
}
reg=(register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" -q -o "$work/keep.json")
head -c 700 "$case/trial.c3d" > "$work/cut.c3d"
expect_error cut.c3d register --mesh "$case/body.obj" --markers "$work/cut.c3d" --priors "$case/priors.json" -o "$work/keep.json"
echo '{"CLAV": 1, "NOSUCH": 2, "STRN": 3, "C7": 4}' > "$work/unknown.json"
expect_error NOSUCH register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$work/unknown.json" -o "$work/keep.json"
echo '{"CLAV": 1,' > "$work/broken.json"
expect_error broken.json register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$work/broken.json" -o "$work/keep.json"
echo '{"CLAV": 99999999, "STRN": 3, "C7": 4}' > "$work/range.json"
expect_error "out of range" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$work/range.json" -o "$work/keep.json"
expect_error "out of range" "${reg[@]}" --frame 99
expect_error nothere.obj register --mesh "$work/nothere.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" -o "$work/keep.json"
expect_error nope "${reg[@]}" --mesh-group nope
expect_error "selects no frame" "${reg[@]}" --frames 500:600
expect_error "frames must be" "${reg[@]}" --frames 1:x
expect_error "positive count" "${reg[@]}" --frames auto:0
printf 'v 0 0 0\nv 1 0 nan\nf 1 2 1\n' > "$work/nan.obj"
expect_error nan.obj register --mesh "$work/nan.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" -o "$work/keep.json"
expect_error motion "${reg[@]}" --skeleton "$case/skeleton.asf"
expect_error "start pull" "${reg[@]}" --start-pull 1.5
# Priors proposed from the mesh: a file register reads, and register without --priors.
"$bin" priors --mesh "$case/body.obj" -o "$work/proposed.json" 2> "$work/log" || { cat "$work/log"; fail "priors"; }
grep -q "up +Y (detected), front +Z (detected)" "$work/log" || fail "priors does not say which axes it chose"
for m in CLAV STRN C7 T10 LFWT RFWT LSHO RSHO LFHD LKNE RKNE; do
  grep -q "\"$m\"" "$work/proposed.json" || fail "no proposed prior for $m"
done
"$bin" priors --mesh "$case/body.obj" --all -o "$work/all.json" 2> /dev/null || fail "priors --all"
[ "$(grep -c '"[A-Z0-9]*": [0-9]' "$work/all.json")" = 41 ] || fail "priors --all does not write 41: $(cat "$work/all.json")"
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$work/proposed.json" -q -o "$work/p.json" || fail "register with proposed priors"
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" -o "$work/np.json" 2> "$work/log" || { cat "$work/log"; fail "register without --priors"; }
grep -q "no --priors: the paper.s 11 proposed" "$work/log" || fail "register does not say it proposed the priors"
cmp -s <(grep '"vertex"' "$work/p.json") <(grep '"vertex"' "$work/np.json") || fail "register without --priors differs from the priors file"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n' > "$work/tetra.obj"
expect_error "tetra.obj: mesh priors: not a standing humanoid" priors --mesh "$work/tetra.obj" -o "$work/keep.json"
expect_error "an axis is" priors --mesh "$case/body.obj" --up W -o "$work/keep.json"
ls "$work"/*.tmp* 2>/dev/null && fail "temporary files left behind"

# The subjects suite on the shared data (skipped without it): both methods' rows.
data="$2/../shared/data"
if [ -f "$data/mesh/makehuman/default.mhskel" ]; then
  "$bin" suite --data "$data" --half dev --trial-frames 0 --no-real -q > "$work/suite.txt" 2>&1 \
    || { cat "$work/suite.txt"; fail "suite"; }
  for row in "own rest pose  *auto" "shaped, frame by frame  *auto" "shaped, frame by frame  *paper"; do
    grep -q "^$row " "$work/suite.txt" || fail "suite table has no row '$row'"
  done
  expect_error "marker-set" suite --data "$data" --marker-set "$case/priors.json"
  expect_error "not found" suite --data "$work/nodata"
else
  echo "suite: skipped, shared data not found at $data"
fi
echo "mocapreg CLI: all checks passed"
