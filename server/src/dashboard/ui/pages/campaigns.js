// Campaigns: each with its runs by state, ETA, stage and target, live.

import * as api from '../api.js';
import { h, fill, debounce } from '../dom.js';
import { ago, dateTime, design, response, shortId, duration } from '../format.js';
import { subscribe } from '../live.js';
import { badge, countsText, eta, stateBar, notice } from '../widgets.js';

function targetText(c) {
  const t = c.spec.targets[0];
  if (!t) return h('span', { class: 'muted' }, '—');
  const [, u] = response(c.spec.trial);
  return `${t.value}${u}${t.spread ? ` ± ${t.spread}` : ''}`;
}

function stageText(c, byId) {
  const link = (id, prefix) => {
    const other = byId.get(id);
    return [prefix, h('a', { href: `#/campaigns/${id}` }, other ? other.name : shortId(id))];
  };
  if (c.verifies) return h('span', {}, link(c.verifies, 'verifies '));
  if (c.stage_of) return h('span', {}, link(c.stage_of, 'fixed from '));
  return h('span', { class: 'muted' }, 'first stage');
}

function row(c, byId) {
  const left = c.counts.queued + c.counts.running;
  const timing = left > 0 ? eta(c.eta_s) || (c.counts.running ? 'first runs under way' : 'waiting for a worker') : c.finished_at ? `took ${duration(c.finished_at - c.created_at)}` : '';
  return h('tr', { 'data-campaign-id': c.id, 'data-state': c.state },
    h('td', {},
      h('a', { href: `#/campaigns/${c.id}`, class: 'strong' }, c.name),
      h('div', { class: 'sub' }, `${c.spec.trial} · ${c.spec.preset} preset · `, h('span', { class: 'mono' }, shortId(c.id)))),
    h('td', {}, design(c.spec.design), h('div', { class: 'sub' }, c.spec.factors.length ? `${c.spec.factors.length} factors · ` : 'fixed set · ', `${c.counts.total} runs`)),
    h('td', {}, targetText(c)),
    h('td', {}, stageText(c, byId)),
    h('td', { class: 'wide' }, stateBar(c.counts), h('div', { class: 'sub' }, countsText(c.counts))),
    h('td', {}, timing),
    h('td', {}, badge(c.state), c.analysed ? h('div', { class: 'sub' }, h('a', { href: `#/campaigns/${c.id}/analysis` }, 'analysis')) : null),
    h('td', { title: dateTime(c.created_at) }, ago(c.created_at)));
}

export async function render(view, _params, ctx) {
  document.title = 'Campaigns · demcal';
  const body = h('tbody');
  const table = h('table', { class: 'table', id: 'campaigns' },
    h('thead', {}, h('tr', {}, ['Campaign', 'Design', 'Target', 'Stage', 'Runs', 'Time', 'State', 'Created'].map((t) => h('th', {}, t)))),
    body);
  const empty = notice('info', 'No campaigns yet. ', ctx.session.canSubmit ? h('a', { href: '#/submit' }, 'Submit one.') : 'Submit one with demcal campaign submit, or log in with a submit token.');
  const summary = h('p', { class: 'muted' });
  fill(view,
    h('div', { class: 'page-head' }, h('h1', {}, 'Campaigns'),
      ctx.session.canSubmit ? h('a', { class: 'button primary', href: '#/submit', id: 'new-campaign' }, 'New campaign') : null),
    summary, table);

  const load = async () => {
    const list = await api.get('/campaigns');
    const byId = new Map(list.map((c) => [c.id, c]));
    fill(body, list.map((c) => row(c, byId)));
    table.hidden = list.length === 0;
    if (list.length === 0) table.after(empty);
    else empty.remove();
    const running = list.filter((c) => c.state === 'running').length;
    fill(summary, `${list.length} campaign${list.length === 1 ? '' : 's'}, ${running} running.`);
  };
  const refresh = debounce(() => load().catch((e) => console.warn('campaigns:', e.message)), 400);
  const stream = subscribe('/events', { run: refresh, campaign: refresh, analysis: refresh });
  await stream.ready;
  await load();
  // ETAs and ages move with the clock.
  const tick = setInterval(refresh, 15000);
  return () => {
    stream.close();
    clearInterval(tick);
  };
}
