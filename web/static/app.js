// Reach in the browser: tabs (Runs, Arm, Control) addressed by the URL's hash
// (#runs/NAME, #arm/NAME, #control/NAME), the health pill, and the periodic list refresh.
// The Arm view (three.js) is loaded when it is first opened.

import { api, initErrorBanner, showError } from './api.js';
import { $ } from './dom.js';
import { store } from './store.js';
import { initRuns, refreshList, rerenderEval } from './runs.js';
import { initControl, loadConfigs } from './control.js';

const TABS = ['runs', 'arm', 'control'];
const LIST_POLL_MS = 5000;
const HEALTH_POLL_MS = 15000;

initErrorBanner();
const listed = refreshList(); // first: the list is what the page shows first
initRuns({ tryTarget: tryOnArm });
initControl();

const specReady = api.spec().then((spec) => {
  store.spec = spec;
  rerenderEval();
  return spec;
}, (e) => {
  showError(e);
  return null;
});
loadConfigs();
health();

// ---------------- tabs and the hash ----------------

let tab = 'runs';

function parseHash() {
  const [head, ...rest] = location.hash.replace(/^#/, '').split('/');
  return {
    tab: TABS.includes(head) ? head : 'runs',
    run: rest.length && rest[0] ? decodeURIComponent(rest.join('/')) : null,
  };
}

function route() {
  const want = parseHash();
  tab = want.tab;
  for (const v of document.querySelectorAll('[data-view]')) v.hidden = v.dataset.view !== tab;
  for (const a of document.querySelectorAll('[data-tab]')) {
    const on = a.dataset.tab === tab;
    a.classList.toggle('active', on);
    a.setAttribute('aria-selected', String(on));
  }
  if (want.run) store.select(want.run);
  if (tab === 'arm') {
    ensureArm().then((m) => m && want.run && m.chooseTryRun(want.run));
  }
}

function updateTabLinks() {
  const suffix = store.selected ? `/${encodeURIComponent(store.selected)}` : '';
  for (const a of document.querySelectorAll('[data-tab]')) a.href = `#${a.dataset.tab}${suffix}`;
}

// ---------------- the Arm view, loaded on demand ----------------

let armLoading = null;

function ensureArm() {
  if (!armLoading) {
    armLoading = (async () => {
      const [m, spec] = await Promise.all([import('./arm.js'), specReady]);
      if (!spec) throw new Error('the Arm view needs GET /api/spec, which failed');
      m.renderTryRuns();
      store.addEventListener('runs', m.renderTryRuns);
      store.addEventListener('selected', (ev) => ev.detail && m.chooseTryRun(ev.detail));
      await m.initArm(spec);
      return m;
    })().catch((e) => {
      showError(e);
      armLoading = null; // opening the tab again retries
      return null;
    });
  }
  return armLoading;
}

/** From the evaluation scatter: try one target on the arm. */
async function tryOnArm(run, x, y) {
  location.hash = `#arm/${encodeURIComponent(run)}`;
  const m = await ensureArm();
  if (!m) return;
  m.chooseTryRun(run);
  m.setTarget(x, y);
  m.tryTarget();
}

// ---------------- health and polling ----------------

async function health() {
  const el = $('health');
  const text = $('health-text');
  try {
    const h = await api.health();
    el.className = `health ${h.server_up ? 'up' : 'down'}`;
    text.textContent = `reach-server ${h.server ?? ''} ${h.server_up ? 'up' : 'down'}`;
    el.title = `reach-web ${h.version ?? ''}; reach-server at ${h.server ?? '?'} is ${h.server_up ? 'answering' : 'not answering (the Arm view needs it)'}`;
  } catch (e) {
    el.className = 'health error';
    text.textContent = 'reach-web unreachable';
    el.title = e.message;
  }
}

// ---------------- start ----------------

store.addEventListener('selected', updateTabLinks);
window.addEventListener('hashchange', route);
route();

// With nothing chosen, show the newest run.
listed.then(() => {
  if (!store.selected && store.runs.length && tab === 'runs') {
    history.replaceState(null, '', `#runs/${encodeURIComponent(store.runs[0].name)}`);
    route();
  }
});

let healthy = true;
setInterval(async () => {
  if (document.visibilityState !== 'visible') return;
  const ok = await refreshList();
  if (ok !== healthy) health(); // went away or came back: say so at once
  healthy = ok;
}, LIST_POLL_MS);
setInterval(() => {
  if (document.visibilityState === 'visible') health();
}, HEALTH_POLL_MS);
