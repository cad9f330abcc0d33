// The evaluation targets on the table, in table coordinates (x to the right, y up, like
// eval/eval_targets.png), coloured by success at a threshold or by distance. Hovering a point
// shows its target, achieved position and distance; clicking it asks to try that target.

import { svg, h } from './dom.js';
import { fmtMm, fmtPoint, fmtThreshold } from './format.js';

const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
export function viridis(f) {
  const t = Math.min(1, Math.max(0, f)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(t));
  const a = VIRIDIS[i], b = VIRIDIS[i + 1], u = t - i;
  return `rgb(${a.map((v, k) => Math.round(v + (b[k] - v) * u)).join(',')})`;
}

const HIT = '#1f9d55';
const MISS = '#dc2626';
const SIZE = 440; // viewBox pixels of the plotting square
const PAD = { left: 46, right: 12, top: 12, bottom: 40 };

/**
 * container: #eval-scatter. summary: evalSummary(eval). spec: /api/spec (may be null).
 * mode: 'success' | 'distance'. threshold: metres. onPick(episode) on click.
 */
export function drawScatter(container, { summary, spec, mode, threshold, onPick }) {
  container.replaceChildren();
  const eps = summary?.episodes ?? [];
  const table = spec?.table;

  // The region: the table if known, else the targets, with a margin; a square.
  let x0, x1, y0, y1;
  if (table?.min_corner && table?.max_corner) {
    [x0, y0] = table.min_corner; [x1, y1] = table.max_corner;
  } else {
    x0 = Math.min(...eps.map((e) => e.target[0]), -0.5); x1 = Math.max(...eps.map((e) => e.target[0]), 0.5);
    y0 = Math.min(...eps.map((e) => e.target[1]), -0.5); y1 = Math.max(...eps.map((e) => e.target[1]), 0.5);
  }
  const span = Math.max(x1 - x0, y1 - y0) + 0.04;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const X0 = cx - span / 2, Y1 = cy + span / 2;
  const k = SIZE / span;
  const px = (x) => PAD.left + (x - X0) * k;
  const py = (y) => PAD.top + (Y1 - y) * k;

  const W = PAD.left + SIZE + PAD.right, H = PAD.top + SIZE + PAD.bottom;
  const root = svg('svg', { viewBox: `0 0 ${W} ${H}`, class: 'scatter-svg', role: 'img', 'aria-label': 'evaluation targets' });

  // Axes: ticks every 0.2 m.
  const axes = svg('g', { class: 'axes' });
  axes.append(svg('rect', { x: PAD.left, y: PAD.top, width: SIZE, height: SIZE, class: 'frame' }));
  for (let v = Math.ceil((X0) / 0.2) * 0.2; v <= X0 + span + 1e-9; v += 0.2) {
    const x = px(v);
    axes.append(svg('line', { x1: x, x2: x, y1: PAD.top, y2: PAD.top + SIZE, class: 'grid' }));
    axes.append(svg('text', { x, y: PAD.top + SIZE + 16, class: 'tick', 'text-anchor': 'middle' }, (+v.toFixed(1)).toString()));
  }
  for (let v = Math.ceil((Y1 - span) / 0.2) * 0.2; v <= Y1 + 1e-9; v += 0.2) {
    const y = py(v);
    axes.append(svg('line', { x1: PAD.left, x2: PAD.left + SIZE, y1: y, y2: y, class: 'grid' }));
    axes.append(svg('text', { x: PAD.left - 6, y: y + 4, class: 'tick', 'text-anchor': 'end' }, (+v.toFixed(1)).toString()));
  }
  axes.append(svg('text', { x: PAD.left + SIZE / 2, y: H - 6, class: 'axis-label', 'text-anchor': 'middle' }, 'x (m)'));
  axes.append(svg('text', { x: 12, y: PAD.top + SIZE / 2, class: 'axis-label', 'text-anchor': 'middle', transform: `rotate(-90 12 ${PAD.top + SIZE / 2})` }, 'y (m)'));
  root.append(axes);

  if (table?.min_corner) {
    root.append(svg('rect', {
      x: px(table.min_corner[0]), y: py(table.max_corner[1]),
      width: (table.max_corner[0] - table.min_corner[0]) * k, height: (table.max_corner[1] - table.min_corner[1]) * k, class: 'table-top',
    }));
  }
  if (table?.base_exclusion_centre) {
    const [bx, by] = table.base_exclusion_centre;
    root.append(svg('circle', { cx: px(bx), cy: py(by), r: table.base_exclusion_radius * k, class: 'base-circle' }));
    root.append(svg('text', { x: px(bx), y: py(by) + 4, class: 'base-label', 'text-anchor': 'middle' }, 'base'));
  }

  // Colour scale of the distance mode: up to the worst distance in whole cm, 2 to 50 cm.
  const maxD = Math.min(0.5, Math.max(0.02, Math.ceil(Math.max(0, ...eps.map((e) => e.distance)) * 100) / 100));
  const colour = (e) => (mode === 'distance' ? viridis(e.distance / maxD) : e.distance < threshold ? HIT : MISS);

  // Worst last, so misses are not hidden under hits.
  const order = eps.map((e, i) => i).sort((a, b) => eps[a].distance - eps[b].distance);
  const points = svg('g', { class: 'points' });
  for (const i of order) {
    const e = eps[i];
    const [tx, ty] = e.target;
    if (e.distance >= threshold && Array.isArray(e.achieved)) {
      points.append(svg('line', { x1: px(tx), y1: py(ty), x2: px(e.achieved[0]), y2: py(e.achieved[1]), class: 'miss-line' }));
    }
    points.append(svg('circle', { cx: px(tx), cy: py(ty), r: 5.5, fill: colour(e), class: 'point', dataset: { index: i } }));
  }
  root.append(points);
  container.append(root);

  // Tooltip.
  const tip = h('div', { class: 'tooltip', id: 'scatter-tooltip', role: 'tooltip', hidden: true });
  container.append(tip);
  const show = (ev) => {
    const c = ev.target.closest('circle.point');
    if (!c) return;
    const e = eps[Number(c.dataset.index)];
    const ok = e.distance < threshold;
    tip.replaceChildren(
      h('div', { class: 'tip-title' }, `target ${Number(c.dataset.index) + 1} of ${eps.length}`),
      h('div', {}, h('span', { class: 'k' }, 'target'), ' ', fmtPoint(e.target)),
      h('div', {}, h('span', { class: 'k' }, 'achieved'), ' ', fmtPoint(e.achieved)),
      h('div', {}, h('span', { class: 'k' }, 'distance'), ' ', h('b', {}, fmtMm(e.distance)),
        h('span', { class: ok ? 'hit' : 'miss' }, ok ? ` ✓ < ${fmtThreshold(threshold)}` : ` ✗ ≥ ${fmtThreshold(threshold)}`)),
      e.steps != null ? h('div', {}, h('span', { class: 'k' }, 'steps'), ' ', String(e.steps)) : null,
      onPick ? h('div', { class: 'tip-hint' }, 'click: try this target on the arm') : null,
    );
    tip.hidden = false;
    const box = container.getBoundingClientRect();
    const pt = c.getBoundingClientRect();
    let left = pt.left - box.left + 14, top = pt.top - box.top - 8;
    if (left + 230 > box.width) left = pt.left - box.left - 230;
    tip.style.left = `${Math.max(0, left)}px`;
    tip.style.top = `${Math.max(0, top)}px`;
    points.querySelectorAll('.point.hover').forEach((p) => p.classList.remove('hover'));
    c.classList.add('hover');
  };
  points.addEventListener('mouseover', show);
  points.addEventListener('mouseout', (ev) => {
    if (ev.relatedTarget?.closest?.('circle.point')) return;
    tip.hidden = true;
    points.querySelectorAll('.point.hover').forEach((p) => p.classList.remove('hover'));
  });
  if (onPick) {
    points.addEventListener('click', (ev) => {
      const c = ev.target.closest('circle.point');
      if (c) onPick(eps[Number(c.dataset.index)]);
    });
  }

  return { maxD, hits: eps.filter((e) => e.distance < threshold).length, total: eps.length };
}

export function legend(el, { mode, threshold, maxD, hits, total }) {
  el.replaceChildren();
  if (!total) return;
  if (mode === 'distance') {
    const stops = [0, 0.25, 0.5, 0.75, 1].map((f) => `${viridis(f)} ${f * 100}%`).join(', ');
    el.append(
      h('span', {}, '0'),
      h('span', { class: 'gradient', style: { background: `linear-gradient(to right, ${stops})` } }),
      h('span', {}, `${Math.round(maxD * 100)} cm`),
    );
  } else {
    el.append(
      h('span', { class: 'swatch', style: { background: HIT } }), h('span', {}, `< ${fmtThreshold(threshold)}: ${hits}`),
      h('span', { class: 'swatch', style: { background: MISS } }), h('span', {}, `≥ ${fmtThreshold(threshold)}: ${total - hits}`),
    );
  }
}
