// Number formatting and the reading of eval.json. No DOM here: the browser test imports this
// module in Node to format the numbers exactly as the page does.

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

/** avg d of the paper's table: metres, 4 decimals (the paper prints 3; 4 keeps mm visible). */
export function fmtAvgD(metres) {
  return isNum(metres) ? metres.toFixed(4) : '–';
}

/** A success rate as the paper prints it: a fraction with 3 decimals. */
export function fmtRate(fraction) {
  return isNum(fraction) ? fraction.toFixed(3) : '–';
}

/** A fraction as a percentage, e.g. 0.9723 -> "97.2 %". */
export function fmtPercent(fraction) {
  return isNum(fraction) ? `${(fraction * 100).toFixed(1)} %` : '–';
}

/** A distance in millimetres: 2 decimals below 1 cm, 1 above. */
export function fmtMm(metres) {
  if (!isNum(metres)) return '–';
  const mm = metres * 1000;
  return `${mm.toFixed(Math.abs(mm) < 10 ? 2 : 1)} mm`;
}

/** A threshold as the paper names it: centimetres, e.g. 0.02 -> "2 cm", 0.015 -> "1.5 cm". */
export function fmtThreshold(metres) {
  if (!isNum(metres)) return '–';
  return `${Math.round(metres * 1000) / 10} cm`;
}

/** Metres with a fixed number of decimals (coordinates). */
export function fmtM(metres, digits = 3) {
  return isNum(metres) ? metres.toFixed(digits) : '–';
}

export function fmtInt(n) {
  return isNum(n) ? Math.round(n).toLocaleString('en-US') : '–';
}

export function fmtRate1(perSecond) {
  return isNum(perSecond) ? `${perSecond.toFixed(perSecond < 10 ? 2 : 1)}/s` : '–';
}

/** Seconds as "42s", "12m 05s", "3h 07m". */
export function fmtDuration(seconds) {
  if (!isNum(seconds)) return '–';
  const s = Math.round(seconds);
  if (s < 60) return `${s}s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m}m ${String(s % 60).padStart(2, '0')}s`;
  return `${Math.floor(m / 60)}h ${String(m % 60).padStart(2, '0')}m`;
}

export function fmtPoint(p, digits = 3) {
  return Array.isArray(p) ? `(${p.map((v) => fmtM(v, digits)).join(', ')})` : '–';
}

/**
 * The evaluation in one shape, whichever way it arrives: API.md's
 * {summary: {mean_distance, thresholds, success: [fraction]}, episodes: [...]} or the file
 * rl_client writes ({mean_distance, success: [{threshold, success_rate}], outcomes: [...]},
 * summary at the top level, `episodes` the count).
 * Returns null without an evaluation.
 */
export function evalSummary(ev) {
  if (!ev || typeof ev !== 'object') return null;
  const s = ev.summary && typeof ev.summary === 'object' ? ev.summary : ev;
  let thresholds = Array.isArray(s.thresholds) ? s.thresholds.slice() : [];
  let success = [];
  if (Array.isArray(s.success)) {
    if (s.success.length && typeof s.success[0] === 'object') {
      thresholds = s.success.map((r) => r.threshold);
      success = s.success.map((r) => r.success_rate ?? r.rate ?? r.success);
    } else {
      success = s.success.slice();
    }
  }
  const list = Array.isArray(ev.episodes) ? ev.episodes : Array.isArray(ev.outcomes) ? ev.outcomes : [];
  const count = isNum(s.episodes) ? s.episodes : isNum(ev.episodes) ? ev.episodes : list.length;
  return {
    mean_distance: s.mean_distance,
    median_distance: s.median_distance,
    std_distance: s.std_distance,
    max_distance: s.max_distance,
    thresholds,
    success,
    count,
    episodes: list,
    algorithm: ev.algorithm ?? s.algorithm,
    joints: ev.joints ?? s.joints,
    reward: ev.reward ?? s.reward,
    her: ev.her ?? s.her,
    training_episodes: ev.training_episodes ?? s.training_episodes,
    row_markdown: ev.row_markdown ?? null,
  };
}

/** The success threshold the scatter colours by: 2 cm if evaluated, else the tightest one. */
export function colourThreshold(summary) {
  const t = summary?.thresholds ?? [];
  if (t.some((v) => Math.abs(v - 0.02) < 1e-9)) return 0.02;
  return t.length ? Math.min(...t) : 0.02;
}
