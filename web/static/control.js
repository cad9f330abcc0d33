// The Control view: start a run from a config (POST /api/runs), and stop, resume or evaluate
// the selected run. Every refusal of the API is shown in #error.

import { api, clearError, guarded, showError } from './api.js';
import { $, h, setBadge } from './dom.js';
import { store } from './store.js';
import { fmtInt, fmtPercent, fmtMm } from './format.js';
import { isActive, refreshList, watchEval } from './runs.js';

const NAME_RE = /^[A-Za-z0-9._-]+$/;

export function initControl() {
  $('start-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    startRun();
  });
  $('start-config').addEventListener('change', suggestName);
  $('control-run-select').addEventListener('change', (ev) => {
    const name = ev.target.value;
    if (name) location.hash = `#control/${encodeURIComponent(name)}`;
  });
  $('stop-button').addEventListener('click', () => act('stop'));
  $('resume-button').addEventListener('click', () => act('resume'));
  $('eval-button').addEventListener('click', () => act('eval'));
  store.addEventListener('runs', renderRunSelect);
  store.addEventListener('selected', renderSelected);
  store.addEventListener('run', (ev) => ev.detail.name === store.selected && renderSelected());
  renderSelected();
}

export async function loadConfigs() {
  const sel = $('start-config');
  try {
    const { configs } = await api.configs();
    const prev = sel.value;
    sel.replaceChildren(...(configs ?? []).map((c) => h('option', { value: c.name, title: c.path }, c.name)));
    if (prev && (configs ?? []).some((c) => c.name === prev)) sel.value = prev;
    else if ((configs ?? []).some((c) => c.name === 'default')) sel.value = 'default';
    suggestName();
  } catch (e) {
    showError(e);
  }
}

/** The placeholder of the name field: CONFIG_s1, or the next free sN. */
function suggestName() {
  const config = $('start-config').value;
  if (!config) return;
  let n = 1;
  while (store.run(`${config}_s${n}`)) n++;
  $('start-name').placeholder = `${config}_s${n}`;
}

function parseOverrides(text) {
  const lines = text.split('\n').map((l) => l.trim()).filter((l) => l && !l.startsWith('#'));
  const bad = lines.filter((l) => !/^[^=\s]+=/.test(l));
  if (bad.length) throw new Error(`overrides: "${bad[0]}" is not key=value`);
  return lines;
}

async function startRun() {
  clearError();
  const button = $('start-button');
  try {
    const config = $('start-config').value;
    if (!config) throw new Error('choose a config (GET /api/configs listed none?)');
    const name = $('start-name').value.trim() || $('start-name').placeholder;
    if (!NAME_RE.test(name) || name === '.' || name === '..') {
      throw new Error(`run name "${name}": use letters, digits, ".", "_" and "-" only`);
    }
    const body = { config, name, overrides: parseOverrides($('start-overrides').value) };
    const episodes = $('start-episodes').value.trim();
    if (episodes) {
      const n = Number(episodes);
      if (!Number.isInteger(n) || n < 1) throw new Error(`episodes "${episodes}": a positive whole number`);
      body.episodes = n;
    }
    button.disabled = true;
    button.textContent = 'Starting…';
    const res = await api.startRun(body);
    const started = res?.name ?? name;
    store.startedAt.set(started, Date.now());
    note(`started ${started}`);
    $('start-name').value = '';
    await refreshList();
    location.hash = `#control/${encodeURIComponent(started)}`;
  } catch (e) {
    showError(e);
  } finally {
    button.disabled = false;
    button.textContent = 'Start';
    suggestName();
  }
}

async function act(what) {
  const name = store.selected;
  if (!name) return showError('select a run first');
  clearError();
  const buttons = ['stop-button', 'resume-button', 'eval-button'].map($);
  buttons.forEach((b) => (b.disabled = true));
  await guarded(async () => {
    if (what === 'stop') {
      await api.stopRun(name);
      note(`stop sent to ${name}: it checkpoints and exits`);
    } else if (what === 'resume') {
      await api.resumeRun(name);
      store.startedAt.set(name, Date.now());
      note(`resuming ${name}`);
    } else {
      const n = Number($('eval-episodes').value);
      if (!Number.isInteger(n) || n < 1) throw new Error('evaluation targets: a positive whole number');
      await api.evalRun(name, n);
      note(`evaluating ${name} on ${n} targets; the Runs view shows the result when it ends`);
      watchEval(name);
    }
    await refreshList();
  });
  renderSelected();
}

function note(text) {
  $('control-note').textContent = text;
}

function renderRunSelect() {
  const sel = $('control-run-select');
  const options = [h('option', { value: '' }, store.runs.length ? '— choose a run —' : '— no runs —'),
    ...store.runs.map((r) => h('option', { value: r.name }, `${r.name} (${r.state})`))];
  sel.replaceChildren(...options);
  sel.value = store.selected && store.run(store.selected) ? store.selected : '';
  suggestName();
}

function renderSelected() {
  const run = store.selected ? store.run(store.selected) : null;
  const sel = $('control-run-select');
  if (sel.value !== (store.selected ?? '')) sel.value = store.selected && run ? store.selected : '';
  setBadge($('control-run-state'), run?.state ?? (store.selected ? 'loading' : null));
  const p = run?.progress;
  $('control-run-progress').textContent = !run ? 'no run selected'
    : p ? `${fmtInt(p.episodes)} / ${fmtInt(p.total_episodes)} episodes · success ${fmtPercent(p.rolling_success)} · distance ${fmtMm(p.rolling_distance)}`
      : isActive(run) ? 'waiting for the first report…' : 'no progress reported';
  const active = isActive(run);
  $('stop-button').disabled = !active;
  $('resume-button').disabled = !run || active;
  $('eval-button').disabled = !run || active || run.checkpoint_episodes == null;
  $('eval-button').title = run && run.checkpoint_episodes == null ? 'the run has no checkpoint yet' : 'reach-agent eval on the latest checkpoint';
}
