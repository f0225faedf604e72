// One run: its state and progress, the time series of kinetic energy and angle estimate as live
// charts, the final picture, what the trial measured, the error if it failed, and its files.

import * as api from '../api.js';
import { h, fill, debounce } from '../dom.js';
import { ago, dateTime, duration, labelUnit, pct, resp, response, sig } from '../format.js';
import { subscribe } from '../live.js';
import { lineChart } from '../charts.js';
import { actionButton, badge, facts, notice, progressBar, section } from '../widgets.js';
import { runDuration } from './campaign.js';

function measurementTable(report, trial) {
  const m = report && report.measurement;
  if (!m) return null;
  if (m.kind === 'repose') {
    return h('table', { class: 'table compact' },
      h('thead', {}, h('tr', {}, ['Flank', 'Angle (°)', 'R²', 'RMSE (mm)', 'Points', 'Inliers', 'Radii (mm)'].map((t, i) => h('th', { class: i ? 'num' : '' }, t)))),
      h('tbody', {}, m.flanks.map((f) => h('tr', {},
        h('td', {}, f.direction), h('td', { class: 'num strong' }, f.angle_deg.toFixed(2)), h('td', { class: 'num' }, f.r_squared.toFixed(3)),
        h('td', { class: 'num' }, (1e3 * f.rmse_m).toFixed(2)), h('td', { class: 'num' }, f.points), h('td', { class: 'num' }, f.inliers),
        h('td', { class: 'num' }, `${(1e3 * f.radius_range_m[0]).toFixed(1)}–${(1e3 * f.radius_range_m[1]).toFixed(1)}`)))),
      h('tfoot', {}, h('tr', {}, h('td', {}, 'mean ± sd'), h('td', { class: 'num strong' }, `${m.mean_deg.toFixed(2)} ± ${m.spread_deg.toFixed(2)}`),
        h('td', { colspan: 5, class: 'muted' }, `pile ${(1e3 * m.height_m).toFixed(1)} mm high, base radius ${(1e3 * m.base_radius_m).toFixed(1)} mm, ${m.particle_count} spheres`))));
  }
  if (m.kind === 'slide') {
    return facts([
      ['Sliding onset', m.onset ? `${m.onset.angle_deg.toFixed(2)}° at t = ${m.onset.time_s.toFixed(2)} s` : 'none up to the largest tilt'],
      ['Trigger', m.onset ? `${m.onset.trigger_angle_deg.toFixed(2)}° (moved ${(1e3 * m.onset.displacement_m).toFixed(1)} mm)` : null],
      ['Largest tilt', `${m.max_angle_deg.toFixed(2)}°`],
    ]);
  }
  if (m.kind === 'field') {
    return h('table', { class: 'table compact' },
      h('thead', {}, h('tr', {}, ['Layer', 'Depth (mm)', 'Particles', 'Forward (mm)', 'Lateral (mm)', 'Vertical (mm)', 'Displaced'].map((t, i) => h('th', { class: i ? 'num' : '' }, t)))),
      h('tbody', {}, m.layers.map((l) => h('tr', {},
        h('td', {}, `tag ${l.tag}`), h('td', { class: 'num' }, (1e3 * l.mean_initial_depth_m).toFixed(0)), h('td', { class: 'num' }, l.count),
        h('td', { class: 'num strong' }, `${(1e3 * l.mean_forward_m).toFixed(0)} ± ${(1e3 * l.sd_forward_m).toFixed(0)}`),
        h('td', { class: 'num' }, `${(1e3 * l.mean_lateral_m).toFixed(0)} ± ${(1e3 * l.sd_lateral_m).toFixed(0)}`),
        h('td', { class: 'num' }, `${(1e3 * l.mean_vertical_m).toFixed(0)} ± ${(1e3 * l.sd_vertical_m).toFixed(0)}`),
        h('td', { class: 'num' }, pct(l.share_displaced))))));
  }
  return h('pre', {}, JSON.stringify(m, null, 2));
}

