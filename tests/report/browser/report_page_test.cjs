// report.html of `tryon demo --quick` in headless Chromium (issue 22):
// no console errors, the WebGL view renders the figure (and the red faces
// of a violating frame), a click on a plot point and on an event row moves
// the viewer to that frame, and no horizontal overflow at 1,280 and 400 px.
// Usage: node report_page_test.cjs PAGE [SCREENSHOT_DIR]
// (NODE_PATH must hold puppeteer-core; TRYON_CHROMIUM names the browser.)
'use strict';
const path = require('path');
const { check, openPage, checkNoOverflow, checkNoErrors, run } = require('./browser_checks.cjs');

const [pagePath, shotDir] = process.argv.slice(2);

async function pixels(page, predicate) {
  // The WebGL canvas drawn into a 2D one (the renderer keeps its buffer).
  return page.evaluate((source) => {
    const gl = document.getElementById('tryon-canvas');
    const c = document.createElement('canvas');
    c.width = gl.width;
    c.height = gl.height;
    const g = c.getContext('2d');
    g.drawImage(gl, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const test = new Function('r', 'g', 'b', `return ${source};`);
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (test(d[i], d[i + 1], d[i + 2])) ++n;
    return { matching: n, total: d.length / 4 };
  }, predicate);
}

async function main() {
  const { browser, page, errors } = await openPage('file://' + path.resolve(pagePath));
  try {
    const started = await page.evaluate(async () => (await window.tryonViewer.ready) !== null);
    check(started, 'the 3D viewer starts');
    if (!started) return;
    const status = await page.$eval('#tryon-viewer-status', (e) => e.textContent);
    check(status === '', `no viewer status message ("${status}")`);

    const figure = await pixels(page, 'Math.abs(r - 244) + Math.abs(g - 244) + Math.abs(b - 244) > 40');
    check(figure.matching > 0.01 * figure.total,
          `the canvas shows the figure (${figure.matching} of ${figure.total} pixels differ from the background)`);

    // The plot of the first section: a click at a kept frame's x.
    const meta = await page.evaluate(() => JSON.parse(document.getElementById('tryon-viewer-meta').textContent));
    const before = await page.evaluate(() => window.tryonViewer.frame);
    const target = meta.frames[Math.floor(meta.frames.length / 2)];
    const point = await page.evaluate((k) => {
      const svg = document.querySelector('#frames svg.plot[data-x-lo]');
      svg.scrollIntoView();
      const left = Number(svg.dataset.plotLeft), width = Number(svg.dataset.plotWidth);
      const lo = Number(svg.dataset.xLo), hi = Number(svg.dataset.xHi);
      const p = svg.createSVGPoint();
      p.x = left + ((k - lo) / (hi - lo)) * width;
      p.y = 60;
      const s = p.matrixTransform(svg.getScreenCTM());
      return { x: s.x, y: s.y };
    }, target);
    await page.mouse.click(point.x, point.y);
    const after = await page.evaluate(() => window.tryonViewer.frame);
    check(before !== target && after === target, `a click on the plot at frame ${target} shows it (was ${before}, now ${after})`);

    // An event row: the viewer goes to its worst frame, red faces shown.
    const row = await page.$('#events tr[data-frame]');
    check(row !== null, 'the events table has rows');
    if (row) {
      const worst = Number(await row.evaluate((r) => r.dataset.frame));
      await row.click();
      const shown = await page.evaluate(() => window.tryonViewer.frame);
      check(shown === worst, `a click on the first event row shows its worst frame ${worst} (now ${shown})`);
      // As many red triangles as the frame's violating faces in viewer.bin.
      const red = await page.evaluate(() => window.tryonViewer.viewer.redMeshes.reduce((n, m) => n + m.geometry.index.count / 3, 0));
      const listed = await page.evaluate(() => { const v = window.tryonViewer.viewer; return v.track.red[v.index].reduce((n, f) => n + f.length, 0); });
      check(red === listed && listed > 0, `the red mesh has the frame's ${listed} violating faces (${red})`);
      // The faces themselves, without the red marker of the worst violation.
      await page.evaluate(() => { const v = window.tryonViewer.viewer; v.marker.visible = false; v.render(); });
      const redPixels = await pixels(page, 'r > 180 && g < 70 && b < 70');
      await page.evaluate(() => { const v = window.tryonViewer.viewer; v.marker.visible = true; v.render(); });
      check(red > 0 && redPixels.matching > 0, `the worst frame's violating faces are red (${red} faces, ${redPixels.matching} pixels)`);
      if (shotDir) await page.screenshot({ path: path.join(shotDir, 'report_viewer_1280.png') });
    }

    for (const width of [1280, 400]) {
      await checkNoOverflow(page, width);
      if (shotDir) {
        await page.evaluate(() => window.scrollTo(0, 0));
        await page.screenshot({ path: path.join(shotDir, `report_top_${width}.png`) });
      }
    }
    checkNoErrors(errors);
  } finally {
    await browser.close();
  }
}

run(main);
