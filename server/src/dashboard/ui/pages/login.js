// Log in: a token (demcal token create --role …) kept for this browser session.

import * as api from '../api.js';
import { h, fill } from '../dom.js';

export async function render(view, _params, ctx) {
  document.title = 'Log in · demcal';
  const next = ctx.query.get('next') || '/campaigns';
  const input = h('input', { id: 'token', name: 'token', type: 'password', autocomplete: 'off', spellcheck: 'false', placeholder: 'dmc_…', required: true });
  const error = h('div', { class: 'field-error', 'data-error-for': 'token' });
  const form = h('form', { class: 'card login', id: 'login-form', novalidate: true },
    h('h1', {}, 'Log in'),
    h('p', { class: 'muted' },
      ctx.session.openRead
        ? 'This server lets anyone read. Log in with a submit or admin token to submit campaigns, cancel them and retry runs.'
        : 'This server needs a token to show its campaigns. A read token shows everything; a submit or admin token also submits, cancels and retries.'),
    h('label', { for: 'token' }, 'Token'),
    h('div', { class: 'field', 'data-field': 'token' }, input, error),
    h('p', { class: 'hint' }, 'Create one with ', h('code', {}, 'demcal token create --role submit --db …'), '. It is kept for this browser session only.'),
    h('div', { class: 'actions' }, h('button', { type: 'submit', class: 'primary' }, 'Log in'),
      ctx.session.openRead ? h('a', { href: '#/campaigns', class: 'button' }, 'Continue read-only') : null));
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    fill(error);
    const t = input.value.trim();
    if (!t) {
      fill(error, 'Paste a token.');
      return;
    }
    api.setToken(t);
    try {
      const ok = await ctx.refreshSession();
      if (!ok) {
        fill(error, 'The server does not know this token.');
        return;
      }
      ctx.navigate(`#${next}`);
    } catch (err) {
      api.clearToken();
      fill(error, err.message);
    }
  });
  fill(view, form);
  input.focus();
}
