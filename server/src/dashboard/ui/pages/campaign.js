// One campaign: its spec, its runs by state and the run table (design point in natural units,
// state, worker, attempt, duration, progress, response), live through the campaign's events.
// Submitters may cancel it and retry failed runs.

import * as api from '../api.js';
import { h, fill, debounce } from '../dom.js';
import { ago, dateTime, design, duration, label, labelUnit, now, resp, response, sig, shortId } from '../format.js';
import { subscribe } from '../live.js';
import { actionButton, badge, countsText, eta, facts, notice, progressBar, section, stateBar } from '../widgets.js';

/** How long a run took or has been going. */
export function runDuration(r) {
  if (r.started_at && r.finished_at && r.state !== 'running') return duration(r.finished_at - r.started_at);
  if (r.state === 'running' && r.started_at) return duration(now() - r.started_at);
  return '';
}

function responseCell(r) {
  if (r.response !== null && r.response !== undefined) return resp(r.response);
  if (r.state === 'done' && r.error) return h('span', { class: 'warn', title: r.error }, 'not measured');
  return '';
}

export function stageLinks(c) {
  const out = [];
  if (c.stage_of) out.push(['Fixed from', h('a', { href: `#/campaigns/${c.stage_of}` }, `campaign ${shortId(c.stage_of)}'s optimum`)]);
  if (c.verifies) out.push(['Verifies', h('a', { href: `#/campaigns/${c.verifies}/analysis` }, `a solution of campaign ${shortId(c.verifies)}`)]);
  return out;
}

