// How the batch report.html's jobs table behaves at 1,000 jobs (issue 22):
// the table of a real batch page is grown to N rows (copies of its rows,
// ids made unique), then the status filter, the text filter and a sort by
// the clearance column are timed in headless Chromium, median of 5 runs.
//   NODE_PATH=/opt/tryon-tools/node_modules node bench/batch_page_jobs.cjs RUN/report.html [N] > batch_page.json
'use strict';
const puppeteer = require('puppeteer-core');
const path = require('path');

(async () => {
  const [pagePath, n = '1000'] = process.argv.slice(2);
  const browser = await puppeteer.launch({
    executablePath: process.env.TRYON_CHROMIUM || '/usr/bin/chromium-headless-shell',
    headless: 'shell',
    args: ['--no-sandbox'],
  });
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  await page.goto('file://' + path.resolve(pagePath), { waitUntil: 'load' });
  const result = await page.evaluate(async (wanted) => {
    const body = document.querySelector('#jobs tbody');
    const originals = Array.from(body.rows);
    for (let i = 0; body.rows.length < wanted; ++i) {
      const row = originals[i % originals.length].cloneNode(true);
      row.id = row.id + '-copy-' + i;
      row.cells[0].textContent = row.cells[0].textContent + '-' + i;
      body.appendChild(row);
    }
    const frame = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
    const median = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(xs.length / 2)];
    async function time(action) {
      const xs = [];
      for (let k = 0; k < 5; ++k) {
        const t0 = performance.now();
        action(k);
        await frame();  // include the layout and paint that follow
        xs.push(performance.now() - t0);
      }
      return median(xs);
    }
    const status = document.getElementById('jobs-status');
    const text = document.getElementById('jobs-text');
    const header = document.querySelector('#jobs thead th:last-child');
    return {
      rows: body.rows.length,
      status_filter_ms: await time((k) => { status.value = k % 2 ? '' : 'penetrating'; status.dispatchEvent(new Event('change')); }),
      text_filter_ms: await time((k) => { text.value = k % 2 ? '' : 'arms'; text.dispatchEvent(new Event('input')); }),
      sort_ms: await time(() => header.click()),
    };
  }, Number(n));
  result.page = path.resolve(pagePath);
  result.browser = await browser.version();
  console.log(JSON.stringify(result, null, 2));
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
