// The fitted response surface: the model of the analysis (its coded equation and the factors'
// coding) evaluated on a grid over two factors with the others held, and its contour lines by
// marching squares.

/** The model of an rsm analysis: predict in natural units, code and decode factor values. */
export function model(analysis) {
  const factors = analysis.factors;
  const terms = analysis.equation.coded.map(([term, coef]) => ({ powers: term.powers, coef }));
  const toCoded = (i, v) => (2 * v - (factors[i].low + factors[i].high)) / (factors[i].high - factors[i].low);
  const toNatural = (i, c) => 0.5 * (factors[i].low + factors[i].high) + 0.5 * c * (factors[i].high - factors[i].low);
  const predictCoded = (x) => terms.reduce((sum, t) => sum + t.coef * t.powers.reduce((p, k, i) => p * x[i] ** k, 1), 0);
  const predict = (natural) => predictCoded(natural.map((v, i) => toCoded(i, v)));
  return { factors, predict, predictCoded, toCoded, toNatural };
}

/**
 * The surface over factors a (across) and b (up), natural units, on an n × n grid spanning each
 * factor's range, the others at `held` (natural). values[i][j]: a at step i, b at step j.
 */
export function grid(m, a, b, held, n = 41) {
  const fa = m.factors[a];
  const fb = m.factors[b];
  const values = [];
  let min = Infinity;
  let max = -Infinity;
  for (let i = 0; i < n; i++) {
    const row = [];
    for (let j = 0; j < n; j++) {
      const x = held.slice();
      x[a] = fa.low + ((fa.high - fa.low) * i) / (n - 1);
      x[b] = fb.low + ((fb.high - fb.low) * j) / (n - 1);
      const v = m.predict(x);
      row.push(v);
      min = Math.min(min, v);
      max = Math.max(max, v);
    }
    values.push(row);
  }
  return { values, min, max, n, a, b, xRange: [fa.low, fa.high], yRange: [fb.low, fb.high] };
}

/**
 * Segments where the grid crosses `level`, in grid coordinates [[i, j], [i, j]]. A cell with
 * two opposite corners on each side (a saddle) is split by its centre's value, so lines of one
 * level never cross.
 */
export function contour(values, level) {
  const n = values.length;
  const out = [];
  const lerp = (p, q, vp, vq) => {
    const t = (level - vp) / (vq - vp);
    return [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
  };
  for (let i = 0; i < n - 1; i++) {
    for (let j = 0; j < n - 1; j++) {
      const c = [[i, j], [i + 1, j], [i + 1, j + 1], [i, j + 1]];
      const v = c.map(([x, y]) => values[x][y]);
      const pts = [];
      for (let k = 0; k < 4; k++) {
        const q = (k + 1) % 4;
        if ((v[k] < level) !== (v[q] < level)) pts.push(lerp(c[k], c[q], v[k], v[q]));
      }
      if (pts.length === 2) out.push([pts[0], pts[1]]);
      else if (pts.length === 4) {
        // Crossings lie on edges 0-1, 1-2, 2-3, 3-0 in that order. A centre on the side of
        // corners 0 and 2 joins them through the middle, so the lines cut off corners 1 and 3;
        // otherwise they cut off corners 0 and 2.
        const centre = (v[0] + v[1] + v[2] + v[3]) / 4;
        if ((centre < level) === (v[0] < level)) {
          out.push([pts[0], pts[1]], [pts[2], pts[3]]);
        } else {
          out.push([pts[3], pts[0]], [pts[1], pts[2]]);
        }
      }
    }
  }
  return out;
}

/** A point on a level's line near the grid's middle column, for its label; null if none. */
export function labelAt(values, level) {
  const n = values.length;
  const order = [];
  for (let d = 0; d < n; d++) order.push(Math.floor(n / 2) + (d % 2 ? (d + 1) / 2 : -d / 2));
  for (const j of order.filter((j) => j >= 0 && j < n)) {
    for (let i = 0; i < n - 1; i++) {
      const [p, q] = [values[i][j], values[i + 1][j]];
      if ((p < level) !== (q < level)) return [i + (level - p) / (q - p), j];
    }
  }
  return null;
}
