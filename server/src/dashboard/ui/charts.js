// Charts drawn as SVG: a frame with nice ticks (linear or logarithmic), lines, scatter with the
// line of equality, and filled contour plots with a colour bar. No library: each chart is a few
// dozen elements, sized by its viewBox so it scales with the page.

import { s } from './dom.js';
import { contour, labelAt } from './surface.js';

let uid = 0;

/** About `target` round ticks (1, 2, 5 × 10^k) covering [lo, hi]. */
export function niceTicks(lo, hi, target = 6) {
  if (!(hi > lo)) {
    const d = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1;
    [lo, hi] = [lo - d, hi + d];
  }
  const raw = (hi - lo) / Math.max(1, target);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((k) => k * mag).find((k) => k >= raw) || 10 * mag;
  const values = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) values.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return { values, step };
}

/** A tick label with as many decimals as the step needs. */
export function tickLabel(v, step) {
  const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  if (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-4 && v !== 0)) return v.toExponential(1);
  return v.toFixed(Math.min(decimals + (step / 10 ** Math.floor(Math.log10(step)) === 2.5 ? 1 : 0), 8));
}

const SUPERSCRIPT = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
const power10 = (k) => `10${String(k).split('').map((c) => SUPERSCRIPT[c]).join('')}`;

/** [lo, hi] of finite numbers, padded by `pad` of the span. */
export function extent(values, pad = 0.05) {
  const v = values.filter((x) => Number.isFinite(x));
  if (v.length === 0) return [0, 1];
  let lo = Math.min(...v);
  let hi = Math.max(...v);
  if (hi === lo) {
    const d = Math.abs(lo) > 0 ? Math.abs(lo) * 0.05 : 1;
    return [lo - d, hi + d];
  }
  const d = (hi - lo) * pad;
  return [lo - d, hi + d];
}

/**
 * An empty chart: axes over x = [lo, hi] and y = [lo, hi] (y positive when logY), grid lines,
 * tick labels, axis titles. Returns the svg, the scales and a layer to draw on.
 */
export function frame({ width = 520, height = 320, x, y, xLabel = '', yLabel = '', title = '', logY = false, right = 16, xInteger = false }) {
  const m = { top: title ? 32 : 14, right, bottom: 46, left: 66 };
  const W = width - m.left - m.right;
  const H = height - m.top - m.bottom;
  const ly = (v) => (logY ? Math.log10(v) : v);
  const [y0, y1] = [ly(y[0]), ly(y[1])];
  const sx = (v) => m.left + ((v - x[0]) / (x[1] - x[0])) * W;
  const sy = (v) => m.top + H - ((ly(v) - y0) / (y1 - y0)) * H;
  const ix = (px) => x[0] + ((px - m.left) / W) * (x[1] - x[0]);
  const iy = (py) => {
    const t = y0 + ((m.top + H - py) / H) * (y1 - y0);
    return logY ? 10 ** t : t;
  };
  const root = s('svg', { viewBox: `0 0 ${width} ${height}`, width, class: 'chart', role: 'img', 'aria-label': title || yLabel });
  if (title) root.append(s('text', { x: m.left, y: 18, class: 'chart-title' }, title));
  const axes = s('g', { class: 'axes' });
  let xt = niceTicks(x[0], x[1], Math.max(3, Math.round(W / 80)));
  if (xInteger && xt.step < 1) xt = { step: 1, values: xt.values.filter((v) => Number.isInteger(Math.round(v * 1e9) / 1e9)) };
  for (const v of xt.values) {
    if (v < x[0] - 1e-12 || v > x[1] + 1e-12) continue;
    axes.append(s('line', { x1: sx(v), x2: sx(v), y1: m.top, y2: m.top + H, class: 'grid' }));
    axes.append(s('text', { x: sx(v), y: m.top + H + 16, class: 'tick', 'text-anchor': 'middle' }, tickLabel(v, xt.step)));
  }
  let yticks;
  if (logY) {
    yticks = [];
    for (let k = Math.ceil(y0 - 1e-9); k <= Math.floor(y1 + 1e-9); k++) yticks.push([10 ** k, power10(k)]);
    if (yticks.length < 2) {
      const t = niceTicks(y[0], y[1], 4);
      yticks = t.values.filter((v) => v > 0).map((v) => [v, tickLabel(v, t.step)]);
    }
  } else {
    const t = niceTicks(y[0], y[1], Math.max(3, Math.round(H / 50)));
    yticks = t.values.map((v) => [v, tickLabel(v, t.step)]);
  }
  for (const [v, label] of yticks) {
    if (ly(v) < y0 - 1e-12 || ly(v) > y1 + 1e-12) continue;
    axes.append(s('line', { x1: m.left, x2: m.left + W, y1: sy(v), y2: sy(v), class: 'grid' }));
    axes.append(s('text', { x: m.left - 6, y: sy(v) + 4, class: 'tick', 'text-anchor': 'end' }, label));
  }
  axes.append(s('rect', { x: m.left, y: m.top, width: W, height: H, class: 'plot-border' }));
  axes.append(s('text', { x: m.left + W / 2, y: height - 8, class: 'axis-label', 'text-anchor': 'middle' }, xLabel));
  axes.append(s('text', { x: 14, y: m.top + H / 2, class: 'axis-label', 'text-anchor': 'middle', transform: `rotate(-90 14 ${m.top + H / 2})` }, yLabel));
  root.append(axes);
  const id = `clip${++uid}`;
  root.append(s('clipPath', { id }, s('rect', { x: m.left, y: m.top, width: W, height: H })));
  const layer = s('g', { 'clip-path': `url(#${id})` });
  root.append(layer);
  return { root, layer, sx, sy, ix, iy, m, W, H, width, height };
}

