// The reach-web API (web/API.md): JSON requests whose errors become exceptions with the
// server's message, the error banner, and the per-run event stream.

export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

// reach-web takes a POST only from its own origin (the browser's Origin header) and only with
// a JSON body: a body-less POST (stop, resume) sends no Content-Type at all.
async function request(method, path, body) {
  const init = { method, headers: { Accept: 'application/json' } };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  return answer(method, path, fetch(path, init));
}

/** The JSON of a fetch, or an ApiError with the server's {"error": ...}. */
async function answer(method, path, pending) {
  let res;
  try {
    res = await pending;
  } catch (e) {
    throw new ApiError(0, `${method} ${path}: reach-web does not answer (${e.message})`);
  }
  const text = await res.text();
  let data = null;
  if (text) {
    try {
      data = JSON.parse(text);
    } catch {
      if (res.ok) throw new ApiError(res.status, `${method} ${path}: the answer is not JSON`);
    }
  }
  if (!res.ok) {
    const why = data && typeof data.error === 'string' ? data.error : text.trim().slice(0, 300) || res.statusText;
    throw new ApiError(res.status, `${method} ${path} → ${res.status}: ${why}`);
  }
  return data;
}

const enc = encodeURIComponent;

export const api = {
  health: () => request('GET', '/api/health'),
  spec: () => request('GET', '/api/spec'),
  configs: () => request('GET', '/api/configs'),
  runs: () => {
    // The first list comes from the request index.html started early.
    const early = window.reachPrefetch?.runs;
    if (early) {
      window.reachPrefetch.runs = null;
      return answer('GET', '/api/runs', early);
    }
    return request('GET', '/api/runs');
  },
  run: (name) => request('GET', `/api/runs/${enc(name)}`),
  startRun: (body) => request('POST', '/api/runs', body),
  stopRun: (name) => request('POST', `/api/runs/${enc(name)}/stop`),
  resumeRun: (name) => request('POST', `/api/runs/${enc(name)}/resume`),
  evalRun: (name, episodes) => request('POST', `/api/runs/${enc(name)}/eval`, { episodes }),
  tryTarget: (body) => request('POST', '/api/try', body),
  eventsUrl: (name) => `/api/runs/${enc(name)}/events`,
  fileUrl: (name, file) => `/api/runs/${enc(name)}/files/${file}`,
};

// ---------- the error banner (#error): every failure is shown, none is swallowed ----------

let errorEl = null;
let errorText = null;

export function initErrorBanner() {
  errorEl = document.getElementById('error');
  errorText = document.getElementById('error-text');
  document.getElementById('error-close').addEventListener('click', clearError);
}

export function showError(err) {
  const msg = err instanceof Error ? err.message : String(err);
  console.error(msg);
  if (!errorEl) return;
  if (!errorEl.hidden && errorText.textContent === msg) return; // already shown
  errorText.textContent = msg;
  errorEl.hidden = false;
  errorEl.classList.remove('flash');
  void errorEl.offsetWidth; // restart the highlight animation for a repeated error
  errorEl.classList.add('flash');
}

/** The message the banner shows, or null. */
export function currentError() {
  return errorEl && !errorEl.hidden ? errorText.textContent : null;
}

export function clearError() {
  if (!errorEl) return;
  errorEl.hidden = true;
  errorText.textContent = '';
}

/** Runs an async action, showing its error; returns its result or undefined. */
export async function guarded(fn) {
  try {
    return await fn();
  } catch (e) {
    showError(e);
    return undefined;
  }
}
