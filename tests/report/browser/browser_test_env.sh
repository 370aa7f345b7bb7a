# Sourced by the run_*_page_test.sh scripts: skip() (exit 77, or fail under
# CI=true), and $chromium, checked with node and puppeteer-core in $tools.
skip() {
  if [ "${CI:-}" = true ]; then echo "FAIL (CI=true, so no skip): $1"; exit 1; fi
  echo "SKIP: $1"; exit 77
}
chromium=${TRYON_CHROMIUM:-$(command -v chromium-headless-shell || command -v chromium || true)}
[ -n "$chromium" ] || skip "no chromium-headless-shell or chromium (bash .ci/deps installs it)"
command -v node >/dev/null || skip "no node (bash .ci/deps installs it)"
[ -f "$tools/node_modules/puppeteer-core/package.json" ] || skip "puppeteer-core is not in $tools (bash .ci/deps installs it)"
export TRYON_CHROMIUM=$chromium NODE_PATH="$tools/node_modules"
