#!/usr/bin/env node
// The page in a real headless Chromium against a running reach-web.
//
//   node web/tests/browser_test.mjs --url http://127.0.0.1:8080 --finished-run NAME --out DIR
//        [--config default] [--episodes 300] [--chromium /usr/bin/chromium]
//        [--start-timeout 120] [--stop-timeout 120]
//
// Checks, in order: page_ready, finished_run, arm_try, start_run. Each prints
// "PASS name: details" or "FAIL name: reason" and saves DIR/<name>.png; DIR/browser_results.json
// holds the measured numbers. The exit status is 1 if any check failed (2: the run itself broke).
// Every wait has a time limit, and a watchdog ends the script in any case.

import fs from 'node:fs';
import path from 'node:path';
import puppeteer from 'puppeteer-core';
import { evalSummary, fmtAvgD, fmtMm } from '../static/format.js';

// ---------------- arguments ----------------

const USAGE = 'usage: node web/tests/browser_test.mjs --url URL --finished-run NAME --out DIR [--config default] [--episodes 300] [--chromium PATH] [--start-timeout S] [--stop-timeout S]';
function parseArgs(argv) {
  const o = { config: 'default', episodes: 300, chromium: '/usr/bin/chromium', startTimeout: 120, stopTimeout: 120 };
  const keys = { '--url': 'url', '--finished-run': 'finishedRun', '--out': 'out', '--config': 'config', '--episodes': 'episodes',
    '--chromium': 'chromium', '--start-timeout': 'startTimeout', '--stop-timeout': 'stopTimeout' };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '-h' || a === '--help') { console.log(USAGE); process.exit(0); }
    const [k, inline] = a.includes('=') ? [a.slice(0, a.indexOf('=')), a.slice(a.indexOf('=') + 1)] : [a, undefined];
    if (!(k in keys)) { console.error(`unknown argument ${a}\n${USAGE}`); process.exit(2); }
    const v = inline ?? argv[++i];
    if (v === undefined) { console.error(`${k} needs a value\n${USAGE}`); process.exit(2); }
    o[keys[k]] = v;
  }
  for (const k of ['url', 'finishedRun', 'out']) if (!o[k]) { console.error(USAGE); process.exit(2); }
  o.url = o.url.replace(/\/+$/, '');
  for (const k of ['episodes', 'startTimeout', 'stopTimeout']) {
    o[k] = Number(o[k]);
    if (!(o[k] > 0)) { console.error(`${k} must be a positive number`); process.exit(2); }
  }
  return o;
}

const opt = parseArgs(process.argv.slice(2));
fs.mkdirSync(opt.out, { recursive: true });

const FLAGS = [
  '--headless=new',
  '--no-sandbox',
  '--use-angle=swiftshader', // software WebGL: no GPU on the test machines
  '--enable-unsafe-swiftshader',
  '--ignore-gpu-blocklist',
  '--disable-gpu-compositing', // WebGL stays on SwiftShader; the page is composited in software,
  // which costs a CPU-only machine less per frame than compositing through SwiftShader too
  '--disable-dev-shm-usage',
  '--disable-background-timer-throttling', // keep requestAnimationFrame at full rate
  '--disable-renderer-backgrounding',
  '--disable-backgrounding-occluded-windows',
  '--window-size=1400,900',
  ...(process.env.REACH_CHROMIUM_FLAGS ?? '').split(/\s+/).filter(Boolean), // extra flags, for experiments
];
const VIEWPORT = { width: 1400, height: 900 };

const results = {
  url: opt.url,
  finished_run: opt.finishedRun,
  chromium: null,
  flags: FLAGS,
  started: new Date().toISOString(),
  checks: [],
  page_errors: [],
  console_errors: [],
  http_errors: [], // "STATUS METHOD URL" of every answer >= 400 the page got
};

function writeResults() {
  results.finished = new Date().toISOString();
  results.passed = results.checks.length > 0 && results.checks.every((c) => c.pass);
  fs.writeFileSync(path.join(opt.out, 'browser_results.json'), `${JSON.stringify(results, null, 2)}\n`);
}

