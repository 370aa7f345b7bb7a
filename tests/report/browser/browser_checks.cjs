// What the page tests share: headless Chromium (Debian's
// chromium-headless-shell, software WebGL) with console errors collected,
// named checks, the overflow check at a window width, and the exit status.
'use strict';
const puppeteer = require('puppeteer-core');

const failures = [];

function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}

// A browser and a 1,280 x 900 page at `url`; errors collects console errors and page exceptions.
async function openPage(url) {
  const browser = await puppeteer.launch({
    executablePath: process.env.TRYON_CHROMIUM || '/usr/bin/chromium-headless-shell',
    headless: 'shell',
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const page = await browser.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.setViewport({ width: 1280, height: 900 });
  await page.goto(url, { waitUntil: 'load' });
  return { browser, page, errors };
}

// The window `width` px wide: the page must not scroll sideways.
async function checkNoOverflow(page, width) {
  await page.setViewport({ width, height: 900 });
  await new Promise((r) => setTimeout(r, 200));
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  check(overflow <= 0, `no horizontal overflow at ${width} px (${overflow} px)`);
}

function checkNoErrors(errors) {
  check(errors.length === 0, `no console errors${errors.length ? ': ' + errors.join(' | ') : ''}`);
}

// Runs main() and exits 1 if a check failed or it threw.
function run(main) {
  main().then(() => {
    if (failures.length) { console.log(`${failures.length} check(s) failed`); process.exit(1); }
    console.log('all checks passed');
  }, (e) => { console.error(e); process.exit(1); });
}

module.exports = { check, openPage, checkNoOverflow, checkNoErrors, run };