export async function render(view, [id], ctx) {
  const canAct = ctx.session.canSubmit;
  const head = h('div');
  const body = h('tbody');
  const message = h('div', { class: 'messages' });
  let campaign = await api.get(`/campaigns/${id}`);
  const factors = campaign.spec.factors;
  const [respName, respUnit] = response(campaign.spec.trial);
  const runs = new Map();
  const rows = new Map();

  const actionCell = (r) => {
    if (!(canAct && r.state === 'failed')) return h('td');
    const btn = h('button', { class: 'small', 'data-action': 'retry' }, 'Retry');
    btn.addEventListener('click', async () => {
      btn.disabled = true;
      try {
        update(await api.post(`/runs/${r.id}/retry`));
        loadCampaign();
      } catch (e) {
        btn.disabled = false;
        fill(message, notice('error', `Retry refused: ${e.message}`));
      }
    });
    return h('td', {}, btn);
  };

  const row = (r) =>
    h('tr', { 'data-run-id': r.id, 'data-state': r.state, class: `run-${r.state}` },
      h('td', { class: 'num' }, h('a', { href: `#/runs/${r.id}` }, r.run_order)),
      h('td', { class: 'num muted' }, r.std_order),
      h('td', { class: 'muted' }, r.point_type),
      factors.map((f) => h('td', { class: 'num' }, sig(r.factors[f.name], 4))),
      h('td', { class: 'num muted' }, r.seed),
      h('td', {}, badge(r.state)),
      h('td', {}, r.worker || ''),
      h('td', { class: 'num' }, r.attempt || ''),
      h('td', { class: 'num', 'data-col': 'duration' }, runDuration(r)),
      h('td', { class: 'progress-cell' }, r.state === 'running' || (r.progress && r.state !== 'done')
        ? progressBar(r.progress ? r.progress.fraction : 0, r.state)
        : r.state === 'done' ? progressBar(1, 'done') : ''),
      h('td', { class: 'num strong', 'data-col': 'response' }, responseCell(r)),
      actionCell(r));

  function update(r) {
    runs.set(r.id, r);
    const tr = row(r);
    const old = rows.get(r.id);
    if (old) old.replaceWith(tr);
    else body.append(tr);
    rows.set(r.id, tr);
  }

  function header() {
    const c = campaign;
    const cancel = canAct && c.state === 'running'
      ? actionButton({
          cls: 'danger', id: 'cancel-campaign', text: 'Cancel campaign',
          ask: `Cancel campaign "${c.name}"? Queued runs are cancelled now, running ones at their next heartbeat.`,
          act: async () => { campaign = await api.post(`/campaigns/${id}/cancel`); header(); },
          refused: (err) => fill(message, notice('error', `Cancel refused: ${err.message}`)),
        })
      : null;
    const left = c.counts.queued + c.counts.running;
    const fixed = Object.entries(c.spec.fixed);
    const target = c.spec.targets[0];
    fill(head,
      h('nav', { class: 'crumbs' }, h('a', { href: '#/campaigns' }, 'Campaigns'), ' › ', c.name),
      h('div', { class: 'page-head' },
        h('h1', {}, c.name, ' ', badge(c.state)),
        h('div', { class: 'buttons' },
          c.analysed || c.state === 'done' || c.state === 'failed'
            ? h('a', { class: 'button primary', href: `#/campaigns/${id}/analysis`, id: 'open-analysis' }, c.spec.design.kind === 'verification' ? 'Verification' : 'Analysis')
            : null,
          canAct ? h('a', { class: 'button', href: `#/submit?copy=${id}` }, 'Submit a copy') : null,
          cancel)),
      h('div', { class: 'summary card' },
        h('div', { class: 'summary-bar' }, stateBar(c.counts),
          h('div', { class: 'sub' }, countsText(c.counts), left > 0 && c.eta_s ? ` · ${eta(c.eta_s)}` : '',
            c.finished_at ? ` · finished ${ago(c.finished_at)}` : '')),
        h('div', { class: 'grid2' },
          facts([
            ['Trial', `${c.spec.trial} (${respName}), ${c.spec.preset} preset`],
            ['Design', `${design(c.spec.design)}; ${c.counts.total} runs${c.spec.replicates > 1 ? `, ${c.spec.replicates} replicates` : ''}; seed ${c.spec.seed}`],
            ['Target', target ? `${target.value}${respUnit}${target.spread ? ` ± ${target.spread}` : ''}` : null],
            ...stageLinks(c),
            ['Created', `${dateTime(c.created_at)} (${ago(c.created_at)})`],
            ['Id', h('span', { class: 'mono' }, c.id)],
          ]),
          h('div', {},
            factors.length
              ? h('table', { class: 'table compact' }, h('thead', {}, h('tr', {}, h('th', {}, 'Factor'), h('th', { class: 'num' }, 'Low (−1)'), h('th', { class: 'num' }, 'High (+1)'))),
                h('tbody', {}, factors.map((f, i) => h('tr', {}, h('td', {}, `${String.fromCharCode(65 + i)}  ${labelUnit(f.name)}`), h('td', { class: 'num' }, sig(f.low)), h('td', { class: 'num' }, sig(f.high))))))
              : null,
            fixed.length
              ? h('details', { class: 'fixed', open: fixed.length <= 4 }, h('summary', {}, `${fixed.length} fixed parameter${fixed.length === 1 ? '' : 's'}`),
                h('ul', { class: 'plain' }, fixed.map(([k, v]) => h('li', {}, `${labelUnit(k)} = ${sig(v, 6)}`))))
              : h('p', { class: 'muted' }, 'Other parameters at the paper\'s calibrated set.')))));
    document.title = `${c.name} · demcal`;
  }

  const loadCampaign = debounce(async () => {
    try {
      campaign = await api.get(`/campaigns/${id}`);
      header();
    } catch (e) {
      console.warn('campaign:', e.message);
    }
  }, 300);
  const pending = new Set();
  const loadRuns = debounce(async () => {
    const ids = [...pending];
    pending.clear();
    for (const run of ids) {
      try {
        update(await api.get(`/runs/${run}`));
      } catch (e) {
        console.warn('run:', e.message);
      }
    }
  }, 150);

  const stream = subscribe(`/campaigns/${id}/events`, {
    run: (e) => {
      pending.add(e.run_id);
      loadRuns();
      loadCampaign();
    },
    progress: (e) => {
      const r = runs.get(e.run_id);
      if (!r) return;
      update({ ...r, state: r.state === 'queued' ? 'running' : r.state, progress: e.data });
    },
    campaign: () => loadCampaign(),
    analysis: () => {
      loadCampaign();
      fill(message, notice('ok', 'The analysis is ready. ', h('a', { href: `#/campaigns/${id}/analysis` }, 'Open it.')));
    },
  });
  await stream.ready;
  campaign = await api.get(`/campaigns/${id}`);
  header();
  const table = h('table', { class: 'table runs', id: 'runs' },
    h('thead', {}, h('tr', {},
      h('th', { class: 'num' }, 'Run'), h('th', { class: 'num' }, 'Std'), h('th', {}, 'Type'),
      factors.map((f, i) => h('th', { class: 'num', title: labelUnit(f.name) }, `${String.fromCharCode(65 + i)}: ${label(f.name).replace(/^soil–(soil|steel) /, '')}`)),
      h('th', { class: 'num' }, 'Seed'), h('th', {}, 'State'), h('th', {}, 'Worker'), h('th', { class: 'num' }, 'Attempt'),
      h('th', { class: 'num' }, 'Duration'), h('th', {}, 'Progress'), h('th', { class: 'num' }, `${respName}${respUnit ? ` (${respUnit})` : ''}`), h('th'))),
    body);
  fill(view, head, message, section('Runs', h('div', { class: 'scroll' }, table)));
  for (const r of await api.get(`/campaigns/${id}/runs`)) update(r);
  // Running durations move with the clock.
  const tick = setInterval(() => {
    for (const [rid, r] of runs) {
      if (r.state !== 'running') continue;
      const cell = rows.get(rid)?.querySelector('[data-col=duration]');
      if (cell) cell.textContent = runDuration(r);
    }
  }, 1000);
  return () => {
    stream.close();
    clearInterval(tick);
  };
}