// The script ends, whatever hangs.
// The speed bars (page ready < 1 s, playback >= 30 fps) are measured and reported on every
// run, and fail it only with REACH_WEB_TIMING_BARS=1 (on an idle machine): speed is shown in
// benchmarks, not in timed tests that a busy CI machine fails.
const TIMING_BARS = process.env.REACH_WEB_TIMING_BARS === '1';
function speedBar(ok, message, measured) {
  if (ok) return;
  if (TIMING_BARS) throw Object.assign(new Error(message), { measured });
  measured.details += ` [speed bar missed, not enforced without REACH_WEB_TIMING_BARS=1: ${message}]`;
}
const WATCHDOG_S = 60 + 30 + 90 + opt.startTimeout + opt.stopTimeout + 120;
setTimeout(() => {
  console.log(`FAIL watchdog: the test ran past ${WATCHDOG_S} s`);
  results.checks.push({ name: 'watchdog', pass: false, reason: `ran past ${WATCHDOG_S} s` });
  writeResults();
  process.exit(2);
}, WATCHDOG_S * 1000).unref();

// ---------------- helpers ----------------

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function withTimeout(promise, ms, what) {
  let timer;
  return Promise.race([
    promise.finally(() => clearTimeout(timer)),
    new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`${what}: no result in ${ms / 1000} s`)), ms); }),
  ]);
}

async function getJson(p) {
  const res = await withTimeout(fetch(`${opt.url}${p}`), 15000, `GET ${p}`);
  const text = await res.text();
  let data;
  try { data = JSON.parse(text); } catch { throw new Error(`GET ${p} → ${res.status}: not JSON: ${text.slice(0, 200)}`); }
  if (!res.ok) throw new Error(`GET ${p} → ${res.status}: ${data?.error ?? text.slice(0, 200)}`);
  return data;
}

/** The page's error banner, or null. */
async function pageError(page) {
  return page.evaluate(() => {
    const e = document.getElementById('error');
    return e && !e.hidden ? document.getElementById('error-text').textContent : null;
  });
}

/** Waits for fn in the page, failing early with the page's error banner if one shows up. */
async function waitPage(page, what, fn, { timeout = 15000, arg, polling = 100, failOnBanner = true } = {}) {
  const t0 = Date.now();
  for (;;) {
    const ok = await page.evaluate(fn, arg).catch((e) => { throw new Error(`${what}: ${e.message}`); });
    if (ok) return ok;
    if (failOnBanner) {
      const err = await pageError(page);
      if (err) throw new Error(`${what}: the page shows an error: ${err}`);
    }
    if (Date.now() - t0 > timeout) throw new Error(`${what}: not within ${timeout / 1000} s`);
    await sleep(polling);
  }
}

/** Clicks a tab and waits until its view shows (the hash change routes a moment later). */
async function openTab(page, tab) {
  await page.click(`[data-tab="${tab}"]`);
  await waitPage(page, `the ${tab} view`, (t) => !document.getElementById(`view-${t}`).hidden, { arg: tab, timeout: 5000, polling: 50 });
}

let currentErrors = [];

async function check(page, name, fn, limitMs) {
  currentErrors = [];
  const entry = { name, pass: false };
  const t0 = Date.now();
  try {
    const out = await withTimeout(Promise.resolve().then(fn), limitMs, name);
    Object.assign(entry, out);
    if (currentErrors.length) throw new Error(`uncaught page error: ${currentErrors[0]}`);
    entry.pass = true;
    console.log(`PASS ${name}: ${out.details}`);
  } catch (e) {
    if (e.measured) Object.assign(entry, e.measured);
    delete entry.details;
    entry.reason = e.message;
    console.log(`FAIL ${name}: ${e.message}`);
  }
  entry.seconds = (Date.now() - t0) / 1000;
  try {
    const file = path.join(opt.out, `${name}.png`);
    await withTimeout(page.screenshot({ path: file }), 20000, 'screenshot');
    entry.screenshot = file;
  } catch (e) {
    entry.screenshot_error = e.message;
  }
  results.checks.push(entry);
  writeResults();
  return entry.pass;
}

// ---------------- the checks ----------------

