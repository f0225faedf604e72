// Small pieces the pages share: state badges, progress bars, counts by state, notices.

import { h, setWidth } from './dom.js';
import { duration } from './format.js';

export const STATES = ['done', 'running', 'queued', 'failed', 'cancelled'];

export function badge(state) {
  return h('span', { class: `badge badge-${state}`, 'data-state': state }, state);
}

/** A bar of a campaign's runs by state: done, running, failed, cancelled, the rest queued. */
export function stateBar(counts) {
  const bar = h('div', { class: 'statebar', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': counts.total, 'aria-valuenow': counts.done });
  const total = counts.total || 1;
  for (const st of ['done', 'failed', 'cancelled', 'running', 'queued']) {
    if (!counts[st]) continue;
    bar.append(setWidth(h('span', { class: `seg seg-${st}`, title: `${counts[st]} ${st}` }), counts[st] / total));
  }
  return bar;
}

/** "12 done · 2 running · 1 queued" (states with runs only). */
export function countsText(counts) {
  const parts = STATES.filter((st) => counts[st] > 0).map((st) => h('span', { class: `count count-${st}` }, `${counts[st]} ${st}`));
  const out = [];
  parts.forEach((p, i) => out.push(i ? ' · ' : '', p));
  return h('span', { class: 'counts' }, out.length ? out : 'no runs');
}

/** A thin bar of one run's progress, 0–1. */
export function progressBar(fraction, state) {
  const f = Number.isFinite(fraction) ? fraction : 0;
  return h('div', { class: `progress progress-${state || ''}`, title: `${Math.round(100 * f)} % of the time cap` }, setWidth(h('span'), f));
}

export function eta(seconds) {
  return Number.isFinite(seconds) ? `≈ ${duration(seconds)} left` : '';
}

export function notice(kind, ...text) {
  return h('div', { class: `notice notice-${kind}` }, ...text);
}

/** A definition list from [label, value] pairs (values may be nodes); empty values left out. */
export function facts(pairs) {
  const dl = h('dl', { class: 'facts' });
  for (const [k, v] of pairs) {
    if (v === null || v === undefined || v === '') continue;
    dl.append(h('dt', {}, k), h('dd', {}, v));
  }
  return dl;
}

/** A section with a heading. */
export function section(title, ...body) {
  return h('section', { class: 'section' }, h('h2', {}, title), ...body);
}

// A button that runs one server action: asks first when `ask` is given, stays disabled while the
// request runs, and is enabled again with `refused(err)` called if the server says no.
export function actionButton({ cls, id, text, ask, act, refused }) {
  return h('button', { class: cls, id, onclick: async (e) => {
    if (ask && !confirm(ask)) return;
    e.target.disabled = true;
    try {
      await act();
    } catch (err) {
      e.target.disabled = false;
      refused(err);
    }
  } }, text);
}
