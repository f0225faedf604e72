// The analysis of a campaign, as Design-Expert shows it: ANOVA, fit statistics with warnings,
// coefficients, the equation in coded and natural units, contour plots of the fitted surface
// for any factor pair with the others held where the user sets them, predicted against actual
// and residuals; the optimum's ranked solutions and solution set; the verification runs against
// the prediction interval. A verification campaign shows its replicates against the prediction.

import * as api from '../api.js';
import { h, fill, debounce } from '../dom.js';
import { de, labelUnit, pValue, resp, response, sig, shortId } from '../format.js';
import { subscribe } from '../live.js';
import { contourChart, lineChart, scatterChart } from '../charts.js';
import { grid, model } from '../surface.js';
import { badge, facts, notice, section } from '../widgets.js';

const letter = (i) => String.fromCharCode(65 + i);
const short = (name) => String(name).split('.').pop().replaceAll('_', ' ');

function anovaTable(rows) {
  const label = (r) => {
    if (r.p_value === null || r.p_value === undefined) return '';
    if (r.source === 'Model' || r.source === 'Lack of Fit') return r.significant ? 'significant' : 'not significant';
    return '';
  };
  const cls = (r) => ['Residual', 'Cor Total'].includes(r.source) ? 'rule' : r.source === 'Model' ? 'strong' : '';
  return h('table', { class: 'table stats', id: 'anova' },
    h('thead', {}, h('tr', {}, ['Source', 'Sum of Squares', 'df', 'Mean Square', 'F-value', 'p-value', ''].map((t, i) => h('th', { class: i && i < 6 ? 'num' : '' }, t)))),
    h('tbody', {}, rows.map((r) => h('tr', { class: cls(r) },
      h('td', {}, r.source),
      h('td', { class: 'num' }, de(r.sum_of_squares)),
      h('td', { class: 'num' }, r.df),
      h('td', { class: 'num' }, de(r.mean_square)),
      h('td', { class: 'num' }, de(r.f_value)),
      h('td', { class: ['num', r.p_value !== null && r.p_value < 0.05 ? 'sig' : ''] }, pValue(r.p_value)),
      h('td', { class: r.source === 'Lack of Fit' ? (r.significant ? 'warn' : 'ok') : r.significant ? 'ok' : 'muted' }, label(r))))));
}

function statisticsTable(st) {
  const row = (a, av, b, bv) => h('tr', {}, h('td', {}, a), h('td', { class: 'num' }, av), h('td', {}, b), h('td', { class: 'num' }, bv));
  return h('table', { class: 'table stats compact', id: 'fit-statistics' },
    h('tbody', {},
      row('Std. Dev.', de(st.std_dev), 'R²', de(st.r_squared)),
      row('Mean', de(st.mean), 'Adjusted R²', de(st.adj_r_squared)),
      row('C.V. %', de(st.cv_percent), 'Predicted R²', st.pred_r_squared === null ? 'N/A' : de(st.pred_r_squared)),
      row('PRESS', st.press === null ? 'N/A' : de(st.press), 'Adeq Precision', st.adeq_precision === null ? 'N/A' : de(st.adeq_precision))));
}

function coefficientTable(rows) {
  return h('table', { class: 'table stats', id: 'coefficients' },
    h('thead', {}, h('tr', {}, ['Factor', 'Estimate', 'df', 'Std. Error', '95% CI Low', '95% CI High', 'VIF'].map((t, i) => h('th', { class: i ? 'num' : '' }, t)))),
    h('tbody', {}, rows.map((c) => h('tr', {},
      h('td', {}, c.term.name),
      h('td', { class: 'num strong' }, de(c.estimate)),
      h('td', { class: 'num' }, c.df),
      h('td', { class: 'num' }, de(c.std_error)),
      h('td', { class: 'num' }, de(c.ci_low)),
      h('td', { class: 'num' }, de(c.ci_high)),
      h('td', { class: 'num' }, c.vif === null ? '' : c.vif.toFixed(2))))));
}

