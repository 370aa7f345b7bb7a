// Screenshots of a report.html for docs/report.md (not a test):
//   NODE_PATH=/opt/tryon-tools/node_modules node tests/report/browser/screenshots.cjs out/demo/report.html docs/img
// writes report_banner_1280.png (the top of the page), report_viewer_1280.png
// (the 3D view at the frame with the most raw violations), report_plots_1280.png
// and report_top_400.png.
'use strict';
const path = require('path');
const { openPage } = require('./browser_checks.cjs');

(async () => {
  const [pagePath, outDir] = process.argv.slice(2);
  const { browser, page } = await openPage('file://' + path.resolve(pagePath));
  await page.setViewport({ width: 1280, height: 800 });
  await page.evaluate(() => window.tryonViewer.ready);
  await page.screenshot({ path: path.join(outDir, 'report_banner_1280.png') });
  const raw = await page.evaluate(() => {
    const rows = Array.from(document.querySelectorAll('#events details tr[data-frame]'));
    return rows.length ? Number(rows[0].dataset.frame) : null;
  });
  if (raw !== null) await page.evaluate((k) => window.tryonViewer.showFrame(k, false), raw);
  await page.$eval('#viewer', (e) => e.scrollIntoView());
  await page.screenshot({ path: path.join(outDir, 'report_viewer_1280.png') });
  await page.$eval('#frames', (e) => e.scrollIntoView());
  await page.screenshot({ path: path.join(outDir, 'report_plots_1280.png') });
  await page.setViewport({ width: 400, height: 800 });
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: path.join(outDir, 'report_top_400.png') });
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