async function pageReady(page) {
  // Stamp the moment the first run element exists, from inside the page (performance.now()
  // counts from the navigation's start).
  await page.evaluateOnNewDocument(() => {
    const mark = () => {
      if (window.__runsListedAt === undefined && document.querySelector('#runs-list [data-run]')) {
        window.__runsListedAt = performance.now();
        obs.disconnect();
      }
    };
    const obs = new MutationObserver(mark);
    obs.observe(document, { childList: true, subtree: true });
  });
  // A first request in the tab starts its renderer process for the origin, so that the number
  // is the page's and not Chromium's cold start. The page's own files are not cached by it.
  await page.goto(`${opt.url}/api/health`, { waitUntil: 'load', timeout: 15000 });
  const t0 = Date.now();
  await page.goto(`${opt.url}/`, { waitUntil: 'domcontentloaded', timeout: 15000 });
  await page.waitForSelector('#runs-list [data-run]', { timeout: 15000 });
  const wallMs = Date.now() - t0;
  const t = await page.evaluate(() => {
    const nav = performance.getEntriesByType('navigation')[0];
    return {
      listed: window.__runsListedAt,
      dom_content_loaded: nav?.domContentLoadedEventEnd,
      response_end: nav?.responseEnd,
      runs: document.querySelectorAll('#runs-list [data-run]').length,
    };
  });
  const ms = t.listed;
  if (!(typeof ms === 'number')) throw new Error('the page never stamped the runs list');
  const out = {
    page_ready_ms: Math.round(ms),
    wall_ms: wallMs,
    dom_content_loaded_ms: Math.round(t.dom_content_loaded ?? -1),
    runs_listed: t.runs,
    details: `runs list (${t.runs} runs) populated ${Math.round(ms)} ms after navigation start (DOMContentLoaded ${Math.round(t.dom_content_loaded ?? -1)} ms)`,
  };
  speedBar(ms < 1000, `runs list populated after ${Math.round(ms)} ms (limit 1000 ms)`, out);
  results.page_ready_ms = out.page_ready_ms;
  return out;
}

async function finishedRun(page) {
  const name = opt.finishedRun;
  const run = await getJson(`/api/runs/${encodeURIComponent(name)}`);
  const s = evalSummary(run.eval);
  if (!s) throw new Error(`GET /api/runs/${name} has no eval: the check needs an evaluated run`);
  const sel = `#runs-list [data-run="${name}"]`;
  if (!(await page.$(sel))) throw new Error(`${sel} is not in the list`);
  await page.click(sel);
  await waitPage(page, 'the run opens', (n) => document.getElementById('run-name').textContent === n, { arg: name });
  await waitPage(page, '#curve canvas', () => document.querySelector('#curve canvas') !== null, { timeout: 15000 });
  await waitPage(page, '#eval-table rows', () => document.querySelectorAll('#eval-table tbody tr').length > 0, { timeout: 15000 });

  const got = await page.evaluate(() => ({
    state: document.getElementById('run-state').textContent,
    avgD: document.querySelector('#eval-table td[data-col="avg-d"]')?.textContent ?? null,
    head: [...document.querySelectorAll('#eval-table thead th')].map((th) => th.textContent),
    points: document.querySelectorAll('#eval-scatter circle.point').length,
    curves: document.querySelectorAll('#curve canvas').length,
    episodes: document.getElementById('progress-episodes').dataset.episodes,
  }));
  const want = fmtAvgD(s.mean_distance);
  if (got.state !== run.state) throw new Error(`#run-state "${got.state}", the API says "${run.state}"`);
  if (got.avgD !== want) throw new Error(`avg d cell "${got.avgD}", expected "${want}" (mean_distance ${s.mean_distance})`);
  if (got.points !== s.episodes.length) throw new Error(`${got.points} scatter points for ${s.episodes.length} evaluation episodes`);
  if (run.progress && Number(got.episodes) !== run.progress.episodes) {
    throw new Error(`#progress-episodes says ${got.episodes}, the API ${run.progress.episodes}`);
  }

  // Hover a point: the tooltip shows that episode's distance.
  const box = await (await page.$('#eval-scatter')).boundingBox();
  await page.mouse.move(box.x + 2, box.y + 2);
  await page.hover('#eval-scatter circle.point');
  const tip = await waitPage(page, 'the scatter tooltip', () => {
    const t = document.getElementById('scatter-tooltip');
    const c = document.querySelector('#eval-scatter circle.point.hover');
    return t && !t.hidden && c ? { text: t.innerText, index: Number(c.dataset.index) } : null;
  }, { timeout: 5000 });
  const ep = s.episodes[tip.index];
  await page.screenshot({ path: path.join(opt.out, 'finished_run_tooltip.png') }).catch(() => {});
  await page.mouse.move(1, 1);
  await page.evaluate(() => window.scrollTo(0, 0));
  if (!tip.text.includes(fmtMm(ep.distance))) throw new Error(`tooltip "${tip.text}" lacks the distance ${fmtMm(ep.distance)} of episode ${tip.index}`);
  return {
    avg_d_cell: got.avgD,
    mean_distance: s.mean_distance,
    eval_points: got.points,
    metrics_rows: run.metrics?.length ?? 0,
    details: `state ${got.state}, ${got.curves} curve canvases over ${run.metrics?.length ?? 0} metric rows, avg d ${got.avgD} m = mean_distance ${s.mean_distance}, ${got.points} targets; tooltip: ${tip.text.split('\n').map((l) => l.trim()).filter(Boolean).join(' · ').slice(0, 160)}`,
  };
}