function naturalTerm(term, names) {
  const parts = [];
  term.powers.forEach((p, i) => {
    if (p === 1) parts.push(short(names[i]));
    else if (p > 1) parts.push(`${short(names[i])}${p === 2 ? '²' : p === 3 ? '³' : `^${p}`}`);
  });
  return parts.join(' × ');
}

function equation(lhs, terms, name, number) {
  return h('pre', { class: 'equation' }, [`${lhs} =`, ...terms.map(([t, c]) => {
    const sign = c < 0 ? '−' : '+';
    const isIntercept = t.powers.every((p) => p === 0);
    return `\n   ${sign} ${number(Math.abs(c))}${isIntercept ? '' : ` × ${name(t)}`}`;
  })].join(''));
}

function genericTable(rows, columns, id) {
  return h('table', { class: 'table stats compact', id },
    h('thead', {}, h('tr', {}, columns.map(([title], i) => h('th', { class: i ? 'num' : '' }, title)))),
    h('tbody', {}, rows.map((r) => h('tr', { class: r.suggested ? 'strong' : '' }, columns.map(([, f], i) => h('td', { class: i ? 'num' : '' }, f(r)))))));
}

/** The contour section: pair and held-factor controls, the plot and a readout under the pointer. */
function contourSection(a, runs, fitted, optimum, chosenRank, targetValue, respName, respUnit) {
  const m = model(a);
  const k = m.factors.length;
  if (k < 2) {
    // One factor: the fitted curve itself, with the runs.
    const f = m.factors[0];
    const curve = [];
    for (let i = 0; i <= 100; i++) {
      const x = f.low + ((f.high - f.low) * i) / 100;
      curve.push([x, m.predict([x])]);
    }
    const runsAt = runs.filter((r) => fitted.has(r.id)).map((r) => [r.factors[f.name], r.response]);
    return h('div', { class: 'card', id: 'contour-plot' }, lineChart({
      series: [{ points: curve, color: '#2563eb', label: 'fitted' }, { points: runsAt, color: '#111827', dots: true, line: false, label: 'runs' }],
      refs: Number.isFinite(targetValue) ? [{ y: targetValue, label: `target ${targetValue}`, color: '#dc2626', dash: '5 4' }] : [],
      xLabel: labelUnit(f.name), yLabel: `${respName}${respUnit ? ` (${respUnit})` : ''}`, title: `${respName} over its one factor`, width: 640, height: 380,
    }));
  }
  const centre = m.factors.map((f) => (f.low + f.high) / 2);
  const chosen = optimum ? optimum.solutions.find((sol) => sol.rank === chosenRank) || optimum.solutions[0] : null;
  // The strongest two factors by their linear coefficients start the view.
  const strength = m.factors.map((_, i) => {
    const c = a.equation.coded.find(([t]) => t.powers.reduce((n, p) => n + p, 0) === 1 && t.powers[i] === 1);
    return c ? Math.abs(c[1]) : 0;
  });
  const order = strength.map((v, i) => [v, i]).sort((x, y) => y[0] - x[0]).map(([, i]) => i);
  const state = { a: order[0], b: order[1] ?? (order[0] === 0 ? 1 : 0), held: chosen ? chosen.natural.slice() : centre.slice() };
  const xSel = h('select', { id: 'contour-x' }, m.factors.map((f, i) => h('option', { value: i }, `${letter(i)}: ${short(f.name)}`)));
  const ySel = h('select', { id: 'contour-y' }, m.factors.map((f, i) => h('option', { value: i }, `${letter(i)}: ${short(f.name)}`)));
  const heldBox = h('div', { class: 'held', id: 'contour-held' });
  const plot = h('div', { class: 'contour-plot', id: 'contour-plot' });
  const readout = h('div', { class: 'readout', id: 'contour-readout' }, 'Point at the plot to read the predicted response.');

  const draw = () => {
    const g = grid(m, state.a, state.b, state.held, 41);
    const points = runs.filter((r) => fitted.has(r.id)).map((r) => ({
      x: r.factors[m.factors[state.a].name],
      y: r.factors[m.factors[state.b].name],
      label: `run ${r.run_order}: ${resp(r.response)}${respUnit}`,
    }));
    const marker = chosen ? { x: chosen.natural[state.a], y: chosen.natural[state.b], label: `solution ${chosen.rank}` } : null;
    const heldText = m.factors.map((f, i) => (i === state.a || i === state.b ? null : `${letter(i)} = ${sig(state.held[i], 3)}`)).filter(Boolean).join(', ');
    fill(plot, contourChart({
      g,
      xLabel: `${letter(state.a)}: ${labelUnit(m.factors[state.a].name)}`,
      yLabel: `${letter(state.b)}: ${labelUnit(m.factors[state.b].name)}`,
      zLabel: respUnit,
      title: `${respName}${heldText ? `, ${heldText}` : ''}`,
      target: targetValue,
      points,
      marker,
      onHover: (p) => {
        if (!p) return fill(readout, 'Point at the plot to read the predicted response.');
        const x = state.held.slice();
        x[state.a] = p[0];
        x[state.b] = p[1];
        fill(readout, `${letter(state.a)} = ${sig(p[0], 3)}, ${letter(state.b)} = ${sig(p[1], 3)}`, heldText ? `, ${heldText}` : '', ' → predicted ', h('strong', {}, `${m.predict(x).toFixed(2)}${respUnit}`));
      },
    }));
  };

  const sliders = () => {
    const rows = [];
    m.factors.forEach((f, i) => {
      if (i === state.a || i === state.b) return;
      const value = h('output', { class: 'num' }, sig(state.held[i], 4));
      const range = h('input', { type: 'range', min: f.low, max: f.high, step: (f.high - f.low) / 200, value: state.held[i], 'data-factor': i, 'aria-label': `held value of ${f.name}` });
      range.addEventListener('input', () => {
        state.held[i] = Number(range.value);
        value.textContent = sig(state.held[i], 4);
        requestAnimationFrame(draw);
      });
      rows.push(h('div', { class: 'held-row' }, h('label', {}, `${letter(i)}: ${labelUnit(f.name)}`), range, value));
    });
    const at = (values, text) => h('button', { type: 'button', class: 'small', onclick: () => {
      state.held = values.slice();
      sliders();
      draw();
    } }, text);
    fill(heldBox, k > 2 ? h('div', { class: 'sub' }, 'Held factors') : null, rows,
      h('div', { class: 'actions' }, at(centre, 'Hold at the centre'), chosen ? at(chosen.natural, `Hold at solution ${chosen.rank}`) : null));
  };

  const pick = (which) => {
    const other = which === 'a' ? 'b' : 'a';
    const sel = which === 'a' ? xSel : ySel;
    const v = Number(sel.value);
    if (v === state[other]) state[other] = state[which];
    state[which] = v;
    xSel.value = state.a;
    ySel.value = state.b;
    sliders();
    draw();
  };
  xSel.addEventListener('change', () => pick('a'));
  ySel.addEventListener('change', () => pick('b'));
  xSel.value = state.a;
  ySel.value = state.b;
  sliders();
  draw();
  return h('div', { class: 'contour-layout' },
    h('div', { class: 'card' }, plot, readout),
    h('div', { class: 'card controls' },
      h('div', { class: 'form-row' }, h('label', { for: 'contour-x' }, 'Across'), xSel),
      h('div', { class: 'form-row' }, h('label', { for: 'contour-y' }, 'Up'), ySel),
      heldBox,
      h('p', { class: 'hint' }, 'Lines at round levels; the heavy line is the target; circles are the design\'s runs; the diamond is the chosen solution.')));
}

