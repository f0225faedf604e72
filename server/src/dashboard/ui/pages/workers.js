// Workers: name, state, last seen, current job, runs done, mean run time; live.

import * as api from '../api.js';
import { h, fill, debounce } from '../dom.js';
import { ago, dateTime, duration, now } from '../format.js';
import { subscribe } from '../live.js';
import { notice, progressBar } from '../widgets.js';

/** A worker not heard from for this long is shown as gone, s: several leases of quiet. */
const GONE_AFTER_S = 180;

function row(w) {
  const quiet = now() - w.last_seen;
  const state = w.current_job ? 'running' : quiet > GONE_AFTER_S ? 'gone' : 'idle';
  const job = w.current_job;
  return h('tr', { 'data-worker': w.name, 'data-state': state },
    h('td', { class: 'strong' }, w.name),
    h('td', {}, h('span', { class: `badge badge-${state === 'gone' ? 'cancelled' : state === 'idle' ? 'queued' : 'running'}` }, state)),
    h('td', { title: dateTime(w.last_seen) }, ago(w.last_seen)),
    h('td', { class: 'wide' }, job
      ? [h('a', { href: `#/runs/${job.run}` }, `run ${job.run_order}`), ' of ', h('a', { href: `#/campaigns/${job.campaign}` }, job.campaign_name),
        h('div', { class: 'inline-progress' }, progressBar(job.fraction ?? 0, 'running'), h('span', { class: 'sub' }, job.started_at ? ` ${duration(now() - job.started_at)}` : ''))]
      : h('span', { class: 'muted' }, '—')),
    h('td', { class: 'num' }, w.runs_done),
    h('td', { class: 'num' }, w.mean_run_s ? duration(w.mean_run_s) : ''),
    h('td', { title: dateTime(w.first_seen) }, w.first_seen ? ago(w.first_seen) : ''));
}

export async function render(view) {
  document.title = 'Workers · demcal';
  const body = h('tbody');
  const summary = h('p', { class: 'muted' });
  const table = h('table', { class: 'table', id: 'workers' },
    h('thead', {}, h('tr', {}, ['Worker', 'State', 'Last seen', 'Current job', 'Runs done', 'Mean run time', 'First seen'].map((t, i) => h('th', { class: i === 4 || i === 5 ? 'num' : '' }, t)))),
    body);
  const empty = notice('info', 'No worker has been seen yet. Start one with ', h('code', {}, 'demcal worker --server URL --token WORKER_TOKEN'), '.');
  fill(view, h('div', { class: 'page-head' }, h('h1', {}, 'Workers')), summary, table);
  const load = async () => {
    const list = await api.get('/workers');
    fill(body, list.map(row));
    table.hidden = list.length === 0;
    if (list.length === 0) table.after(empty);
    else empty.remove();
    const busy = list.filter((w) => w.current_job).length;
    const done = list.reduce((n, w) => n + w.runs_done, 0);
    fill(summary, `${list.length} worker${list.length === 1 ? '' : 's'} seen, ${busy} running a job; ${done} runs finished.`);
  };
  const refresh = debounce(() => load().catch((e) => console.warn('workers:', e.message)), 1000);
  const stream = subscribe('/events', { run: refresh, progress: refresh });
  await stream.ready;
  await load();
  const tick = setInterval(refresh, 5000);
  return () => {
    stream.close();
    clearInterval(tick);
  };
}
