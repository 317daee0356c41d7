// Opens a report page (index.html, from file://) in headless Chromium and checks what a person
// would see: no console errors, every viewer cell loaded, an animal in every cell (pixels other
// than the cell's background) at two frames chosen with the page's own slider, pixels that differ
// between the two (the animal moves), and a clock that runs after clicking Play.
//   node tests/cli/report-page.js INDEX.html [--screenshot PAGE.png] [--timeout SECONDS]
// Prints one line per cell and exits 0 when every check passes, 1 when one fails, 2 on misuse.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { pathToFileURL } = require('url');
const { decodePng } = require('./png.js');

const root = path.resolve(__dirname, '../..');
const { chromium } = require(path.join(root, 'web/node_modules/playwright-core'));

// A pixel is the animal when a channel differs from the background by more than this.
const TOLERANCE = 24;
const MIN_ANIMAL_SHARE = 0.01;  // of the cell's pixels, in each of the two pictures
const MIN_MOVED_SHARE = 0.001;  // pixels that differ between the two pictures

function parseArgs(argv) {
  const a = { index: null, screenshot: null, timeout: 90 };
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i] === '--screenshot') a.screenshot = argv[++i];
    else if (argv[i] === '--timeout') a.timeout = Number(argv[++i]);
    else if (!a.index) a.index = argv[i];
    else throw new Error(`unexpected argument ${argv[i]}`);
  }
  if (!a.index || !(a.timeout > 0)) throw new Error('usage: report-page.js INDEX.html [--screenshot PNG] [--timeout S]');
  return a;
}

// Element screenshots at fractional positions catch a row of the cell's border, so the edges are
// left out, and the background is the most common colour of the ring just inside them.
const INSET = 3;

function pixelStats(before, after) {
  const px = (img, x, y) => {
    const i = (y * img.width + x) * 4;
    return [img.data[i], img.data[i + 1], img.data[i + 2]];
  };
  const differs = (p, q) => Math.max(Math.abs(p[0] - q[0]), Math.abs(p[1] - q[1]), Math.abs(p[2] - q[2])) > TOLERANCE;
  const x0 = INSET, y0 = INSET, x1 = before.width - INSET, y1 = before.height - INSET;
  const votes = new Map();
  for (let x = x0; x < x1; ++x)
    for (const y of [y0, y1 - 1]) {
      const key = px(before, x, y).join(',');
      votes.set(key, (votes.get(key) || 0) + 1);
    }
  const bg = [...votes.entries()].sort((a, b) => b[1] - a[1])[0][0].split(',').map(Number);
  let pixels = 0, animalBefore = 0, animalAfter = 0, moved = 0;
  for (let y = y0; y < y1; ++y)
    for (let x = x0; x < x1; ++x) {
      const p = px(before, x, y), q = px(after, x, y);
      pixels += 1;
      if (differs(p, bg)) animalBefore += 1;
      if (differs(q, bg)) animalAfter += 1;
      if (differs(p, q)) moved += 1;
    }
  return { pixels, animalBefore, animalAfter, moved };
}

const nextFrames = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

// The viewer draws cells when they are on screen: each is scrolled into view and given two
// frames to draw before its picture is taken.
async function shoot(page, cells) {
  const shots = [];
  for (const c of cells) {
    const canvas = c.locator('canvas');
    await canvas.scrollIntoViewIfNeeded();
    await nextFrames(page);
    shots.push(decodePng(await canvas.screenshot()));
  }
  return shots;
}

async function check(page, args, failures) {
  await page.goto(pathToFileURL(path.resolve(args.index)).href);
  try {
    await page.waitForFunction(() => window.dnfReport && window.dnfReport.status !== 'loading', null,
      { timeout: args.timeout * 1000 });
  } catch (e) {
    failures.push('the viewer did not start or did not finish loading (no window.dnfReport; is viewer.js there?)');
    return;
  }
  const report = await page.evaluate(() => ({ status: window.dnfReport.status, errors: window.dnfReport.errors,
    frames: window.dnfReport.frames }));
  if (report.status !== 'ready') failures.push(`viewer status ${report.status}: ${report.errors.join('; ')}`);
  const cells = await page.locator('figure.cell[data-model]').all();
  if (cells.length === 0) failures.push('the page has no viewer cells');
  const ids = [];
  for (const c of cells) {
    const id = await c.getAttribute('data-model');
    ids.push(id);
    if (!(await c.evaluate((e) => e.classList.contains('loaded')))) failures.push(`cell ${id} did not load its model`);
  }
  if (failures.length) return;

  // Two moments chosen the way a person would: pause, slider to the first frame, then halfway.
  const play = page.locator('#play');
  if ((await play.textContent()).trim() === 'Pause') await play.click();
  const slider = page.locator('#frame');
  await slider.focus();
  await page.keyboard.press('Home');
  const first = await shoot(page, cells);
  const steps = Math.max(1, Math.floor(report.frames / 2));
  for (let i = 0; i < steps; ++i) await page.keyboard.press('ArrowRight');
  if (Number(await slider.inputValue()) !== steps) failures.push(`the slider did not move to frame ${steps}`);
  const second = await shoot(page, cells);
  cells.forEach((_, k) => {
    const s = pixelStats(first[k], second[k]);
    const share = (v) => (v / s.pixels).toFixed(4);
    console.log(`cell ${ids[k]}: animal ${share(s.animalBefore)} / ${share(s.animalAfter)} of ${s.pixels} px at ` +
      `frames 0 / ${steps}, moved ${share(s.moved)}`);
    if (s.animalBefore < MIN_ANIMAL_SHARE * s.pixels || s.animalAfter < MIN_ANIMAL_SHARE * s.pixels)
      failures.push(`cell ${ids[k]} shows no animal`);
    else if (s.moved < MIN_MOVED_SHARE * s.pixels) failures.push(`the animal of cell ${ids[k]} does not move`);
  });

  // Play runs the clock: the frame label changes within a few tenths of a second.
  const label = page.locator('#frame-label');
  const before = await label.textContent();
  await play.click();
  let changed = false;
  for (let i = 0; i < 8 && !changed; ++i) {
    await page.waitForTimeout(150);
    changed = (await label.textContent()) !== before;
  }
  if (!changed) failures.push('Play did not advance the frame');
  await play.click();

  if (args.screenshot) {
    await slider.focus();
    await page.keyboard.press('Home');
    for (let i = 0; i < steps; ++i) await page.keyboard.press('ArrowRight');
    await page.evaluate(() => window.scrollTo(0, 0));
    await nextFrames(page);
    await page.screenshot({ path: args.screenshot });
  }
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`report-page.js: error: ${e.message}`);
    return 2;
  }
  if (!fs.existsSync(args.index)) {
    console.error(`report-page.js: error: no such page (${args.index})`);
    return 2;
  }
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'dnf-chromium-'));
  // Flags for a closed network and no GPU: no background connections, WebGL on SwiftShader.
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--use-gl=angle', '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader'],
  });
  const failures = [];
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => { if (m.type() === 'error') failures.push(`console error: ${m.text()}`); });
    page.on('pageerror', (e) => failures.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => failures.push(`request failed: ${r.url()} (${r.failure().errorText})`));
    await check(page, args, failures);
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  for (const f of failures) console.log(`FAIL: ${f}`);
  if (failures.length === 0) console.log('ok: every cell shows a moving animal, no console errors');
  return failures.length ? 1 : 0;
}

main().then((code) => process.exit(code), (e) => {
  console.error(`report-page.js: error: ${e.message}`);
  process.exit(2);
});