function optimumSection(c, opt, chosenRank, canAct, onChanged, respUnit) {
  const out = h('div', { id: 'optimum' });
  const message = h('div', { class: 'messages' });
  if (opt) {
    const o = opt.optimum;
    const names = c.spec.factors.map((f) => f.name);
    out.append(
      h('p', {}, `Target ${opt.target}${respUnit}: ${o.solutions.length} solution${o.solutions.length === 1 ? '' : 's'} by Derringer–Suich desirability.`),
      h('div', { class: 'scroll' }, h('table', { class: 'table stats', id: 'solutions' },
        h('thead', {}, h('tr', {}, h('th', { class: 'num' }, 'Rank'), names.map((n, i) => h('th', { class: 'num', title: labelUnit(n) }, `${letter(i)}: ${short(n)}`)),
          h('th', { class: 'num' }, 'Predicted'), h('th', { class: 'num' }, '95% CI'), h('th', { class: 'num' }, '95% PI'), h('th', { class: 'num' }, 'Desirability'), h('th'))),
        h('tbody', {}, o.solutions.map((sol) => {
          const r = sol.responses[0];
          return h('tr', { class: sol.rank === chosenRank ? 'chosen' : '' },
            h('td', { class: 'num' }, sol.rank),
            sol.natural.map((v) => h('td', { class: 'num' }, sig(v, 4))),
            h('td', { class: 'num strong' }, r.predicted.toFixed(2)),
            h('td', { class: 'num' }, `${r.intervals.ci_low.toFixed(2)} – ${r.intervals.ci_high.toFixed(2)}`),
            h('td', { class: 'num' }, `${r.intervals.pi_low.toFixed(2)} – ${r.intervals.pi_high.toFixed(2)}`),
            h('td', { class: 'num' }, sol.desirability.toFixed(3)),
            h('td', {}, sol.rank === chosenRank ? h('span', { class: 'badge badge-done' }, 'chosen') : ''));
        })))),
      h('h3', {}, 'Solution set'),
      h('p', { class: 'hint' }, 'For each factor, the range over which the target is still met within its tolerance.'),
      h('table', { class: 'table stats compact', id: 'solution-set' },
        h('thead', {}, h('tr', {}, ['Factor', 'From', 'To', 'Of its range', ''].map((t, i) => h('th', { class: i && i < 4 ? 'num' : '' }, t)))),
        h('tbody', {}, o.solution_set.map((f) => h('tr', {},
          h('td', {}, labelUnit(f.factor)), h('td', { class: 'num' }, sig(f.min, 4)), h('td', { class: 'num' }, sig(f.max, 4)),
          h('td', { class: 'num' }, `${Math.round(100 * f.fraction_of_range)} %`),
          h('td', { class: f.determined ? 'ok' : 'warn' }, f.determined ? 'determined' : 'not determined by this response'))))),
      ...o.warnings.map((w) => notice('warn', w)));
  } else {
    out.append(h('p', { class: 'muted' }, 'No optimum has been searched for yet.'));
  }
  if (canAct) {
    const target = h('input', { type: 'number', step: 'any', id: 'optimum-target', value: opt ? opt.target : c.spec.targets[0] ? c.spec.targets[0].value : '' });
    const choose = h('input', { type: 'number', min: 1, step: 1, id: 'optimum-choose', value: chosenRank || 1 });
    const find = h('button', { type: 'submit', class: 'primary' }, opt ? 'Search again' : 'Find the optimum');
    const optForm = h('form', { class: 'inline-form', id: 'optimum-form' },
      h('label', { for: 'optimum-target' }, 'Target'), target, h('label', { for: 'optimum-choose' }, 'choose rank'), choose, find);
    optForm.addEventListener('submit', async (e) => {
      e.preventDefault();
      find.disabled = true;
      try {
        const body = { choose: Number(choose.value) || 1 };
        if (target.value !== '') body.target = Number(target.value);
        await api.post(`/campaigns/${c.id}/optimum`, body);
        onChanged();
      } catch (err) {
        find.disabled = false;
        fill(message, notice('error', `Not found: ${err.message}${err.fields.length ? ` (${err.fields.map((f) => `${f.field}: ${f.reason}`).join('; ')})` : ''}`));
      }
    });
    out.append(optForm);
    if (opt) {
      const rank = h('input', { type: 'number', min: 1, step: 1, id: 'verify-rank', value: chosenRank || 1 });
      const seeds = h('input', { type: 'number', min: 1, max: 100, step: 1, id: 'verify-seeds', value: 3 });
      const go = h('button', { type: 'submit' }, 'Queue verification runs');
      const vForm = h('form', { class: 'inline-form', id: 'verify-form' },
        h('label', { for: 'verify-rank' }, 'Verify solution'), rank, h('label', { for: 'verify-seeds' }, 'with seeds'), seeds, go,
        h('a', { class: 'button', href: `#/submit?stage_of=${c.id}` }, 'Next stage from this optimum'));
      vForm.addEventListener('submit', async (e) => {
        e.preventDefault();
        go.disabled = true;
        try {
          const v = await api.post(`/campaigns/${c.id}/verify`, { rank: Number(rank.value) || undefined, seeds: Number(seeds.value) || undefined });
          fill(message, notice('ok', 'Verification queued: ', h('a', { href: `#/campaigns/${v.id}` }, v.name), '.'));
          go.disabled = false;
          onChanged();
        } catch (err) {
          go.disabled = false;
          fill(message, notice('error', `Not queued: ${err.message}`));
        }
      });
      out.append(vForm);
    }
  }
  out.append(message);
  return out;
}

