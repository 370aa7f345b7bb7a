#!/usr/bin/env bash
# ctest "report: report.html in headless Chromium": builds the quick demo's
# page and runs report_page_test.cjs on it (issue 22). Skips (exit 77) when
# Chromium, Node.js or puppeteer-core is missing, or tryon was built without
# its viewer; under CI=true each of those fails instead.
# Usage: run_report_page_test.sh TRYON NODE_TOOLS_DIR OUT_DIR [DEMO_DIR]
# DEMO_DIR: the quick demo's folder made by ctest's fixture, read only;
# without it, without its .complete marker or when that is older than TRYON,
# the demo runs into OUT_DIR.
set -euo pipefail
tryon=$1 tools=$2 out=$3 demo=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
source "$here/browser_test_env.sh"
rm -rf "$out"
mkdir -p "$out"
if [ -z "$demo" ] || [ ! -f "$demo/.complete" ] || [ "$tryon" -nt "$demo/.complete" ]; then
  demo="$out/demo"
  "$tryon" --quiet demo --quick --out "$demo"
fi
if grep -q "built without its viewer" "$demo/report.html"; then skip "tryon was built without the viewer (no esbuild or three.js)"; fi
mkdir -p "$out/screenshots"
node "$here/report_page_test.cjs" "$demo/report.html" "$out/screenshots"