async function armTry(page) {
  const name = opt.finishedRun;
  const spec = await getJson('/api/spec');
  await openTab(page, 'arm');
  await waitPage(page, 'the arm view is ready (three.js, URDF)', () => window.reachArm?.ready === true, { timeout: 30000 });
  const gl = await page.evaluate(() => window.reachArm.glInfo());
  const quality = await page.evaluate(() => window.reachArm.quality);
  const options = await page.$$eval('#try-run option', (os) => os.map((o) => o.value));
  if (!options.includes(name)) throw new Error(`#try-run does not offer ${name} (offers ${options.join(', ') || 'nothing'})`);
  await page.select('#try-run', name);

  const names = spec.joints.map((j) => j.name);
  const before = await page.evaluate(() => window.reachArm.jointValues());
  const notZero = names.filter((n) => before[n] !== 0);
  if (notZero.length) throw new Error(`the initial pose is not all zeros: ${notZero.map((n) => `${n}=${before[n]}`).join(', ')}`);

  // Click the table top where the world point (0.3, 0.25, surface_z) is on the screen.
  const [wx, wy] = [0.3, 0.25];
  const pt = await page.evaluate((x, y, z) => window.reachArm.projectToScreen(x, y, z), wx, wy, spec.table.surface_z);
  const canvas = await (await page.$('#arm-canvas')).boundingBox();
  if (!(pt.x > canvas.x && pt.x < canvas.x + canvas.width && pt.y > canvas.y && pt.y < canvas.y + canvas.height)) {
    throw new Error(`(${wx}, ${wy}) projects to (${pt.x.toFixed(0)}, ${pt.y.toFixed(0)}), outside the canvas`);
  }
  const framesBefore = await page.evaluate(() => window.reachArm.framesRendered);
  const t0 = Date.now();
  await page.mouse.click(pt.x, pt.y);
  await waitPage(page, 'the try to come back and play', () => window.reachArm.lastTry !== null, { timeout: 60000 });
  const tAnswer = Date.now() - t0;
  await waitPage(page, 'the playback to end', () => !window.reachArm.playing && document.getElementById('try-distance').dataset.distance !== undefined, { timeout: 60000 });
  const tDone = Date.now() - t0;

  const got = await page.evaluate(() => ({
    x: Number(document.getElementById('target-x').value),
    y: Number(document.getElementById('target-y').value),
    joints: window.reachArm.jointValues(),
    lastTry: window.reachArm.lastTry,
    playback: window.reachArm.lastPlayback,
    framesRendered: window.reachArm.framesRendered,
    distanceAttr: document.getElementById('try-distance').dataset.distance,
    distanceText: document.getElementById('try-distance').textContent,
    success: document.getElementById('try-success').hidden ? null : document.getElementById('try-success').textContent,
    camera: (() => { const i = document.getElementById('camera-frame'); return { src: i.src.slice(0, 22), w: i.naturalWidth }; })(),
  }));
  const pixels = await page.evaluate(() => window.reachArm.pixelStats());
  const tr = got.lastTry;
  const last = tr.trajectory.frames[tr.trajectory.frames.length - 1].q;

  if (Math.abs(got.x - wx) > 0.01 || Math.abs(got.y - wy) > 0.01) throw new Error(`the click placed the target at (${got.x}, ${got.y}), not (${wx}, ${wy})`);
  // The server's numbers are float32 (0.3 comes back as 0.30000001192092896).
  if (Math.abs(tr.target[0] - got.x) > 1e-6 || Math.abs(tr.target[1] - got.y) > 1e-6) throw new Error(`the server tried (${tr.target}), the page asked (${got.x}, ${got.y})`);
  if (names.every((n) => got.joints[n] === 0)) throw new Error('the joints are still all zero after the playback');
  const off = names.filter((n, i) => got.joints[n] !== last[i]);
  if (off.length) throw new Error(`joints differ from the last frame: ${off.map((n) => `${n} ${got.joints[n]} vs ${last[names.indexOf(n)]}`).join(', ')}`);
  if (got.distanceAttr !== String(tr.distance) || Number(got.distanceAttr) !== tr.distance) {
    throw new Error(`#try-distance[data-distance] "${got.distanceAttr}", lastTry.distance ${tr.distance}`);
  }
  if (!got.success) throw new Error('#try-success is not shown');
  if (got.camera.src !== 'data:image/png;base64,' || !(got.camera.w > 0)) throw new Error(`#camera-frame does not show camera_png (src ${got.camera.src}…, width ${got.camera.w})`);
  if (!(pixels.nonBackground > 0.05)) throw new Error(`the WebGL canvas is (almost) empty: ${(pixels.nonBackground * 100).toFixed(1)} % drawn`);
  const pb = got.playback;
  if (!pb) throw new Error('no playback was measured (window.reachArm.lastPlayback)');

  // One playback can be short (a quick movement is a few hundred ms): replay it until about
  // 1.5 s of playback are measured in all, and rate the frames over that.
  const plays = [pb];
  while (plays.reduce((a, p) => a + p.ms, 0) < 1500 && plays.length < 15) {
    const n = await page.evaluate(() => window.reachArm.playbacks);
    await page.click('#replay-button');
    await waitPage(page, 'a replay to end', (k) => window.reachArm.playbacks > k && !window.reachArm.playing, { arg: n, timeout: 30000, polling: 50 });
    plays.push(await page.evaluate(() => window.reachArm.lastPlayback));
  }
  const renderedAll = plays.reduce((a, p) => a + p.rendered, 0);
  const msAll = plays.reduce((a, p) => a + p.ms, 0);
  const fpsAll = (renderedAll / msAll) * 1000;
  const after = await page.evaluate(() => window.reachArm.jointValues());
  const offAfter = names.filter((n, i) => after[n] !== last[i]);
  if (offAfter.length) throw new Error(`after the replays the joints differ from the last frame: ${offAfter.join(', ')}`);
  const out = {
    fps: Math.round(fpsAll * 10) / 10,
    playbacks: plays.length,
    frames_rendered_in_playback: renderedAll,
    playback_ms: Math.round(msAll),
    first_playback: { fps: Math.round(pb.fps * 10) / 10, rendered: pb.rendered, ms: Math.round(pb.ms) },
    resolution_scales: plays.map((p) => Math.round(p.resolutionScale * 100) / 100),
    trajectory_frames: tr.trajectory.frames.length,
    rate_hz: tr.trajectory.rate_hz,
    frames_rendered_total: got.framesRendered - framesBefore,
    try_answer_ms: tAnswer,
    try_done_ms: tDone,
    distance: tr.distance,
    success: tr.success,
    webgl: gl,
    quality: quality,
    canvas_drawn_fraction: Math.round(pixels.nonBackground * 1000) / 1000,
    details: '',
  };
  out.details = `${gl.webgl2 ? 'WebGL2' : 'WebGL1'} on "${gl.renderer}"; target (${got.x}, ${got.y}); answer in ${tAnswer} ms; ${out.trajectory_frames} frames at ${tr.trajectory.rate_hz} Hz played ${plays.length}× : ${renderedAll} frames rendered in ${Math.round(msAll)} ms = ${out.fps} fps (first playback ${out.first_playback.fps} fps; resolution scale ${out.resolution_scales.join('/')}, antialias ${quality.antialias}); distance ${got.distanceText} (${got.distanceAttr} m), ${got.success}`;
  results.fps = out.fps;
  speedBar(fpsAll >= 30, `playback rendered ${out.fps} frames/s (at least 30 needed)`, out);
  return out;
}