/** An SVG path through points, broken where a point is missing. */
export function pathOf(points, sx, sy) {
  let d = '';
  let pen = false;
  for (const [x, y] of points) {
    if (!Number.isFinite(x) || !Number.isFinite(y)) {
      pen = false;
      continue;
    }
    d += `${pen ? 'L' : 'M'}${sx(x).toFixed(1)},${sy(y).toFixed(1)}`;
    pen = true;
  }
  return d;
}

function legend(root, f, items) {
  let y = f.m.top + 14;
  const x = f.m.left + f.W - 8;
  const g = s('g', { class: 'legend' });
  for (const it of items) {
    g.append(s('line', { x1: x - 150, x2: x - 128, y1: y - 4, y2: y - 4, class: it.class || '', stroke: it.color, 'stroke-dasharray': it.dash || null }));
    g.append(s('text', { x: x - 122, y }, it.label));
    y += 16;
  }
  root.append(g);
}

/**
 * Lines over a shared x axis: series [{points: [[x, y]], color, label, dash}], optional
 * horizontal reference lines [{y, label, color, dash}].
 */
export function lineChart({ series, refs = [], xLabel, yLabel, title, logY = false, width, height, xRange, yRange }) {
  const pts = series.flatMap((se) => se.points).filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y) && (!logY || y > 0));
  const xs = pts.map((p) => p[0]);
  const ys = pts.map((p) => p[1]).concat(refs.map((r) => r.y));
  let yr = yRange;
  if (!yr) {
    if (logY) {
      const pos = ys.filter((v) => v > 0);
      const lo = pos.length ? Math.min(...pos) : 1e-3;
      const hi = pos.length ? Math.max(...pos) : 1;
      yr = [10 ** Math.floor(Math.log10(lo)), 10 ** Math.ceil(Math.log10(hi) + (hi === lo ? 1 : 0))];
    } else yr = extent(ys, 0.08);
  }
  const f = frame({ width, height, x: xRange || extent(xs, 0), y: yr, xLabel, yLabel, title, logY });
  for (const r of refs) {
    f.layer.append(s('line', { x1: f.m.left, x2: f.m.left + f.W, y1: f.sy(r.y), y2: f.sy(r.y), stroke: r.color || '#6b7280', 'stroke-dasharray': r.dash || null, class: 'ref' }));
    if (r.label) f.layer.append(s('text', { x: f.m.left + 6, y: f.sy(r.y) - 5, class: 'ref-label', fill: r.color || '#6b7280' }, r.label));
  }
  for (const se of series) {
    const points = logY ? se.points.map(([x, y]) => [x, y > 0 ? y : NaN]) : se.points;
    if (se.line !== false) f.layer.append(s('path', { d: pathOf(points, f.sx, f.sy), class: 'series', stroke: se.color || '#2563eb', 'stroke-dasharray': se.dash || null }));
    if (se.dots) for (const [x, y] of points.filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y))) f.layer.append(s('circle', { cx: f.sx(x), cy: f.sy(y), r: 3.5, fill: se.color }));
  }
  const named = series.filter((se) => se.label).map((se) => ({ label: se.label, color: se.color, dash: se.dash }));
  if (named.length > 1) legend(f.root, f, named);
  return f.root;
}