function verificationPlot(row, respName, respUnit) {
  const points = row.simulated.responses.map((v, i) => ({ x: i + 1, y: v, label: `seed ${i + 1}: ${v.toFixed(2)}${respUnit}` }));
  const refs = [
    { y: row.predicted, label: `predicted ${row.predicted.toFixed(2)}`, color: '#2563eb' },
    { y: row.pi_low, label: '95% PI', color: '#2563eb', dash: '5 4' },
    { y: row.pi_high, label: '', color: '#2563eb', dash: '5 4' },
  ];
  // The prediction of a solution that hits the target is the target: its label goes left.
  if (row.measured !== null && row.measured !== undefined) refs.push({ y: row.measured, label: `measured ${row.measured}`, color: '#dc2626', left: true });
  if (row.simulated.mean !== null) refs.push({ y: row.simulated.mean, label: `simulated mean ${row.simulated.mean.toFixed(2)}`, color: '#16a34a', dash: '2 3', left: true });
  if (points.length === 0) return h('div', { class: 'chart-empty' }, 'No verification run has finished yet.');
  return scatterChart({ points, refs, xInteger: true, xLabel: 'verification run', yLabel: `${respName}${respUnit ? ` (${respUnit})` : ''}`, title: `solution ${row.rank}`, width: 460, height: 300 });
}

