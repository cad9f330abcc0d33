// The Runs view: the list (GET /api/runs), and the selected run (GET /api/runs/<name>) kept
// live by its event stream: progress numbers, learning curves, log, evaluation.

import { api, clearError, currentError, showError } from './api.js';
import { $, h, setBadge } from './dom.js';
import { store } from './store.js';
import { drawScatter, legend } from './scatter.js';
import {
  colourThreshold, evalSummary, fmtAvgD, fmtDuration, fmtInt, fmtMm, fmtPercent, fmtRate,
  fmtRate1, fmtThreshold,
} from './format.js';

const LOG_LIMIT = 256 * 1024; // characters kept in the log pane

let curves = null; // charts.js (uPlot) loads after the list is shown: see loadCurves()
let curvesLoading = null;
let source = null; // the EventSource of the selected run
let detail = null; // GET /api/runs/<name> of the selected run
let loadToken = 0;
let streamRetries = 0; // re-openings of a stream the server ended, for the selected run
let evalWatch = null;
let onTryTarget = null;

export function initRuns({ tryTarget }) {
  onTryTarget = tryTarget;
  $('runs-refresh').addEventListener('click', () => refreshList());
  $('scatter-colour').addEventListener('change', () => renderEval());
  $('eval-copy').addEventListener('click', copyMarkdown);
  $('runs-list').addEventListener('click', (ev) => {
    const li = ev.target.closest('[data-run]');
    if (li) location.hash = `#runs/${encodeURIComponent(li.dataset.run)}`;
  });
  $('runs-list').addEventListener('keydown', (ev) => {
    const li = ev.target.closest('[data-run]');
    if (li && (ev.key === 'Enter' || ev.key === ' ')) {
      ev.preventDefault();
      location.hash = `#runs/${encodeURIComponent(li.dataset.run)}`;
    }
  });

  store.addEventListener('runs', renderList);
  store.addEventListener('run', (ev) => {
    const run = ev.detail;
    if (run.name !== store.selected) return;
    renderHead(run);
    // The list says the evaluation or checkpoint changed: reload what the list does not carry.
    if (detail && (run.has_eval !== detail.has_eval || run.checkpoint_episodes !== detail.checkpoint_episodes)) {
      reloadDetail();
    }
  });
  store.addEventListener('selected', (ev) => openRun(ev.detail));
}

/** A trainer or evaluator process works on the run. */
export const isActive = (run) => run?.state === 'running' || run?.state === 'evaluating';

// ---------------- the list ----------------

let listError = null; // the message of a failed list request that the banner shows

/** Reloads the runs list; false if that failed (the banner says why). */
export async function refreshList() {
  try {
    const { runs } = await api.runs();
    store.setRuns(runs ?? []);
    if (listError && currentError() === listError) clearError(); // it recovered
    listError = null;
    return true;
  } catch (e) {
    listError = e.message;
    showError(e);
    return false;
  }
}

function progressFraction(p) {
  if (!p || !(p.total_episodes > 0)) return 0;
  return Math.min(1, p.episodes / p.total_episodes);
}

/** Fills one list element; the element itself stays, so clicks and focus survive updates. */
function fillRunItem(li, run) {
  const p = run.progress;
  const selected = run.name === store.selected;
  li.className = `run-item${selected ? ' selected' : ''}`;
  li.dataset.state = run.state;
  li.tabIndex = 0;
  li.setAttribute('role', 'button');
  if (selected) li.setAttribute('aria-current', 'true');
  else li.removeAttribute('aria-current');
  const badge = h('span', {});
  setBadge(badge, run.state);
  const parts = [
    h('div', { class: 'run-item-top' }, h('span', { class: 'run-item-name', title: run.name }, run.name), badge),
    h('div', { class: 'run-item-sub' }, [run.experiment, run.algorithm].filter(Boolean).join(' · ') || '–'),
  ];
  if (p) {
    parts.push(
      h('div', { class: 'bar thin' }, h('div', { style: { width: `${(progressFraction(p) * 100).toFixed(1)}%` } })),
      h('div', { class: 'run-item-nums' },
        h('span', { title: 'episodes' }, `${fmtInt(p.episodes)} / ${fmtInt(p.total_episodes)}`),
        h('span', { title: 'episodes per second' }, fmtRate1(p.episodes_per_s))),
      h('div', { class: 'run-item-nums' },
        h('span', { title: 'curriculum threshold' }, `thr ${fmtThreshold(p.threshold)}`),
        h('span', { title: 'rolling success' }, `✓ ${fmtPercent(p.rolling_success)}`),
        h('span', { title: 'rolling distance' }, `d ${fmtMm(p.rolling_distance)}`)),
    );
  } else if (run.state === 'failed' && run.error) {
    parts.push(h('div', { class: 'run-item-error', title: run.error }, run.error));
  } else {
    parts.push(h('div', { class: 'run-item-sub muted' }, isActive(run) ? 'waiting for the first report…' : 'no progress reported'));
  }
  li.replaceChildren(...parts);
}