async function startRun(page) {
  const name = `webtest_${new Date().toISOString().replace(/[-:]/g, '').replace(/\..*/, '').replace('T', '_')}_${process.pid}`;
  await openTab(page, 'control');
  await waitPage(page, `#start-config offers "${opt.config}"`, (c) => [...document.querySelectorAll('#start-config option')].some((o) => o.value === c), { arg: opt.config });
  await page.select('#start-config', opt.config);
  await page.$eval('#start-name', (el) => (el.value = ''));
  await page.type('#start-name', name);
  await page.$eval('#start-episodes', (el) => (el.value = ''));
  await page.type('#start-episodes', String(opt.episodes));
  await page.$eval('#start-overrides', (el) => (el.value = ''));

  const form = await page.evaluate(() => ({ name: document.getElementById('start-name').value, episodes: document.getElementById('start-episodes').value }));
  if (form.name !== name || form.episodes !== String(opt.episodes)) {
    throw new Error(`the form reads name "${form.name}", episodes "${form.episodes}" after typing "${name}", "${opt.episodes}"`);
  }
  const t0 = Date.now();
  await page.click('#start-button');
  await waitPage(page, `the page selects ${name}`, (n) => document.getElementById('run-name').textContent === n, { arg: name, timeout: 20000 });
  const selectedMs = Date.now() - t0;
  await waitPage(page, 'progress (episodes > 0 in #progress-episodes)', (n) => document.getElementById('run-name').textContent === n
    && Number(document.getElementById('progress-episodes').dataset.episodes) > 0, { arg: name, timeout: opt.startTimeout * 1000, polling: 100 });
  const firstProgressMs = Date.now() - t0;
  const first = await page.evaluate(() => document.getElementById('progress-episodes').textContent);

  // A look at the Runs view while it trains, then stop it from Control.
  await openTab(page, 'runs');
  await sleep(1500);
  const later = await page.evaluate(() => document.getElementById('progress-episodes').textContent);
  await page.screenshot({ path: path.join(opt.out, 'start_run_progress.png') }).catch(() => {});
  await openTab(page, 'control');
  await waitPage(page, '#stop-button enabled', () => !document.getElementById('stop-button').disabled, { timeout: 10000 });
  const tStop = Date.now();
  await page.click('#stop-button');
  const state = await waitPage(page, 'state interrupted or finished', () => {
    const s = document.getElementById('control-run-state').textContent;
    return s === 'interrupted' || s === 'finished' || s === 'failed' ? s : null;
  }, { timeout: opt.stopTimeout * 1000, polling: 200 });
  const stopMs = Date.now() - tStop;
  if (state === 'failed') {
    // Why, from the server: the trainer's error and the end of its log.
    const run = await getJson(`/api/runs/${encodeURIComponent(name)}`).catch(() => ({}));
    const log = (run.log || '').split('\n').slice(-15).join('\n');
    throw new Error(`after stop the run is "failed": ${run.error || '(no error)'}\n${log}`);
  }
  results.time_to_first_progress_ms = firstProgressMs;
  return {
    run: name,
    time_to_selected_ms: selectedMs,
    time_to_first_progress_ms: firstProgressMs,
    stop_to_state_ms: stopMs,
    final_state: state,
    details: `started ${name} (${opt.config}, ${opt.episodes} episodes): first progress "${first}" after ${firstProgressMs} ms, "${later}" 1.5 s later; stop → ${state} in ${stopMs} ms`,
  };
}