/**
 * Points [{x, y, label}] with an optional line of equality (predicted against actual) or
 * horizontal lines [{y, color, dash, label}].
 */
export function scatterChart({ points, xLabel, yLabel, title, diagonal = false, refs = [], width = 420, height = 360, square = false, connect = false, xInteger = false }) {
  const xs = points.map((p) => p.x);
  const ys = points.map((p) => p.y).concat(refs.map((r) => r.y));
  let xr = extent(xs, 0.08);
  let yr = extent(ys, 0.08);
  if (square || diagonal) {
    const both = extent(xs.concat(ys), 0.08);
    xr = both;
    yr = both;
  }
  const f = frame({ width, height, x: xr, y: yr, xLabel, yLabel, title, xInteger });
  if (diagonal) f.layer.append(s('line', { x1: f.sx(xr[0]), y1: f.sy(xr[0]), x2: f.sx(xr[1]), y2: f.sy(xr[1]), class: 'diagonal' }));
  for (const r of refs) {
    f.layer.append(s('line', { x1: f.m.left, x2: f.m.left + f.W, y1: f.sy(r.y), y2: f.sy(r.y), stroke: r.color || '#6b7280', 'stroke-dasharray': r.dash || null, class: 'ref' }));
    if (r.label) {
      const at = r.left ? { x: f.m.left + 6, 'text-anchor': 'start' } : { x: f.m.left + f.W - 6, 'text-anchor': 'end' };
      f.layer.append(s('text', { ...at, y: f.sy(r.y) - 5, class: 'ref-label', fill: r.color || '#6b7280' }, r.label));
    }
  }
  if (connect) f.layer.append(s('path', { d: pathOf(points.map((p) => [p.x, p.y]), f.sx, f.sy), class: 'series thin' }));
  for (const p of points) {
    const c = s('circle', { cx: f.sx(p.x), cy: f.sy(p.y), r: 4.5, class: p.class || 'point' });
    if (p.label) c.append(s('title', {}, p.label));
    f.layer.append(c);
  }
  return f.root;
}

// Blue (low) through pale yellow to red (high), as response-surface software colours contours.
const STOPS = [[44, 123, 182], [171, 217, 233], [255, 255, 191], [253, 174, 97], [215, 25, 28]];