const drawn = new WeakMap(); // list element -> what it shows

function renderList() {
  const ul = $('runs-list');
  if (!store.runs.length) {
    ul.replaceChildren(h('li', { class: 'placeholder' }, 'No runs yet. Start one in Control.'));
    return;
  }
  ul.querySelectorAll(':scope > :not([data-run])').forEach((el) => el.remove());
  const existing = new Map([...ul.children].map((li) => [li.dataset.run, li]));
  let prev = null;
  for (const run of store.runs) {
    let li = existing.get(run.name);
    existing.delete(run.name);
    if (!li) {
      li = document.createElement('li');
      li.dataset.run = run.name;
    }
    const sig = `${run.name === store.selected}${JSON.stringify(run)}`;
    if (drawn.get(li) !== sig) {
      fillRunItem(li, run);
      drawn.set(li, sig);
    }
    const at = prev ? prev.nextSibling : ul.firstChild;
    if (at !== li) ul.insertBefore(li, at);
    prev = li;
  }
  for (const li of existing.values()) li.remove();
}

// ---------------- the selected run ----------------

/** The learning curves' module, off the path to the first list. */
function loadCurves() {
  curvesLoading ??= import('./charts.js').then((m) => {
    curves = new m.Curves($('curve'));
    return curves;
  });
  return curvesLoading;
}

function closeStream() {
  if (source) source.close();
  source = null;
  setLive('');
}

function setLive(what) {
  const el = $('run-live');
  el.className = `live ${what}`;
  el.textContent = { live: 'live', reconnecting: 'reconnecting…', '': '' }[what] ?? what;
}

async function openRun(name, { retry = false } = {}) {
  if (!retry) streamRetries = 0;
  closeStream();
  stopEvalWatch();
  detail = null;
  const token = ++loadToken;
  renderList();
  if (!name) {
    document.title = 'Reach';
    $('run-body').hidden = true;
    $('run-empty').hidden = false;
    return;
  }
  $('run-empty').hidden = true;
  $('run-body').hidden = false;
  $('run-name').textContent = name;
  const known = store.run(name);
  if (known) renderHead(known);
  else setBadge($('run-state'), 'loading');
  curves?.set([]);
  $('curve-note').textContent = 'loading…';
  $('run-log').textContent = '';
  $('run-config').textContent = '';
  renderEval();

  // The stream first, its events held until the snapshot is in, so nothing falls in between.
  const held = [];
  let ready = false;
  const es = new EventSource(api.eventsUrl(name));
  source = es;
  const on = (type, fn) => es.addEventListener(type, (ev) => {
    if (source !== es) return;
    let data;
    try {
      data = JSON.parse(ev.data);
    } catch {
      showError(`event "${type}" of ${name}: data is not JSON`);
      return;
    }
    if (ready) fn(data);
    else held.push(() => fn(data));
  });
  on('progress', (run) => store.updateRun(run));
  // {"reset": true} carries the whole curve (the first event, and after a resume cut the
  // metrics back to its checkpoint); otherwise the rows are new.
  on('metrics', (m) => (m.reset ? resetMetrics(m.rows ?? []) : appendMetrics(m.rows ?? [])));
  on('log', (m) => appendLog(m.text ?? ''));
  on('state', (run) => {
    store.updateRun(run);
    reloadDetail();
  });
  on('eval', () => reloadDetail()); // not in API.md; harmless if it never comes
  es.onopen = () => source === es && setLive('live');
  es.onerror = () => {
    if (source !== es) return;
    if (es.readyState !== EventSource.CLOSED) return setLive('reconnecting'); // it retries itself
    // Refused (not an event stream, e.g. a 404 for a run whose folder is not there yet):
    // EventSource gives up, so open the run again a few times, more slowly each time.
    setLive('closed');
    if (streamRetries < 6) {
      const wait = 1000 * 2 ** streamRetries++;
      setTimeout(() => source === es && store.selected === name && openRun(name, { retry: true }), wait);
    }
  };

  const [d, c] = await Promise.allSettled([fetchRun(name), loadCurves()]);
  if (token !== loadToken) return;
  if (c.status === 'rejected') showError(`the learning curves (uPlot) did not load: ${c.reason?.message ?? c.reason}`);
  if (d.status === 'fulfilled') {
    applyDetail(d.value);
  } else {
    showError(d.reason);
    $('curve-note').textContent = '';
  }
  if (token !== loadToken) return;
  ready = true;
  for (const f of held.splice(0)) f();
}