function verificationSection(rows, respName, respUnit) {
  if (!rows.length) return h('p', { class: 'muted', id: 'verification' }, 'No verification runs yet.');
  return h('div', { id: 'verification' },
    h('div', { class: 'scroll' }, h('table', { class: 'table stats' },
      h('thead', {}, h('tr', {}, ['Campaign', 'Solution', 'Predicted', '95% PI', 'Simulated (mean ± sd)', 'n', 'Measured', 'Error', 'Inside PI'].map((t, i) => h('th', { class: i > 1 ? 'num' : '' }, t)))),
      h('tbody', {}, rows.map((r) => h('tr', {},
        h('td', {}, h('a', { href: `#/campaigns/${r.campaign}` }, shortId(r.campaign)), r.finished ? '' : ' (running)'),
        h('td', {}, `rank ${r.rank}`),
        h('td', { class: 'num' }, r.predicted.toFixed(2)),
        h('td', { class: 'num' }, `${r.pi_low.toFixed(2)} – ${r.pi_high.toFixed(2)}`),
        h('td', { class: 'num strong' }, r.simulated.mean === null ? '' : `${r.simulated.mean.toFixed(2)}${r.simulated.sd === null ? '' : ` ± ${r.simulated.sd.toFixed(2)}`}`),
        h('td', { class: 'num' }, r.simulated.n),
        h('td', { class: 'num' }, r.measured ?? ''),
        h('td', { class: 'num' }, r.relative_error_pct === null ? '' : `${r.relative_error_pct.toFixed(1)} %`),
        h('td', { class: r.inside_pi === null ? '' : r.inside_pi ? 'ok' : 'warn' }, r.inside_pi === null ? '' : r.inside_pi ? 'yes' : 'no')))))),
    h('div', { class: 'grid2' }, rows.map((r) => h('figure', { class: 'card' }, verificationPlot(r, respName, respUnit)))));
}

