#!/usr/bin/env bash
# ctest "report: report.html in headless Chromium": builds the quick demo's
# page and runs report_page_test.cjs on it (issue 22). Skips (exit 77) when
# Chromium, Node.js or puppeteer-core is missing, or tryon was built without
# its viewer; under CI=true each of those fails instead.
# Usage: run_report_page_test.sh TRYON NODE_TOOLS_DIR OUT_DIR
set -euo pipefail
tryon=$1 tools=$2 out=$3
here=$(cd "$(dirname "$0")" && pwd)
skip() {
  if [ "${CI:-}" = true ]; then echo "FAIL (CI=true, so no skip): $1"; exit 1; fi
  echo "SKIP: $1"; exit 77
}
chromium=${TRYON_CHROMIUM:-$(command -v chromium-headless-shell || command -v chromium || true)}
[ -n "$chromium" ] || skip "no chromium-headless-shell or chromium (bash .ci/deps installs it)"
command -v node >/dev/null || skip "no node (bash .ci/deps installs it)"
[ -f "$tools/node_modules/puppeteer-core/package.json" ] || skip "puppeteer-core is not in $tools (bash .ci/deps installs it)"
rm -rf "$out"
"$tryon" --quiet demo --quick --out "$out"
if grep -q "built without its viewer" "$out/report.html"; then skip "tryon was built without the viewer (no esbuild or three.js)"; fi
mkdir -p "$out/screenshots"
TRYON_CHROMIUM=$chromium NODE_PATH="$tools/node_modules" node "$here/report_page_test.cjs" "$out/report.html" "$out/screenshots"