/** GET /api/runs/<name>; a run this page just started may take a moment to appear. */
async function fetchRun(name) {
  for (;;) {
    try {
      return await api.run(name);
    } catch (e) {
      if (!(e.status === 404 && store.justStarted(name))) throw e;
      await new Promise((r) => setTimeout(r, 500));
    }
  }
}

function applyDetail(d) {
  detail = d;
  const { config_yaml, metrics, eval: _e, eval_markdown, log, ...run } = d;
  store.updateRun(run);
  curves?.set(metrics ?? []);
  noteCurves();
  $('run-log').textContent = '';
  appendLog(log ?? '');
  $('run-config').textContent = config_yaml ?? '';
  renderEval();
}

let reloadPending = null;
function reloadDetail() {
  const name = store.selected;
  if (!name || reloadPending) return;
  reloadPending = setTimeout(async () => {
    reloadPending = null;
    try {
      const d = await api.run(name);
      if (name === store.selected) applyDetail(d);
    } catch (e) {
      showError(e);
    }
  }, 200);
}

function renderHead(run) {
  setBadge($('run-state'), run.state);
  document.title = `${run.name} · ${run.state} — Reach`;
  const meta = [
    run.experiment && `experiment ${run.experiment}`,
    run.algorithm,
    run.checkpoint_episodes != null ? `checkpoint at ${fmtInt(run.checkpoint_episodes)} episodes` : 'no checkpoint',
    isActive(run) && run.pid ? `pid ${run.pid}` : null,
  ].filter(Boolean);
  const metaEl = $('run-meta');
  metaEl.replaceChildren(meta.join(' · '));
  if (run.has_eval) {
    metaEl.append(' · ',
      h('a', { href: api.fileUrl(run.name, 'eval/learning_curves.png'), target: '_blank' }, 'learning_curves.png'), ' · ',
      h('a', { href: api.fileUrl(run.name, 'eval/eval_targets.png'), target: '_blank' }, 'eval_targets.png'), ' · ',
      h('a', { href: api.fileUrl(run.name, 'eval/eval.md'), target: '_blank' }, 'eval.md'));
  }
  const err = $('run-error');
  err.hidden = !run.error;
  err.textContent = run.error ?? '';
  err.classList.toggle('warning', run.state !== 'failed');

  const p = run.progress;
  const eps = $('progress-episodes');
  eps.textContent = p ? `${fmtInt(p.episodes)} / ${fmtInt(p.total_episodes)}` : isActive(run) ? 'waiting…' : '–';
  eps.dataset.episodes = p ? String(p.episodes) : '0';
  $('progress-bar').style.width = `${(progressFraction(p) * 100).toFixed(2)}%`;
  $('progress-bar').className = isActive(run) ? 'running' : '';
  $('progress-rate').textContent = p ? fmtRate1(p.episodes_per_s) : '–';
  $('progress-threshold').textContent = p ? fmtThreshold(p.threshold) : '–';
  $('progress-success').textContent = p ? fmtPercent(p.rolling_success) : '–';
  $('progress-distance').textContent = p ? fmtMm(p.rolling_distance) : '–';
  // The trainer counts stages from 0 (its progress line prints stage + 1).
  $('progress-stage').textContent = p && p.stages ? `${p.stage + 1} / ${p.stages}` : '–';
  $('progress-wall').textContent = p ? fmtDuration(p.wall_time_s) : '–';
}

function appendMetrics(rows) {
  if (curves?.append(rows)) noteCurves();
}

function resetMetrics(rows) {
  curves?.set(rows);
  noteCurves();
}

function noteCurves() {
  $('curve-note').textContent = curves?.rows ? `${fmtInt(curves.rows)} points` : 'no metrics yet';
}

function appendLog(text) {
  if (!text) return;
  const pre = $('run-log');
  const follow = $('log-follow').checked;
  pre.append(text);
  if (pre.textContent.length > LOG_LIMIT) {
    pre.textContent = pre.textContent.slice(-LOG_LIMIT);
  }
  if (follow) pre.scrollTop = pre.scrollHeight;
}

// ---------------- evaluation ----------------

