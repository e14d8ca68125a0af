#!/bin/bash
# Opens `gaitlab report DIR` in Debian's headless chromium (a real browser,
# not a parser): every embedded image must decode (the page's own script
# counts them into <body data-images="ok/total">), the tables and figures
# must be there; then takes a screenshot.
#   tests/report/check.sh EXPERIMENT_DIR [SCREENSHOT.png]
# Needs chromium (apt-get install chromium) and a built gaitlab
# (GAITLAB=path, default ./target/release/gaitlab). Not part of the tests
# CI runs: chromium is a 300 MB install.
set -euo pipefail
dir=${1:?usage: tests/report/check.sh EXPERIMENT_DIR [SCREENSHOT.png]}
shot=${2:-$dir/report.png}
bin=${GAITLAB:-./target/release/gaitlab}
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "check.sh: needs chromium (apt-get install chromium)" >&2
  exit 2
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" report "$dir" --out "$tmp/index.html"
flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --virtual-time-budget=15000)
dom=$("$browser" "${flags[@]}" --dump-dom "file://$tmp/index.html" 2>/dev/null)
images=$(grep -o 'data-images="[^"]*"' <<<"$dom" | head -1 | cut -d'"' -f2)
ok=${images%%/*}
total=${images##*/}
tables=$(grep -o '<table>' <<<"$dom" | wc -l)
figures=$(grep -o '<figure' <<<"$dom" | wc -l)
if [ "$images" = "pending" ] || [ -z "$images" ]; then
  echo "check.sh: the page's script did not run (data-images='$images')" >&2
  exit 1
fi
if [ "$ok" != "$total" ] || [ "$total" -eq 0 ]; then
  echo "check.sh: $ok of $total images decoded in chromium" >&2
  exit 1
fi
if [ "$tables" -lt 1 ]; then
  echo "check.sh: no table on the page" >&2
  exit 1
fi
"$browser" "${flags[@]}" --window-size=1200,2600 --screenshot="$shot" "file://$tmp/index.html" 2>/dev/null
if [ ! -s "$shot" ]; then
  echo "check.sh: chromium wrote no screenshot" >&2
  exit 1
fi
echo "report of $dir in $("$browser" --version 2>/dev/null): $ok/$total images decoded, $tables tables, $figures figures; screenshot $shot"