// ---------------- main ----------------

let browser;
let failed = false;
try {
  browser = await puppeteer.launch({
    executablePath: opt.chromium,
    headless: true,
    args: FLAGS,
    defaultViewport: VIEWPORT,
    protocolTimeout: 60000,
  });
  results.chromium = await browser.version();
  const page = await browser.newPage();
  page.setDefaultTimeout(15000);
  page.on('pageerror', (e) => {
    results.page_errors.push(e.message);
    currentErrors.push(e.message);
  });
  page.on('response', (r) => {
    if (r.status() >= 400) results.http_errors.push(`${r.status()} ${r.request().method()} ${r.url()}`);
  });
  page.on('console', (m) => {
    if (m.type() === 'error') results.console_errors.push(m.text());
  });

  const ok1 = await check(page, 'page_ready', () => pageReady(page), 30000);
  if (!ok1 && !(await page.$('#runs-list [data-run]'))) {
    throw new Error('the page never listed the runs; the other checks need it');
  }
  failed = !ok1;
  failed = !(await check(page, 'finished_run', () => finishedRun(page), 60000)) || failed;
  failed = !(await check(page, 'arm_try', () => armTry(page), 150000)) || failed;
  failed = !(await check(page, 'start_run', () => startRun(page), (opt.startTimeout + opt.stopTimeout + 60) * 1000)) || failed;
} catch (e) {
  console.log(`FAIL setup: ${e.message}`);
  results.checks.push({ name: 'setup', pass: false, reason: e.message });
  failed = true;
} finally {
  writeResults();
  if (browser) await withTimeout(browser.close(), 10000, 'closing Chromium').catch(() => browser.process()?.kill('SIGKILL'));
}
const n = results.checks.filter((c) => c.pass).length;
console.log(`${n}/${results.checks.length} checks passed; ${path.join(opt.out, 'browser_results.json')}`);
process.exit(failed ? 1 : 0);