function renderEval() {
  const table = $('eval-table');
  const s = evalSummary(detail?.eval);
  const md = detail?.eval_markdown;
  const has = Boolean(s) || Boolean(md);
  $('eval-empty').hidden = has;
  $('eval-content').hidden = !has;
  $('eval-copy').hidden = !(md || s?.row_markdown);
  table.replaceChildren();
  $('eval-stats').replaceChildren();
  $('eval-scatter').replaceChildren();
  $('scatter-legend').replaceChildren();
  $('eval-note').textContent = '';
  if (!has) {
    $('eval-empty').textContent = detail?.checkpoint_episodes != null
      ? 'No evaluation yet: Control → Evaluate runs reach-agent eval on the latest checkpoint.'
      : 'No evaluation yet.';
    return;
  }
  if (!s) {
    table.append(...markdownTable(md));
    return;
  }
  buildPaperTable(table, s);
  $('eval-note').textContent = `${fmtInt(s.count)} targets`;

  const stats = $('eval-stats');
  const stat = (k, v) => stats.append(h('dt', {}, k), h('dd', {}, v));
  stat('mean', fmtMm(s.mean_distance));
  if (s.median_distance != null) stat('median', fmtMm(s.median_distance));
  if (s.std_distance != null) stat('std', fmtMm(s.std_distance));
  if (s.max_distance != null) stat('max', fmtMm(s.max_distance));

  const mode = $('scatter-colour').value;
  const threshold = colourThreshold(s);
  $('scatter-colour').options[0].textContent = `success at ${fmtThreshold(threshold)}`;
  if (!s.episodes.length) {
    $('eval-scatter').append(h('div', { class: 'empty small' }, 'The evaluation lists no targets.'));
    return;
  }
  const info = drawScatter($('eval-scatter'), {
    summary: s,
    spec: store.spec,
    mode,
    threshold,
    onPick: (e) => onTryTarget?.(store.selected, e.target[0], e.target[1]),
  });
  legend($('scatter-legend'), { mode, threshold, ...info });
}

/** The paper's table: algo | joints | reward | HER | avg d | success at each threshold | episodes. */
function buildPaperTable(table, s) {
  const run = store.run(store.selected) ?? {};
  const her = s.her == null ? '–' : s.her ? 'yes' : 'no';
  const head = ['algo', 'joints', 'reward', 'HER', 'avg d (m)', ...s.thresholds.map(fmtThreshold), 'episodes'];
  const cells = [
    [s.algorithm ?? run.algorithm ?? '–', 'algo'],
    [s.joints ?? '–', 'joints'],
    [s.reward ?? '–', 'reward'],
    [her, 'her'],
    [fmtAvgD(s.mean_distance), 'avg-d'],
    ...s.success.map((v, i) => [fmtRate(v), `success-${s.thresholds[i]}`]),
    [fmtInt(s.training_episodes ?? run.checkpoint_episodes), 'episodes'],
  ];
  table.append(
    h('thead', {}, h('tr', {}, head.map((t, i) => h('th', { class: i >= 4 ? 'num' : null, title: i === head.length - 1 ? 'training episodes' : null }, t)))),
    h('tbody', {}, h('tr', {}, cells.map(([v, col], i) => h('td', { class: i >= 4 ? 'num' : null, dataset: { col } }, v)))),
  );
}

/** A Markdown table (eval.md) as thead/tbody rows. */
export function markdownTable(md) {
  const lines = md.split('\n').map((l) => l.trim()).filter((l) => l.startsWith('|'));
  const rows = lines.filter((l) => !/^\|[\s:|-]+\|$/.test(l)).map((l) => l.replace(/^\||\|$/g, '').split('|').map((c) => c.trim()));
  if (!rows.length) return [];
  const [head, ...body] = rows;
  return [
    h('thead', {}, h('tr', {}, head.map((c) => h('th', {}, c)))),
    h('tbody', {}, body.map((r) => h('tr', {}, r.map((c) => h('td', {}, c))))),
  ];
}

async function copyMarkdown() {
  const s = evalSummary(detail?.eval);
  const text = detail?.eval_markdown ?? s?.row_markdown ?? '';
  try {
    await navigator.clipboard.writeText(text);
    $('eval-copy').textContent = 'Copied';
    setTimeout(() => ($('eval-copy').textContent = 'Copy Markdown'), 1500);
  } catch (e) {
    showError(`could not copy to the clipboard: ${e.message}`);
  }
}

// ---------------- after Control → Evaluate ----------------

/**
 * API.md sends no event when `reach-agent eval` ends; until the run's eval changes, its
 * detail is reloaded every few seconds (at most an hour).
 */
export function watchEval(name) {
  stopEvalWatch();
  const before = JSON.stringify(evalSummary(name === store.selected ? detail?.eval : null)?.mean_distance ?? null);
  const started = Date.now();
  evalWatch = setInterval(async () => {
    if (name !== store.selected || Date.now() - started > 3600e3) return stopEvalWatch();
    try {
      const d = await api.run(name);
      const now = JSON.stringify(evalSummary(d.eval)?.mean_distance ?? null);
      if (now !== before || JSON.stringify(d.eval) !== JSON.stringify(detail?.eval)) {
        stopEvalWatch();
        if (name === store.selected) applyDetail(d);
      }
    } catch (e) {
      stopEvalWatch();
      showError(e);
    }
  }, 3000);
}

function stopEvalWatch() {
  if (evalWatch) clearInterval(evalWatch);
  evalWatch = null;
}

/** Draws the evaluation again (the spec, with the table's outline, came in). */
export function rerenderEval() {
  if (detail) renderEval();
}
