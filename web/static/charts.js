// Learning curves (uPlot): rolling success, and rolling distance with the curriculum's
// threshold on a log axis (most of a run's progress, 2 cm down to a few mm, would be flat on
// a linear one), both against the episode. Cursors are synchronised.

import uPlot from 'uplot';
import { fmtInt, fmtMm, fmtPercent, fmtThreshold } from './format.js';

const HEIGHT = 210;
const COLOURS = { success: '#1f7a4d', distance: '#2563eb', threshold: '#d97706' };

function cmTicks(u, values) {
  return values.map((v) => (v == null ? '' : `${+(v * 100).toPrecision(3)} cm`));
}

export class Curves {
  constructor(container) {
    this.container = container;
    this.data = [[], [], [], []]; // episode, rolling_success, rolling_distance, threshold
    this.lastEpisode = -Infinity;
    this.plots = [];
    this.resizer = new ResizeObserver(() => this.resize());
    this.resizer.observe(container);
  }

  width() {
    return Math.max(320, this.container.clientWidth || 640);
  }

  build() {
    const sync = { key: 'reach-curves', setSeries: false };
    const x = { label: 'episode', value: (u, v) => (v == null ? '–' : fmtInt(v)) };
    const xAxis = { label: 'episode', size: 40, values: (u, vals) => vals.map((v) => fmtInt(v)) };
    // Zooming one (drag across it) zooms the other; a double click resets both.
    let syncing = false;
    const zoomTogether = (u, key) => {
      if (key !== 'x' || syncing) return;
      syncing = true;
      for (const p of this.plots) if (p !== u) p.setScale('x', { min: u.scales.x.min, max: u.scales.x.max });
      syncing = false;
    };
    const common = {
      width: this.width(), height: HEIGHT,
      cursor: { sync, drag: { x: true, y: false } },
      legend: { live: true },
      hooks: { setScale: [zoomTogether] },
    };

    const success = new uPlot({
      ...common,
      title: 'Success rate (rolling)',
      scales: { x: { time: false }, y: { range: [0, 1] } },
      series: [x, { label: 'success', stroke: COLOURS.success, width: 2, fill: 'rgba(31,122,77,0.08)', value: (u, v) => fmtPercent(v) }],
      axes: [xAxis, { size: 64, values: (u, vals) => vals.map((v) => `${Math.round(v * 100)} %`) }],
    }, [this.data[0], this.data[1]], this.container);

    const distance = new uPlot({
      ...common,
      title: 'Distance (rolling) and threshold',
      scales: { x: { time: false }, y: { distr: 3, log: 10 } },
      series: [
        x,
        { label: 'distance', stroke: COLOURS.distance, width: 2, value: (u, v) => fmtMm(v) },
        { label: 'threshold', stroke: COLOURS.threshold, width: 2, dash: [6, 4], value: (u, v) => fmtThreshold(v) },
      ],
      axes: [xAxis, { size: 64, values: cmTicks }],
    }, [this.data[0], this.data[2], this.data[3]], this.container);

    this.plots = [success, distance];
  }

  /** Replaces all rows (a run's metrics from GET /api/runs/<name>). */
  set(rows) {
    this.data = [[], [], [], []];
    this.lastEpisode = -Infinity;
    this.append(rows);
    if (!rows.length) this.clear();
  }

  /** Appends metric rows; rows at or before the last episode shown are skipped (repeats). */
  append(rows) {
    let added = 0;
    for (const r of rows ?? []) {
      if (!(r.episode > this.lastEpisode)) continue;
      this.lastEpisode = r.episode;
      this.data[0].push(r.episode);
      this.data[1].push(r.rolling_success);
      this.data[2].push(r.rolling_distance > 0 ? r.rolling_distance : null);
      this.data[3].push(r.threshold > 0 ? r.threshold : null);
      added++;
    }
    if (!added) return 0;
    if (!this.plots.length) this.build();
    else {
      this.plots[0].setData([this.data[0], this.data[1]]);
      this.plots[1].setData([this.data[0], this.data[2], this.data[3]]);
    }
    return added;
  }

  get rows() {
    return this.data[0].length;
  }

  clear() {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.container.replaceChildren();
  }

  resize() {
    if (!this.container.clientWidth) return; // hidden (another tab)
    const width = this.width();
    for (const p of this.plots) if (Math.abs(p.width - width) > 2) p.setSize({ width, height: HEIGHT });
  }
}
