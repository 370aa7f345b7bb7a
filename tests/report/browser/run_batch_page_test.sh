#!/usr/bin/env bash
# ctest "report: the batch report.html in headless Chromium": the example
# batch (data/examples/batch.json) with contact handling off, so that the
# arms_down jobs penetrate, run and reported, then batch_page_test.cjs on its
# page. Skips (exit 77) like run_report_page_test.sh; fails instead under CI=true.
# Usage: run_batch_page_test.sh TRYON NODE_TOOLS_DIR SOURCE_DIR OUT_DIR
set -euo pipefail
tryon=$1 tools=$2 source=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
source "$here/browser_test_env.sh"
rm -rf "$out"
mkdir -p "$out"
cp "$source/data/examples/"*.bvh "$out/" 2>/dev/null || true
# The example manifest with the contact handling off (raw verdicts).
sed 's|"verify": {"allow_contact": false, "clearance_threshold": 0}|"verify": {"allow_contact": false, "clearance_threshold": 0}, "animate": {"verify": {"contact_response": "off", "continuous": "off"}, "rig": {"contact": "off"}}|' \
  "$source/data/examples/batch.json" > "$out/batch.json"
grep -q '"contact_response": "off"' "$out/batch.json" || { echo "could not switch the contact handling off in the manifest"; exit 1; }
"$tryon" --quiet batch plan "$out/batch.json" -o "$out/run"
"$tryon" --quiet batch run "$out/run" --jobs 2
rc=0
"$tryon" --quiet batch report "$out/run" || rc=$?
[ "$rc" -eq 3 ] || { echo "batch report exited $rc, expected 3 (penetrating jobs)"; exit 1; }
node "$here/batch_page_test.cjs" "$out/run"
