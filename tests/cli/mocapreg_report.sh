#!/usr/bin/env bash
# The HTML report in a real browser: `register --report`, `evaluate --report` and `report` write
# pages that open offline in Debian's Chromium (web/test/report_test.js: no console error, the
# body drawn, a row per marker, click and hover); a bad result gives a clear error and no page.
# Skipped (exit 77) without Node.js, Chromium or web/node_modules.
# Usage: mocapreg_report.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$1/mocapreg" src=$2
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
if ! command -v node > /dev/null || [ ! -x /usr/bin/chromium ] ||
   [ ! -f "$src/web/node_modules/playwright-core/package.json" ]; then
  echo "SKIP: the report test needs node, Debian's chromium and web/node_modules (scripts/install-deps)"
  exit 77
fi

"$bin" demo --vertices 4000 --keep "$work/demo" -q > /dev/null 2>&1 || fail "demo"
case=$work/demo/body_175
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --frame 2 -q -o "$work/r.json" --report "$work/r.html" 2> "$work/log" || { cat "$work/log"; fail "register --report"; }
grep -q '"fitted_position"' "$work/r.json" || fail "RESULT.json has no fitted positions"
"$bin" evaluate "$work/r.json" --truth "$case/truth.json" --mesh "$case/body.obj" \
  --report "$work/e.html" > /dev/null || fail "evaluate --report"
"$bin" report "$work/r.json" --mesh "$case/body.obj" -o "$work/rr.html" 2> /dev/null || fail "report"
for page in r e rr; do
  [ -s "$work/$page.html" ] || fail "$page.html not written"
  ! grep -q 'src="http\|href="http' "$work/$page.html" || fail "$page.html loads something off the page"
done
grep -q '"error_mm":' "$work/e.html" || fail "evaluate's page has no errors"
node "$src/web/test/report_test.js" "$work/e.html" 41 "$1/report_test.png" || fail "e.html in Chromium"
node "$src/web/test/report_test.js" "$work/rr.html" 41 || fail "rr.html in Chromium"
# Several frames fused: the page has each frame's own placements and a slider.
"$bin" register --mesh "$case/body.obj" --markers "$case/trial.c3d" --priors "$case/priors.json" \
  --frames 6:18:3 -q -o "$work/f.json" --report "$work/f.html" || fail "register --frames --report"
node "$src/web/test/report_test.js" "$work/f.html" 41 | grep -q "41 markers, 4 frames" || fail "f.html: no slider over the 4 frames"
# The same slider from the saved RESULT.json, which keeps each frame's own placements.
"$bin" report "$work/f.json" --mesh "$case/body.obj" -o "$work/fr.html" 2> /dev/null || fail "report of f.json"
node "$src/web/test/report_test.js" "$work/fr.html" 41 | grep -q "41 markers, 4 frames" || fail "fr.html: no slider over the 4 frames"
# The proposed priors, to check before use.
"$bin" priors --mesh "$case/body.obj" -o "$work/p.json" --report "$work/p.html" 2> /dev/null || fail "priors --report"
grep -q "up +Y (detected), front +Z (detected)" "$work/p.html" || fail "the priors page does not say the axes"
node "$src/web/test/report_test.js" "$work/p.html" 41 || fail "p.html in Chromium"

# A result that names a vertex the mesh lacks: exit 2, the file named, nothing written.
sed 's/"vertex": [0-9]*/"vertex": 99999999/' "$work/r.json" > "$work/bad.json"
"$bin" report "$work/bad.json" --mesh "$case/body.obj" -o "$work/bad.html" 2> "$work/err"
[ $? = 2 ] || fail "a bad vertex did not exit 2"
grep -q "bad.html: marker .* vertex 99999999" "$work/err" || { cat "$work/err"; fail "the error does not say what is wrong"; }
[ ! -e "$work/bad.html" ] || fail "a page was written for a bad result"
echo "mocapreg report: ok"
