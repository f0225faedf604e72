// The REST API, /api/v1, with the session's token. The token lives in sessionStorage for the
// Authorization header, and in a cookie that the server accepts for reads only, because an
// EventSource, an <img> and a file link cannot send a header.

const BASE = '/api/v1';
const KEY = 'demcal.token';
const COOKIE = 'demcal_token';

export class ApiError extends Error {
  constructor(status, body) {
    super(body && body.error ? body.error : `HTTP ${status}`);
    this.status = status;
    this.body = body || {};
  }

  /** The refused fields of a 422: [{field, reason}]. */
  get fields() {
    return this.body.fields || [];
  }
}

function setCookie(value, maxAge) {
  const age = maxAge === undefined ? '' : `; Max-Age=${maxAge}`;
  document.cookie = `${COOKIE}=${encodeURIComponent(value)}; Path=/api/; SameSite=Strict${age}`;
}

function cookieToken() {
  const pair = document.cookie.split(';').map((c) => c.trim()).find((c) => c.startsWith(`${COOKIE}=`));
  return pair ? decodeURIComponent(pair.slice(COOKIE.length + 1)) : null;
}

export function token() {
  let t = sessionStorage.getItem(KEY);
  if (!t) {
    // A new tab of the same browser session: adopt the cookie's token.
    t = cookieToken();
    if (t) sessionStorage.setItem(KEY, t);
  }
  return t || null;
}

export function setToken(t) {
  sessionStorage.setItem(KEY, t);
  setCookie(t);
}

export function clearToken() {
  sessionStorage.removeItem(KEY);
  setCookie('', 0);
}

export async function request(method, path, body) {
  const headers = { Accept: 'application/json' };
  const t = token();
  if (t) headers.Authorization = `Bearer ${t}`;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const resp = await fetch(BASE + path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await resp.text();
  let data = null;
  if (text) {
    try {
      data = JSON.parse(text);
    } catch {
      data = { error: text };
    }
  }
  if (!resp.ok) throw new ApiError(resp.status, data);
  return data;
}

export const get = (path) => request('GET', path);
export const post = (path, body) => request('POST', path, body ?? {});

/** The URL of a run's file (read with the session's cookie). */
export function fileUrl(run, name) {
  return `${BASE}/runs/${run}/files/${encodeURIComponent(name)}`;
}

export function apiUrl(path) {
  return BASE + path;
}
