#!/usr/bin/env bash
# ctest "report: report.html in headless Chromium": builds the quick demo's
# page and runs report_page_test.cjs on it (issue 22). Skips (exit 77) when
# Chromium, Node.js or puppeteer-core is missing, or tryon was built without
# its viewer; under CI=true each of those fails instead.
# Usage: run_report_page_test.sh TRYON NODE_TOOLS_DIR OUT_DIR
set -euo pipefail
tryon=$1 tools=$2 out=$3
here=$(cd "$(dirname "$0")" && pwd)
source "$here/browser_test_env.sh"
rm -rf "$out"
"$tryon" --quiet demo --quick --out "$out"
if grep -q "built without its viewer" "$out/report.html"; then skip "tryon was built without the viewer (no esbuild or three.js)"; fi
mkdir -p "$out/screenshots"
node "$here/report_page_test.cjs" "$out/report.html" "$out/screenshots"
