// The report page's 3D viewer. Each figure.cell[data-model] shows one animated .glb whose bytes
// a classic script (models/<id>.glb.js) put in window.DNF_MODELS as base64: no ES modules and
// no fetch(), which Chrome refuses on file:// pages. One WebGL renderer draws every cell and
// copies the picture into the cell's own 2D canvas (browsers allow only a few WebGL contexts).
import { WebGLRenderer } from 'three';
import { Cell, decodeBase64 } from './cell.js';

// For people and tests alike: status 'loading' | 'ready' | 'failed', and what went wrong.
const report = { status: 'loading', errors: [], frames: 0 };
window.dnfReport = report;

function fail(cell, message) {
  const text = `report: ${cell ? cell.id + ': ' : ''}${message}`;
  report.errors.push(text);
  console.error(text);
  if (cell) cell.fail(message);
}

async function main() {
  const figures = [...document.querySelectorAll('figure.cell[data-model]')];
  if (figures.length === 0) { report.status = 'ready'; return; }
  const cells = figures.map((f) => new Cell(f));
  let renderer;
  try {
    renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    for (const c of cells) fail(c, 'this browser has no WebGL: ' + e.message);
    report.status = 'failed';
    return;
  }
  renderer.setPixelRatio(1); // the cells' canvases are sized in device pixels already
  const background = getComputedStyle(document.documentElement).getPropertyValue('--view-bg').trim() || '#eef0f3';
  const models = window.DNF_MODELS || {};
  const loaded = await Promise.all(cells.map(async (c) => {
    const text = models[c.id];
    if (typeof text !== 'string') {
      fail(c, `its model script did not load (models/${c.id}.glb.js)`);
      return null;
    }
    try {
      await c.load(decodeBase64(text), background);
      return c;
    } catch (e) {
      fail(c, 'cannot read the .glb: ' + (e && e.message ? e.message : e));
      return null;
    }
  }));
  const live = loaded.filter(Boolean);

  const play = document.getElementById('play');
  const slider = document.getElementById('frame');
  const label = document.getElementById('frame-label');
  // The page's clock runs at the frame rate of the longest animation; the slider shows its frame.
  const longest = live.reduce((a, c) => (!a || c.frames / c.fps > a.frames / a.fps ? c : a), null);
  const fps = longest ? longest.fps : 12;
  report.frames = longest ? longest.frames : 0;
  let playing = !window.matchMedia('(prefers-reduced-motion: reduce)').matches;
  let time = 0;
  let last;

  const showFrame = () => {
    const f = report.frames ? Math.floor(time * fps + 1e-6) % report.frames : 0;
    slider.value = String(f);
    label.textContent = `frame ${f + 1} / ${report.frames}`;
  };
  const setTime = (t) => {
    time = t;
    for (const c of live) c.setTime(time);
    showFrame();
  };
  const setPlaying = (on) => {
    playing = on;
    play.textContent = on ? 'Pause' : 'Play';
    play.setAttribute('aria-pressed', String(on));
    last = undefined;
  };
  slider.max = String(Math.max(0, report.frames - 1));
  slider.addEventListener('input', () => { setPlaying(false); setTime(Number(slider.value) / fps); });
  play.addEventListener('click', () => setPlaying(!playing));
  report.setFrame = (f) => { setPlaying(false); setTime(f / fps); };
  report.play = () => setPlaying(true);
  report.pause = () => setPlaying(false);
  setPlaying(playing);
  setTime(0);

  // Only cells on screen are drawn while the clock runs (a software renderer would crawl through
  // a long page of them); one scrolled into view is redrawn at once.
  const visible = new Set();
  const observer = new IntersectionObserver((entries) => {
    for (const e of entries) {
      const c = live.find((x) => x.canvas === e.target);
      if (e.isIntersecting) visible.add(c); else visible.delete(c);
    }
  });
  for (const c of live) observer.observe(c.canvas);
  const tick = (now) => {
    if (playing) {
      if (last !== undefined) setTime(time + (now - last) / 1000);
      last = now;
    }
    for (const c of live) if (c.dirty && visible.has(c)) c.draw(renderer);
    requestAnimationFrame(tick);
  };
  // Every cell is drawn once before the page counts as ready.
  for (const c of live) c.draw(renderer);
  report.status = report.errors.length ? 'failed' : 'ready';
  requestAnimationFrame(tick);
}

main().catch((e) => {
  fail(null, e && e.message ? e.message : String(e));
  report.status = 'failed';
});
