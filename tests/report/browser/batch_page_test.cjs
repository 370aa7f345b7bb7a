// The batch report.html in headless Chromium (issue 22): pictures embedded,
// every matrix cell links to its job's row, the status filter shows exactly
// the jobs of that status (every penetrating job reachable), the text filter
// and column sorting work, no horizontal overflow at 1,280 and 400 px, no
// console errors. Usage: node batch_page_test.cjs RUN_DIR
'use strict';
const fs = require('fs');
const path = require('path');
const { check, openPage, checkNoOverflow, checkNoErrors, run } = require('./browser_checks.cjs');

const runDir = process.argv[2];

async function main() {
  const report = JSON.parse(fs.readFileSync(path.join(runDir, 'report.json'), 'utf8'));
  const { browser, page, errors } = await openPage('file://' + path.resolve(runDir, 'report.html'));
  try {
    const images = await page.$$eval('img', (list) => list.map((i) => i.getAttribute('src')));
    check(images.length > 0 && images.every((s) => s.startsWith('data:image/png;base64,')),
          `every picture is embedded (${images.length} pictures)`);

    const links = await page.$$eval('a[href^="#job-"]', (list) => list.map((a) => a.getAttribute('href').slice(1)));
    const missing = await page.evaluate((ids) => ids.filter((id) => !document.getElementById(id)), links);
    check(links.length >= report.jobs.length && missing.length === 0,
          `${links.length} links to job rows, ${missing.length} without a row`);

    const visible = () => page.$$eval('#jobs tbody tr', (rows) => rows.filter((r) => !r.hidden).map((r) => r.dataset.status));
    const jobs = (await visible()).length;
    check(jobs === report.jobs.length, `the jobs table holds every job (${jobs} of ${report.jobs.length})`);
    const penetrating = report.summary.penetrating;
    await page.select('#jobs-status', 'penetrating');
    const shown = await visible();
    check(penetrating > 0 && shown.length === penetrating && shown.every((s) => s === 'penetrating'),
          `the status filter shows the ${penetrating} penetrating jobs (${shown.length} shown)`);
    const depths = await page.$$eval('#jobs tbody tr:not([hidden]) td:last-child', (cells) => cells.map((c) => c.textContent));
    check(depths.every((t) => t.startsWith('depth') || t === 'crossing faces'),
          'penetrating jobs show their depth, not a clearance');

    // The summary's link filters too.
    await page.select('#jobs-status', '');
    await page.click('a[href="#status=penetrating"]');
    await new Promise((r) => setTimeout(r, 100));
    check((await visible()).length === penetrating, 'the summary\'s penetrating count opens the filtered table');
    await page.select('#jobs-status', '');

    const first = report.jobs[0];
    await page.type('#jobs-text', first.id);
    const byText = await page.$$eval('#jobs tbody tr:not([hidden]) td:first-child', (c) => c.map((x) => x.textContent));
    check(byText.length === 1 && byText[0] === first.id, `the text filter finds job ${first.id}`);
    await page.$eval('#jobs-text', (i) => { i.value = ''; i.dispatchEvent(new Event('input')); });

    // Sorting by job id: as text (ids such as "3fa0..." are not numbers).
    await (await page.$('#jobs thead th:first-child')).click();
    const ids = await page.$$eval('#jobs tbody tr td:first-child', (c) => c.map((x) => x.textContent));
    check(ids.every((id, i) => i === 0 || ids[i - 1] <= id), 'sorting by job id orders the ids as text');

    // Sorting by the clearance or depth column: the deepest first (a depth sorts below every clearance).
    const header = await page.$('#jobs thead th:last-child');
    await header.click();
    const keys = await page.$$eval('#jobs tbody tr td:last-child', (c) => c.map((x) => parseFloat(x.dataset.sort)));
    const numbers = keys.filter((k) => !Number.isNaN(k));
    check(numbers.length > 0 && numbers.every((k, i) => i === 0 || numbers[i - 1] <= k), 'sorting by clearance or depth orders the rows');
    await header.click();
    const down = await page.$$eval('#jobs tbody tr td:last-child', (c) => c.map((x) => parseFloat(x.dataset.sort)).filter((k) => !Number.isNaN(k)));
    check(down.every((k, i) => i === 0 || down[i - 1] >= k), 'a second click reverses the order');

    for (const width of [1280, 400]) await checkNoOverflow(page, width);
    checkNoErrors(errors);
  } finally {
    await browser.close();
  }
}

run(main);
