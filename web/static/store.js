// What the views share: the runs list, the selected run, the spec. Views listen for
//   'runs'     the list changed (store.runs)
//   'run'      one Run object changed (event.detail = the Run); from the list or the live stream
//   'selected' another run was selected (event.detail = its name or null)

class Store extends EventTarget {
  constructor() {
    super();
    this.runs = [];
    this.selected = null;
    this.spec = null;
    this.startedAt = new Map(); // run name -> when this page started it (ms)
  }

  /** Started from this page moments ago: its folder and stream may lag a little. */
  justStarted(name, withinMs = 15000) {
    const t = this.startedAt.get(name);
    return t !== undefined && Date.now() - t < withinMs;
  }

  run(name) {
    return this.runs.find((r) => r.name === name) ?? null;
  }

  setRuns(runs) {
    const before = new Map(this.runs.map((r) => [r.name, JSON.stringify(r)]));
    this.runs = runs;
    this.dispatchEvent(new CustomEvent('runs'));
    for (const r of runs) {
      if (before.get(r.name) !== JSON.stringify(r)) this.dispatchEvent(new CustomEvent('run', { detail: r }));
    }
  }

  /** Puts a Run object from the event stream into the list (it replaces the old one). */
  updateRun(run) {
    const i = this.runs.findIndex((r) => r.name === run.name);
    if (i >= 0) this.runs[i] = run;
    else this.runs.unshift(run);
    this.dispatchEvent(new CustomEvent('runs'));
    this.dispatchEvent(new CustomEvent('run', { detail: this.run(run.name) }));
  }

  select(name) {
    if (name === this.selected) return;
    this.selected = name;
    this.dispatchEvent(new CustomEvent('selected', { detail: name }));
  }
}

export const store = new Store();
