//! Bearer tokens and roles: every write needs its role, reads need `read` unless the server
//! was started open for reading.
//!
//! A browser's `EventSource`, `<img>` and file links cannot send an `Authorization` header, so
//! reads also take the token from the dashboard's cookie ([`COOKIE`], set by its login form,
//! `SameSite=Strict`). Only reads: a write always needs the header, which no other site can make
//! a browser send, so the cookie opens no way to forge requests.

use super::Shared;
use super::error::{ApiErr, ApiResult};
use axum::http::{HeaderMap, StatusCode, header};
use wire::Role;

/// The cookie the dashboard keeps its token in.
pub const COOKIE: &str = "demcal_token";

/// The token a request presents: the bearer header, or for a read the dashboard's cookie.
pub fn presented(headers: &HeaderMap, needed: Role) -> Option<&str> {
    let bearer = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim);
    bearer.or_else(|| (needed == Role::Read).then(|| cookie(headers, COOKIE)).flatten())
}

/// The value of cookie `name`.
fn cookie<'a>(headers: &'a HeaderMap, name: &str) -> Option<&'a str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.trim())
        .filter(|v| !v.is_empty())
}

/// The role of the request's token (401 for a missing or unknown token when one is needed).
pub async fn require(state: &Shared, headers: &HeaderMap, needed: Role) -> ApiResult<Option<Role>> {
    let token = presented(headers, needed);
    let role = match token {
        Some(t) => state.store.token_role(t).await?,
        None => None,
    };
    match role {
        Some(r) if r.allows(needed) => Ok(Some(r)),
        Some(r) => Err(ApiErr::new(
            StatusCode::FORBIDDEN,
            format!("a {} token may not do this: it needs the {} role", r.as_str(), needed.as_str()),
        )),
        None if needed == Role::Read && state.open_read => Ok(None),
        None if token.is_some() => Err(ApiErr::new(StatusCode::UNAUTHORIZED, "unknown token")),
        None => Err(ApiErr::new(StatusCode::UNAUTHORIZED, "a bearer token is needed (Authorization: Bearer …)")),
    }
}

/// Refuses a request with no known token before its body is read (so an anonymous client
/// learns nothing from validation); the handlers then check the role. Reads pass without a
/// token on an open-read server; the OpenAPI document and `whoami` (which tells a page whether
/// it needs to log in) are public.
pub async fn authenticate(
    axum::extract::State(state): axum::extract::State<Shared>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    use axum::response::IntoResponse;
    let read = req.method() == axum::http::Method::GET;
    let path = req.uri().path();
    let public = path.ends_with("/openapi.json") || (read && path.ends_with("/whoami"));
    if public || (read && state.open_read) {
        return next.run(req).await;
    }
    let needed = if read { Role::Read } else { Role::Worker };
    match require(&state, req.headers(), needed).await {
        // Any known token passes here; the handler checks the role it needs.
        Ok(_) => next.run(req).await,
        Err(e) if e.status == StatusCode::FORBIDDEN => next.run(req).await,
        Err(e) => e.into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    #[test]
    fn the_cookie_stands_in_for_the_header_for_reads_only() {
        let mut h = HeaderMap::new();
        h.insert(header::COOKIE, HeaderValue::from_static("theme=dark; demcal_token=dmc_abc ; x=1"));
        assert_eq!(presented(&h, Role::Read), Some("dmc_abc"));
        assert_eq!(presented(&h, Role::Submit), None, "a cookie never authorises a write");
        h.insert(header::AUTHORIZATION, HeaderValue::from_static("Bearer dmc_header"));
        assert_eq!(presented(&h, Role::Read), Some("dmc_header"), "the header wins");
        assert_eq!(presented(&h, Role::Submit), Some("dmc_header"));
        let mut empty = HeaderMap::new();
        empty.insert(header::COOKIE, HeaderValue::from_static("demcal_token="));
        assert_eq!(presented(&empty, Role::Read), None);
    }
}
