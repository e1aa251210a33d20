// The studio in a real browser: headless Chromium driven by puppeteer-core.
//
// Usage: node studio_test.js URL ARTEFACT_DIR CHROMIUM DESIGN_TO_LOAD
//
// Loads the page, clears α and types a new height, waits for α to become Eq. 1's value
// 2·atan(a/H) (computed here, a = pitch − wall), checks that the WebGL canvas is drawn (not
// blank), runs a build and saves the STL its download link points to, and keeps a
// screenshot of each step in ARTEFACT_DIR. Then explores the height and loads the first point
// of the Pareto scatter, loads DESIGN_TO_LOAD through the file input and saves it again
// (the saved JSON must equal the file). Every request must go to the server itself (the
// page works offline). Prints one JSON line with what it measured;
// exits 1 on any failed check, console errors included.
'use strict';
const fs = require('fs');
const path = require('path');
const puppeteer = require('puppeteer-core');

const [url, artefacts, chromium, loadDesign] = process.argv.slice(2);
const HEIGHT_MM = 8;
const PITCH_MM = 1.6;
const WALL_MM = 0.8;
const expectedAlpha = (2 * Math.atan((PITCH_MM - WALL_MM) / HEIGHT_MM) * 180) / Math.PI;

// JSON with sorted keys: key order is not part of a design.
function canonical(v) {
  if (Array.isArray(v)) return `[${v.map(canonical).join(',')}]`;
  if (v && typeof v === 'object') return `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}:${canonical(v[k])}`).join(',')}}`;
  return JSON.stringify(v);
}

// Focuses a text field and selects its text, so that typing replaces it.
async function selectAll(page, selector) {
  await page.focus(selector);
  await page.$eval(selector, (e) => e.select());
}

(async () => {
  fs.mkdirSync(artefacts, { recursive: true });
  const failures = [];
  const consoleErrors = [];
  const badInputResponses = [];
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox', '--no-first-run'],
  });
  const result = { expected_alpha_deg: expectedAlpha };
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1400, height: 1100 });
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      const where = (m.location() && m.location().url) || '';
      // The browser logs every 4xx answer as a console error; the one this test provokes on
      // purpose (a design with four inconsistent dimensions) is counted apart.
      if (/status of 400/.test(m.text()) && where.endsWith('/api/evaluate')) badInputResponses.push(m.text());
      else consoleErrors.push(`${m.text()} (${where})`);
    });
    page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
    const external = [];
    page.on('request', (r) => {
      if (!r.url().startsWith(url) && !/^(data|blob):/.test(r.url())) external.push(r.url());
    });
    const downloads = path.join(artefacts, 'downloads');
    fs.mkdirSync(downloads, { recursive: true });
    const cdp = await page.createCDPSession();
    await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });
    result.external_requests = external;
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
    await page.waitForFunction(() => Number(document.querySelector('canvas#view').dataset.loaded || 0) >= 1, { timeout: 30000 });
    await page.screenshot({ path: path.join(artefacts, '01-loaded.png'), fullPage: true });
    result.alpha_initial_deg = Number(await page.$eval('[data-quantity="alpha"]', (e) => e.dataset.value));

    // A height alone over-determines the design (α, H, w and g given): the error shows
    // inline next to a field it names.
    const height = 'input[name="collimator.height"]';
    await selectAll(page, height);
    await page.keyboard.type(`${HEIGHT_MM} mm`);
    await page.waitForFunction(() => [...document.querySelectorAll('[data-error-for]')].some((e) => e.textContent.length > 0), { timeout: 10000 });
    result.inline_error = await page.$$eval('[data-error-for]', (es) => es.filter((e) => e.textContent).map((e) => `${e.dataset.errorFor}: ${e.textContent}`));
    await page.screenshot({ path: path.join(artefacts, '02-inline-error.png'), fullPage: true });

    // Clear α: the height now gives α by Eq. 1.
    await selectAll(page, 'input[name="collimator.alpha"]');
    const t0 = Date.now();
    await page.keyboard.press('Backspace');
    await page.waitForFunction(
      (want) => Math.abs(Number(document.querySelector('[data-quantity="alpha"]').dataset.value) - want) < 1e-6,
      { timeout: 10000, polling: 'mutation' },
      expectedAlpha,
    );
    result.update_ms_observed = Date.now() - t0;
    result.update_ms = Number(await page.$eval('body', (b) => b.dataset.updateMs));
    result.alpha_deg = Number(await page.$eval('[data-quantity="alpha"]', (e) => e.dataset.value));
    const errorsLeft = await page.$$eval('[data-error-for]', (es) => es.filter((e) => e.textContent).length);
    if (errorsLeft) failures.push(`${errorsLeft} inline errors left after the design became valid`);

    // The canvas after the new preview arrived: count the pixels that are not background.
    await page.waitForFunction(() => Number(document.querySelector('canvas#view').dataset.loaded || 0) >= 2, { timeout: 30000 });
    result.canvas = await page.evaluate(() => {
      const c = document.querySelector('canvas#view');
      const off = document.createElement('canvas');
      off.width = c.width; off.height = c.height;
      const g = off.getContext('2d');
      g.drawImage(c, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let ink = 0;
      const colours = new Set();
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ink++;
        colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      }
      return { ink_fraction: ink / (c.width * c.height), colours: colours.size };
    });
    if (!(result.canvas.ink_fraction > 0.02 && result.canvas.colours >= 3)) failures.push(`canvas looks blank: ${JSON.stringify(result.canvas)}`);
    // Orbit with the keyboard: the picture must change.
    const before = await page.$eval('canvas#view', (c) => c.toDataURL());
    await page.focus('canvas#view');
    await page.keyboard.press('ArrowRight');
    await page.keyboard.press('ArrowRight');
    const after = await page.$eval('canvas#view', (c) => c.toDataURL());
    if (before === after) failures.push('the arrow keys did not orbit the view');
    await page.screenshot({ path: path.join(artefacts, '03-edited.png'), fullPage: true });

    // Build, with the keyboard: focus the button and press Enter.
    await page.focus('[data-action="build"]');
    await page.keyboard.press('Enter');
    await page.waitForSelector('a[data-file="collimator.stl"]', { timeout: 180000 });
    result.job_state = await page.$eval('#job-progress', (e) => e.dataset.state);
    const href = await page.$eval('a[data-file="collimator.stl"]', (a) => a.href);
    const b64 = await page.evaluate(async (h) => {
      const r = await fetch(h);
      const b = new Uint8Array(await r.arrayBuffer());
      let s = '';
      for (let i = 0; i < b.length; i += 0x8000) s += String.fromCharCode(...b.subarray(i, i + 0x8000));
      return btoa(s);
    }, href);
    const stl = path.join(artefacts, 'collimator.stl');
    fs.writeFileSync(stl, Buffer.from(b64, 'base64'));
    result.stl = stl;
    result.stl_bytes = fs.statSync(stl).size;
    await page.screenshot({ path: path.join(artefacts, '04-built.png'), fullPage: true });

    // Explore over the height (7 points, 3 … 9 mm), then choose the first point on the
    // scatter with the keyboard: its height loads and α follows Eq. 1 again.
    await page.click('[data-action="explore"]');
    await page.waitForFunction(() => document.querySelectorAll('#pareto circle').length === 7, { timeout: 120000 });
    await page.$eval('#pareto circle[data-index="0"]', (c) => c.focus()); // an SVG element: puppeteer's focus() refuses it
    await page.keyboard.press('Enter');
    const wantPoint = (2 * Math.atan((PITCH_MM - WALL_MM) / 3) * 180) / Math.PI;
    await page.waitForFunction(
      (want) => Math.abs(Number(document.querySelector('[data-quantity="alpha"]').dataset.value) - want) < 1e-6,
      { timeout: 10000 },
      wantPoint,
    );
    result.explore_point = {
      height: await page.$eval('input[name="collimator.height"]', (e) => e.value),
      alpha_deg: Number(await page.$eval('[data-quantity="alpha"]', (e) => e.dataset.value)),
      expected_alpha_deg: wantPoint,
    };
    await page.screenshot({ path: path.join(artefacts, '05-explore.png'), fullPage: true });

    // Load a design file through the file input, then save it: the same design comes back.
    const want = JSON.parse(fs.readFileSync(loadDesign, 'utf8'));
    await (await page.$('#load-file')).uploadFile(loadDesign);
    await page.waitForFunction((n) => document.querySelector('#design-name').textContent === n, { timeout: 10000 }, want.name);
    result.loaded = {
      name: want.name,
      pitch: await page.$eval('input[name="collimator.pitch"]', (e) => e.value),
      alpha_deg: Number(await page.$eval('[data-quantity="alpha"]', (e) => e.dataset.value)),
    };
    await page.click('#save-design');
    const saved = path.join(downloads, `${want.name}.json`);
    for (let i = 0; i < 100 && !fs.existsSync(saved); i++) await new Promise((r) => setTimeout(r, 100));
    const back = JSON.parse(fs.readFileSync(saved, 'utf8'));
    if (canonical(back) !== canonical(want)) failures.push(`saved ${JSON.stringify(back)} is not the loaded ${JSON.stringify(want)}`);
    result.saved = saved;
  } catch (e) {
    failures.push(`${e.stack || e}`);
  } finally {
    await browser.close();
  }
  if (Math.abs((result.alpha_deg ?? NaN) - expectedAlpha) >= 1e-6) failures.push(`α = ${result.alpha_deg}, Eq. 1 gives ${expectedAlpha}`);
  if (result.external_requests && result.external_requests.length) failures.push(`requests off the server: ${result.external_requests.join(' ')}`);
  if (consoleErrors.length) failures.push(`console errors: ${consoleErrors.join(' | ')}`);
  result.provoked_400s = badInputResponses.length;
  result.console_errors = consoleErrors;
  result.failures = failures;
  console.log(JSON.stringify(result));
  process.exit(failures.length ? 1 : 0);
})();