/** The colour of t in [0, 1] on the contour scale. */
export function colour(t) {
  const x = Math.max(0, Math.min(1, t)) * (STOPS.length - 1);
  const k = Math.min(STOPS.length - 2, Math.floor(x));
  const u = x - k;
  const c = STOPS[k].map((v, i) => Math.round(v + u * (STOPS[k + 1][i] - v)));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

/**
 * A filled contour plot of a grid (surface.grid) with labelled lines at round levels, the target
 * level drawn heavy, design points and a marked point, a colour bar, and a callback with the
 * natural coordinates under the pointer.
 */
export function contourChart({ g, xLabel, yLabel, zLabel, title, target, points = [], marker, onHover, width = 680, height = 520 }) {
  const f = frame({ width, height, x: g.xRange, y: g.yRange, xLabel, yLabel, title, right: 76 });
  const n = g.n;
  const X = (i) => g.xRange[0] + ((g.xRange[1] - g.xRange[0]) * i) / (n - 1);
  const Y = (j) => g.yRange[0] + ((g.yRange[1] - g.yRange[0]) * j) / (n - 1);
  const span = g.max - g.min || 1;
  const cells = s('g', { class: 'cells', 'shape-rendering': 'crispEdges' });
  const cw = f.W / (n - 1);
  const ch = f.H / (n - 1);
  for (let i = 0; i < n - 1; i++) {
    for (let j = 0; j < n - 1; j++) {
      const v = (g.values[i][j] + g.values[i + 1][j] + g.values[i][j + 1] + g.values[i + 1][j + 1]) / 4;
      cells.append(s('rect', { x: (f.sx(X(i)) - 0.3).toFixed(2), y: (f.sy(Y(j + 1)) - 0.3).toFixed(2), width: (cw + 0.6).toFixed(2), height: (ch + 0.6).toFixed(2), fill: colour((v - g.min) / span) }));
    }
  }
  f.layer.append(cells);
  const toPx = ([i, j]) => [f.sx(X(i)), f.sy(Y(j))];
  const linePath = (level) =>
    contour(g.values, level)
      .map(([p, q]) => {
        const [a, b] = [toPx(p), toPx(q)];
        return `M${a[0].toFixed(1)},${a[1].toFixed(1)}L${b[0].toFixed(1)},${b[1].toFixed(1)}`;
      })
      .join('');
  const ticks = niceTicks(g.min, g.max, 8);
  const lines = s('g', { class: 'contours' });
  for (const level of ticks.values) {
    if (level <= g.min || level >= g.max) continue;
    lines.append(s('path', { d: linePath(level), class: 'contour' }));
    const at = labelAt(g.values, level);
    if (at) {
      const [x, y] = toPx(at);
      lines.append(s('text', { x, y: y + 4, class: 'contour-label', 'text-anchor': 'middle' }, tickLabel(level, ticks.step)));
    }
  }
  f.layer.append(lines);
  if (Number.isFinite(target) && target > g.min && target < g.max) {
    const d = linePath(target);
    f.layer.append(s('path', { d, class: 'target-halo' }), s('path', { d, class: 'target-line', 'data-target': target }));
    const at = labelAt(g.values, target);
    if (at) {
      const [x, y] = toPx(at);
      f.layer.append(s('text', { x: x + 6, y: y - 8, class: 'target-label' }, `target ${target}`));
    }
  }
  // Points on the edges of the region stay whole: drawn outside the plot's clip.
  for (const p of points) {
    const c = s('circle', { cx: f.sx(p.x), cy: f.sy(p.y), r: 4, class: 'design-point' });
    if (p.label) c.append(s('title', {}, p.label));
    f.root.append(c);
  }
  if (marker) {
    const [x, y] = [f.sx(marker.x), f.sy(marker.y)];
    const r = 7;
    f.root.append(s('path', { d: `M${x},${y - r}L${x + r},${y}L${x},${y + r}L${x - r},${y}Z`, class: 'marker' }, s('title', {}, marker.label || '')));
  }
  // The colour bar.
  const bx = f.m.left + f.W + 18;
  const id = `grad${++uid}`;
  const grad = s('linearGradient', { id, x1: 0, y1: 1, x2: 0, y2: 0 });
  for (let k = 0; k <= 10; k++) grad.append(s('stop', { offset: k / 10, 'stop-color': colour(k / 10) }));
  f.root.append(s('defs', {}, grad));
  f.root.append(s('rect', { x: bx, y: f.m.top, width: 14, height: f.H, fill: `url(#${id})`, class: 'plot-border' }));
  const bar = (v) => f.m.top + f.H - ((v - g.min) / span) * f.H;
  for (const v of ticks.values.filter((v) => v >= g.min && v <= g.max)) {
    f.root.append(s('line', { x1: bx + 14, x2: bx + 18, y1: bar(v), y2: bar(v), class: 'axis-tick' }));
    f.root.append(s('text', { x: bx + 21, y: bar(v) + 4, class: 'tick' }, tickLabel(v, ticks.step)));
  }
  if (zLabel) f.root.append(s('text', { x: bx + 7, y: f.m.top - 6, class: 'tick', 'text-anchor': 'middle' }, zLabel));
  if (onHover) {
    const area = s('rect', { x: f.m.left, y: f.m.top, width: f.W, height: f.H, class: 'hover-area' });
    const pos = (e) => {
      const box = f.root.getBoundingClientRect();
      const k = f.width / box.width;
      return [f.ix((e.clientX - box.left) * k), f.iy((e.clientY - box.top) * k)];
    };
    area.addEventListener('mousemove', (e) => onHover(pos(e)));
    area.addEventListener('mouseleave', () => onHover(null));
    f.root.append(area);
  }
  return f.root;
}