export async function render(view, [id], ctx) {
  let run = await api.get(`/runs/${id}`);
  const campaign = await api.get(`/campaigns/${run.campaign_id}`);
  const [respName, respUnit] = response(campaign.spec.trial);
  const head = h('div');
  const charts = h('div', { class: 'grid2 charts', id: 'charts' });
  const results = h('div');
  const message = h('div', { class: 'messages' });
  let series = [];
  let attempt = run.attempt;

  const noAngle = () => {
    const t = campaign.spec.trial;
    const measured = run.response !== null && run.response !== undefined ? ` Measured: ${resp(run.response)}${respUnit}.` : '';
    if (t === 'repose') return `The cylinder-lift trial measures the pile once it rests; it reports no running estimate.${measured}`;
    if (t === 'slide') return 'The plate angle appears once the plate tilts.';
    return `The field trial reports no angle.${measured}`;
  };

  function drawCharts() {
    const ke = series.map((p) => [p.sim_time_s, p.kinetic_energy_j]);
    const angle = series.filter((p) => p.angle_deg !== null && p.angle_deg !== undefined).map((p) => [p.sim_time_s, p.angle_deg]);
    const empty = (text) => h('div', { class: 'chart-empty' }, text);
    fill(charts,
      h('figure', { class: 'card', id: 'chart-energy' }, h('figcaption', {}, 'Kinetic energy'),
        ke.some(([, v]) => v > 0)
          ? lineChart({ series: [{ points: ke, color: '#2563eb' }], xLabel: 'simulated time (s)', yLabel: 'kinetic energy (J)', logY: true, width: 560, height: 300 })
          : empty(run.state === 'queued' ? 'Waiting for a worker.' : 'No progress reported yet.')),
      h('figure', { class: 'card', id: 'chart-angle' }, h('figcaption', {}, `Angle estimate${campaign.spec.trial === 'field' ? '' : ' (°)'}`),
        angle.length
          ? lineChart({
              series: [{ points: angle, color: '#b45309', dots: angle.length < 40 }],
              refs: [run.response !== null && run.response !== undefined ? { y: run.response, label: `measured ${resp(run.response)}${respUnit}`, color: '#16a34a', dash: '5 4' } : null,
                campaign.spec.targets[0] ? { y: campaign.spec.targets[0].value, label: `target ${campaign.spec.targets[0].value}${respUnit}`, color: '#dc2626', dash: '2 3' } : null].filter(Boolean),
              xLabel: 'simulated time (s)', yLabel: 'angle (°)', width: 560, height: 300,
            })
          : empty(noAngle())));
  }

  function header() {
    const r = run;
    const p = r.progress;
    const retry = ctx.session.canSubmit && r.state === 'failed'
      ? actionButton({
          cls: 'primary', id: 'retry-run', text: 'Retry run',
          act: async () => { run = await api.post(`/runs/${id}/retry`); header(); },
          refused: (err) => fill(message, notice('error', `Retry refused: ${err.message}`)),
        })
      : null;
    const params = [
      ...campaign.spec.factors.map((f) => [labelUnit(f.name), sig(r.factors[f.name], 6)]),
      ...Object.entries(campaign.spec.fixed).map(([k, v]) => [`${labelUnit(k)} (fixed)`, sig(v, 6)]),
    ];
    fill(head,
      h('nav', { class: 'crumbs' }, h('a', { href: '#/campaigns' }, 'Campaigns'), ' › ', h('a', { href: `#/campaigns/${campaign.id}` }, campaign.name), ' › ', `run ${r.run_order}`),
      h('div', { class: 'page-head' }, h('h1', {}, `Run ${r.run_order} `, h('span', { class: 'muted light' }, `(std ${r.std_order}, ${r.point_type})`), ' ', badge(r.state)), h('div', { class: 'buttons' }, retry)),
      h('div', { class: 'card summary' },
        h('div', { class: 'run-progress' }, progressBar(r.state === 'done' ? 1 : p ? p.fraction : 0, r.state),
          h('div', { class: 'sub' },
            r.state === 'running' && p ? `${pct(p.fraction)} of the time cap · t = ${p.sim_time_s.toFixed(3)} s simulated · ${duration(p.elapsed_s)} of wall time` : '',
            r.state === 'done' ? `finished ${ago(r.finished_at)}` : '', r.state === 'queued' ? (r.attempt ? 'queued again' : 'waiting for a worker') : '')),
        h('div', { class: 'grid2' },
          facts([
            [respName, r.response !== null && r.response !== undefined ? h('span', { class: 'strong big', id: 'run-response' }, `${resp(r.response)}${respUnit}`) : null],
            ['Worker', r.worker],
            ['Attempt', r.attempt ? String(r.attempt) : null],
            ['Seed', String(r.seed)],
            ['Started', r.started_at ? dateTime(r.started_at) : null],
            ['Duration', runDuration(r)],
            ['DEM wall time', r.wall_time_s ? duration(r.wall_time_s) : null],
          ]),
          facts(params))));
    if (r.error) {
      head.append(notice(r.state === 'failed' ? 'error' : 'warn', h('strong', {}, r.state === 'failed' ? 'Failed: ' : r.state === 'done' ? 'Not measured: ' : 'Last error: '), h('span', { id: 'run-error' }, r.error)));
    }
    document.title = `Run ${r.run_order} of ${campaign.name} · demcal`;
  }

  async function drawResults() {
    const r = run;
    const files = r.files || [];
    const parts = [];
    let report = null;
    if (files.includes('result.json')) {
      try {
        report = await api.request('GET', `/runs/${id}/files/result.json`);
      } catch (e) {
        console.warn('result.json:', e.message);
      }
    }
    const pictures = h('div', { class: 'pictures' });
    if (files.includes('final.vtk.gz')) {
      pictures.append(h('figure', { class: 'card picture', id: 'final-picture' }, h('figcaption', {}, 'Final state, drawn from final.vtk.gz'),
        h('img', { src: api.apiUrl(`/runs/${id}/picture.svg?attempt=${r.attempt}`), alt: 'The particles at the end of the run, seen from the side' })));
    }
    for (const f of files.filter((f) => f.endsWith('.svg'))) {
      pictures.append(h('figure', { class: 'card picture' }, h('figcaption', {}, `What the trial measured (${f})`), h('img', { src: `${api.fileUrl(id, f)}?attempt=${r.attempt}`, alt: f })));
    }
    if (pictures.childElementCount) parts.push(section('Final picture', pictures));
    const table = measurementTable(report, campaign.spec.trial);
    if (table) parts.push(section('Measurement', h('div', { class: 'measurement' }, table)));
    if (files.length) {
      parts.push(section('Files', h('ul', { class: 'files', id: 'files' }, files.map((f) => h('li', {}, h('a', { href: api.fileUrl(id, f), download: f.endsWith('.gz') ? f : null, target: f.endsWith('.gz') ? null : '_blank', rel: 'noopener' }, f))))));
    }
    fill(results, parts);
  }

  const reload = debounce(async () => {
    try {
      run = await api.get(`/runs/${id}`);
      if (run.attempt !== attempt) {
        attempt = run.attempt;
        series = await api.get(`/runs/${id}/progress`);
      }
      header();
      drawCharts();
      if (run.state !== 'running' && run.state !== 'queued') await drawResults();
    } catch (e) {
      console.warn('run:', e.message);
    }
  }, 200);

  const stream = subscribe(`/campaigns/${run.campaign_id}/events`, {
    progress: (e) => {
      if (e.run_id !== id || e.data.attempt !== run.attempt) return;
      const points = e.data.samples && e.data.samples.length ? e.data.samples : [e.data];
      const last = series.length ? series[series.length - 1].sim_time_s : -Infinity;
      series.push(...points.filter((p) => p.sim_time_s > last));
      run = { ...run, state: 'running', progress: e.data };
      header();
      drawCharts();
    },
    run: (e) => {
      if (e.run_id === id) reload();
    },
  });
  await stream.ready;
  run = await api.get(`/runs/${id}`);
  attempt = run.attempt;
  series = await api.get(`/runs/${id}/progress`);
  header();
  drawCharts();
  fill(view, head, message, section('Time series', charts), results);
  await drawResults();
  const tick = setInterval(() => {
    if (run.state === 'running') header();
  }, 1000);
  return () => {
    stream.close();
    clearInterval(tick);
  };
}