async function renderFit(out, c, a, ctx, reload) {
  const [respName, respUnit] = response(c.spec.trial);
  const runs = await api.get(`/campaigns/${c.id}/runs`);
  const opt = c.chosen_rank ? await api.get(`/campaigns/${c.id}/optimum`) : null;
  const verification = await api.get(`/campaigns/${c.id}/verification`);
  const an = a.analysis;
  const excluded = new Set(a.excluded || []);
  const fittedRuns = runs.filter((r) => !excluded.has(r.run_order));
  const fitted = new Set(fittedRuns.map((r) => r.id));
  const target = opt ? opt.target : c.spec.targets[0] ? c.spec.targets[0].value : null;
  const names = an.equation.factor_names;
  const diag = an.diagnostics.map((d, i) => ({ ...d, run_order: fittedRuns[i] ? fittedRuns[i].run_order : d.run }));

  fill(out,
    h('div', { class: 'card summary' }, h('div', { class: 'grid2' },
      facts([
        ['Response', `${respName}${respUnit ? ` (${respUnit})` : ''}`],
        ['Model', `${an.model}, ${an.terms.length} terms`],
        ['Runs fitted', `${an.runs} of ${runs.length}${excluded.size ? ` (without run${excluded.size === 1 ? '' : 's'} ${[...excluded].join(', ')}: no response)` : ''}`],
        ['Suggested model', an.fit_summary ? an.fit_summary.suggested : null],
      ]),
      h('table', { class: 'table compact' }, h('thead', {}, h('tr', {}, h('th', {}, 'Factor'), h('th', { class: 'num' }, 'Low (−1)'), h('th', { class: 'num' }, 'High (+1)'))),
        h('tbody', {}, an.factors.map((f, i) => h('tr', {}, h('td', {}, `${letter(i)}  ${labelUnit(f.name)}`), h('td', { class: 'num' }, sig(f.low)), h('td', { class: 'num' }, sig(f.high)))))))),
    an.aliased.length ? notice('warn', `Aliased terms left out: ${an.aliased.map((x) => x.term.name || x.term).join(', ')}.`) : null,
    h('div', { class: 'warnings', id: 'warnings' }, an.warnings.map((w) => notice('warn', w))),
    section(`ANOVA for ${an.model} model`, h('p', { class: 'hint' }, 'Partial sum of squares (Type III); p-values below 0.05 in bold.'), h('div', { class: 'scroll' }, anovaTable(an.anova.rows))),
    h('div', { class: 'grid2' },
      section('Fit statistics', statisticsTable(an.statistics),
        h('p', { class: 'hint' }, 'Adequate precision above 4 means the signal stands out of the noise; predicted R² within 0.2 of adjusted R² means the model predicts new runs about as well as it fits these.')),
      section('Coefficients in terms of coded factors', h('div', { class: 'scroll' }, coefficientTable(an.coefficients)))),
    h('div', { class: 'grid2' },
      section('Final equation in terms of coded factors', equation(respName, an.equation.coded, (t) => t.name, de)),
      section('Final equation in terms of actual factors', equation(respName, an.equation.natural, (t) => naturalTerm(t, names), (x) => sig(x, 7)))),
    section('Contour plot', contourSection(an, runs, fitted, opt && opt.optimum, c.chosen_rank, target, respName, respUnit)),
    section('Diagnostics', h('div', { class: 'grid2' },
      h('figure', { class: 'card', id: 'predicted-actual' }, scatterChart({
        points: diag.map((d) => ({ x: d.actual, y: d.predicted, label: `run ${d.run_order}: actual ${d.actual.toFixed(2)}, predicted ${d.predicted.toFixed(2)}` })),
        diagonal: true, xLabel: `actual ${respName}${respUnit ? ` (${respUnit})` : ''}`, yLabel: 'predicted', title: 'Predicted vs. actual', width: 460, height: 380,
      })),
      h('figure', { class: 'card', id: 'residuals' }, (() => {
        const studentized = diag.every((d) => d.externally_studentized !== null);
        return scatterChart({
          points: diag.map((d) => ({ x: d.run_order, y: studentized ? d.externally_studentized : d.residual, label: `run ${d.run_order}` })),
          xInteger: true,
          refs: studentized ? [{ y: 0, color: '#9ca3af' }, { y: 3, color: '#dc2626', dash: '4 3', label: '+3' }, { y: -3, color: '#dc2626', dash: '4 3', label: '−3' }] : [{ y: 0, color: '#9ca3af' }],
          connect: true, xLabel: 'run order', yLabel: studentized ? 'externally studentized residual' : 'residual', title: 'Residuals vs. run', width: 460, height: 380,
        });
      })())),
      h('details', {}, h('summary', {}, 'Per-run diagnostics'), h('div', { class: 'scroll' }, genericTable(diag, [
        ['Run', (d) => d.run_order], ['Actual', (d) => de(d.actual)], ['Predicted', (d) => de(d.predicted)], ['Residual', (d) => de(d.residual)],
        ['Leverage', (d) => d.leverage.toFixed(3)], ['Int. Stud.', (d) => de(d.studentized)], ['Ext. Stud.', (d) => de(d.externally_studentized)],
        ['Cook\'s D', (d) => de(d.cooks_distance)], ['DFFITS', (d) => de(d.dffits)],
      ], 'diagnostics'))),
      an.fit_summary ? h('details', {}, h('summary', {}, 'Fit summary: sequential sums of squares, lack of fit, model statistics'),
        genericTable(an.fit_summary.sequential, [['Source', (r) => r.source], ['Sum of Squares', (r) => de(r.sum_of_squares)], ['df', (r) => r.df], ['Mean Square', (r) => de(r.mean_square)], ['F-value', (r) => de(r.f_value)], ['p-value', (r) => pValue(r.p_value)], ['', (r) => (r.suggested ? 'Suggested' : r.aliased ? 'Aliased' : '')]], 'fit-summary'),
        genericTable(an.fit_summary.lack_of_fit, [['Source', (r) => r.source], ['Sum of Squares', (r) => de(r.sum_of_squares)], ['df', (r) => r.df], ['Mean Square', (r) => de(r.mean_square)], ['F-value', (r) => de(r.f_value)], ['p-value', (r) => pValue(r.p_value)], ['', (r) => (r.suggested ? 'Suggested' : r.aliased ? 'Aliased' : '')]]),
        genericTable(an.fit_summary.models, [['Source', (r) => r.model], ['Std. Dev.', (r) => de(r.std_dev)], ['R²', (r) => de(r.r_squared)], ['Adjusted R²', (r) => de(r.adj_r_squared)], ['Predicted R²', (r) => de(r.pred_r_squared)], ['PRESS', (r) => de(r.press)], ['', (r) => (r.suggested ? 'Suggested' : r.aliased ? 'Aliased' : '')]])) : null),
    section('Optimum', optimumSection(c, opt, c.chosen_rank, ctx.session.canSubmit, reload, respUnit)),
    section('Verification against the prediction interval', verificationSection(verification, respName, respUnit)));
}

