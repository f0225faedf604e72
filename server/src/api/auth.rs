//! Bearer tokens and roles: every write needs its role, reads need `read` unless the server
//! was started open for reading.

use super::Shared;
use super::error::{ApiErr, ApiResult};
use axum::http::{HeaderMap, StatusCode, header};
use wire::Role;

/// The role of the request's token (401 for a missing or unknown token when one is needed).
pub async fn require(state: &Shared, headers: &HeaderMap, needed: Role) -> ApiResult<Option<Role>> {
    let token = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim);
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
/// token on an open-read server, and the OpenAPI document is public.
pub async fn authenticate(
    axum::extract::State(state): axum::extract::State<Shared>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    use axum::response::IntoResponse;
    let read = req.method() == axum::http::Method::GET;
    let public = req.uri().path().ends_with("/openapi.json");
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
