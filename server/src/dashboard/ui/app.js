// The dashboard's shell: the session (whoami), the router over hash routes, and the page
// lifecycle. Each page module exports render(view, params, ctx) and may return a function that
// stops what it started (event streams, timers) when the page is left.

import * as api from './api.js';
import { h, fill } from './dom.js';
import * as login from './pages/login.js';
import * as campaigns from './pages/campaigns.js';
import * as campaign from './pages/campaign.js';
import * as run from './pages/run.js';
import * as analysis from './pages/analysis.js';
import * as workers from './pages/workers.js';
import * as submit from './pages/submit.js';

const ROUTES = [
  [/^\/?$/, campaigns, 'campaigns'],
  [/^\/campaigns$/, campaigns, 'campaigns'],
  [/^\/campaigns\/([0-9a-f-]{36})$/, campaign, 'campaigns'],
  [/^\/campaigns\/([0-9a-f-]{36})\/analysis$/, analysis, 'campaigns'],
  [/^\/runs\/([0-9a-f-]{36})$/, run, 'campaigns'],
  [/^\/workers$/, workers, 'workers'],
  [/^\/submit$/, submit, 'submit'],
  [/^\/login$/, login, 'login'],
];

/** What every page knows: the role, and what it may do. */
export const session = {
  role: null,
  openRead: false,
  get canSubmit() {
    return this.role === 'admin' || this.role === 'submit';
  },
};

let leave = null;

function showSession() {
  const el = document.getElementById('session');
  const t = api.token();
  document.getElementById('nav-submit').hidden = !session.canSubmit;
  if (t && session.role) {
    fill(el, h('span', { class: `role role-${session.role}`, title: 'The role of your token' }, session.role),
      h('button', { class: 'link', onclick: logout }, 'Log out'));
  } else {
    fill(el, session.openRead ? h('span', { class: 'muted' }, 'read only') : null,
      h('a', { href: '#/login' }, 'Log in'));
  }
}

function logout() {
  api.clearToken();
  session.role = null;
  location.hash = session.openRead ? '#/campaigns' : '#/login';
  refreshSession().then(route);
}

/** Asks the server who the token is; false when the page needs a (valid) token to read. */
export async function refreshSession() {
  try {
    const me = await api.get('/whoami');
    session.role = me.role;
    session.openRead = me.open_read;
    showSession();
    return Boolean(me.role) || me.open_read;
  } catch (e) {
    if (e instanceof api.ApiError && e.status === 401) {
      if (api.token()) api.clearToken();
      session.role = null;
      showSession();
      return false;
    }
    throw e;
  }
}

function parse() {
  const raw = location.hash.replace(/^#/, '') || '/';
  const [path, query] = raw.split('?');
  return { path, query: new URLSearchParams(query || '') };
}

export async function route() {
  if (leave) {
    try {
      leave();
    } catch (e) {
      console.warn('leaving the page:', e);
    }
    leave = null;
  }
  const view = document.getElementById('view');
  const { path, query } = parse();
  const match = ROUTES.map(([re, page, nav]) => [path.match(re), page, nav]).find(([m]) => m);
  for (const a of document.querySelectorAll('[data-nav]')) a.classList.toggle('active', match && a.dataset.nav === match[2]);
  if (!match) {
    fill(view, h('h1', {}, 'Not found'), h('p', {}, 'No page here. ', h('a', { href: '#/campaigns' }, 'Campaigns')));
    return;
  }
  const [m, page] = match;
  const ctx = { session, query, navigate: (hash) => (location.hash = hash), refreshSession };
  fill(view, h('p', { class: 'muted' }, 'Loading…'));
  try {
    const stop = await page.render(view, m.slice(1), ctx);
    leave = typeof stop === 'function' ? stop : null;
  } catch (e) {
    if (e instanceof api.ApiError && e.status === 401) {
      location.hash = `#/login?next=${encodeURIComponent(path)}`;
      return;
    }
    fill(view, h('h1', {}, 'Something went wrong'), h('p', { class: 'error-box' }, e.message || String(e)));
    console.error(e);
  }
}

async function start() {
  const ok = await refreshSession();
  if (!ok && parse().path !== '/login') {
    location.replace(`#/login?next=${encodeURIComponent(parse().path)}`);
  }
  window.addEventListener('hashchange', () => route());
  await route();
}

start();
