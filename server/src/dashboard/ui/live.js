// Live updates: the server's Server-Sent Events (/api/v1/events, /api/v1/campaigns/ID/events).
// A page subscribes before it loads its data and loads once the stream is open, so no change
// falls between the two. The browser reconnects by itself with Last-Event-ID; the dot in the
// top bar says whether the stream is up.

import { apiUrl } from './api.js';

const KINDS = ['run', 'progress', 'campaign', 'analysis'];
const open = new Set();

function indicator() {
  const el = document.getElementById('live');
  if (!el) return;
  const streams = [...open];
  const up = streams.some((es) => es.readyState === EventSource.OPEN);
  el.className = streams.length === 0 ? 'live' : up ? 'live live-on' : 'live live-off';
  el.textContent = streams.length === 0 ? '' : up ? 'live' : 'reconnecting…';
}

/**
 * Subscribes to `path` (under /api/v1) with a handler per event kind, each given the event
 * (wire::Event). Resolves once the stream is open (or after 3 s, so a page never hangs on it);
 * the result's close() ends it.
 */
export function subscribe(path, handlers) {
  const es = new EventSource(apiUrl(path));
  open.add(es);
  for (const kind of KINDS) {
    if (!handlers[kind]) continue;
    es.addEventListener(kind, (e) => {
      let event;
      try {
        event = JSON.parse(e.data);
      } catch {
        return;
      }
      handlers[kind](event);
    });
  }
  const ready = new Promise((resolve) => {
    es.addEventListener('open', () => {
      indicator();
      resolve();
    });
    setTimeout(resolve, 3000);
  });
  es.addEventListener('error', indicator);
  indicator();
  return {
    ready,
    close() {
      es.close();
      open.delete(es);
      indicator();
    },
  };
}