async function renderReplicates(out, c, a) {
  const [respName, respUnit] = response(c.spec.trial);
  const r = a.replicates;
  let row = null;
  if (c.verifies) {
    const rows = await api.get(`/campaigns/${c.verifies}/verification`);
    row = rows.find((x) => x.campaign === c.id) || null;
  }
  fill(out,
    h('div', { class: 'card summary' }, facts([
      ['Runs with a response', `${r.n}${r.excluded.length ? ` (without run${r.excluded.length === 1 ? '' : 's'} ${r.excluded.join(', ')})` : ''}`],
      [`Mean ${respName}`, r.mean === null ? null : h('span', { class: 'strong big' }, `${r.mean.toFixed(2)}${respUnit}`)],
      ['Standard deviation', r.sd === null ? null : `${r.sd.toFixed(2)}${respUnit}`],
      ['Responses', r.responses.map((v) => v.toFixed(2)).join(', ')],
      ['Verifies', c.verifies ? h('a', { href: `#/campaigns/${c.verifies}/analysis` }, `campaign ${shortId(c.verifies)}`) : null],
    ])),
    row ? section('Against the prediction', verificationSection([row], respName, respUnit)) : null);
}

export async function render(view, [id], ctx) {
  const head = h('div');
  const out = h('div', { id: 'analysis' });
  fill(view, head, out);
  let watching = null;
  const load = async () => {
    const c = await api.get(`/campaigns/${id}`);
    document.title = `Analysis of ${c.name} · demcal`;
    fill(head,
      h('nav', { class: 'crumbs' }, h('a', { href: '#/campaigns' }, 'Campaigns'), ' › ', h('a', { href: `#/campaigns/${id}` }, c.name), ' › analysis'),
      h('div', { class: 'page-head' }, h('h1', {}, `Analysis: ${c.name} `, badge(c.state)), h('div', { class: 'buttons' }, h('a', { class: 'button', href: `#/campaigns/${id}` }, 'Runs'))));
    if (!c.analysed) {
      const left = c.counts.queued + c.counts.running;
      fill(out, notice('info', left > 0 ? `The analysis is made when every run has finished: ${c.counts.done} of ${c.counts.total} done, ${left} to go. This page fills in by itself.` : 'The analysis is being made…'));
      return;
    }
    const a = await api.get(`/campaigns/${id}/analysis`);
    if (a.error) {
      fill(out, notice('error', h('strong', {}, 'No fit: '), a.error), a.excluded ? h('p', {}, `Runs without a response: ${a.excluded.join(', ')}`) : null);
    } else if (a.kind === 'replicates') {
      await renderReplicates(out, c, a);
    } else {
      await renderFit(out, c, a, ctx, () => reload());
      // Verification campaigns of this one update the comparison as they run.
      watching = new Set((await api.get('/campaigns')).filter((v) => v.verifies === id).map((v) => v.id));
    }
  };
  const reload = debounce(() => load().catch((e) => console.warn('analysis:', e.message)), 500);
  const stream = subscribe('/events', {
    analysis: (e) => {
      if (e.campaign_id === id || (watching && watching.has(e.campaign_id))) reload();
    },
    campaign: (e) => {
      if (e.campaign_id === id) reload();
      else if (watching && e.data.state === 'running') reload();
    },
    run: (e) => {
      if (watching && watching.has(e.campaign_id) && e.data.state === 'done') reload();
    },
  });
  await stream.ready;
  await load();
  return () => stream.close();
}
