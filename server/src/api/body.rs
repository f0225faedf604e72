//! A JSON body extractor whose refusals are `ApiError`s: a body that is not JSON is 400, a body
//! of the wrong shape (unknown or missing field, wrong type) is 422 naming the field.

use super::error::ApiErr;
use axum::extract::rejection::JsonRejection;
use axum::extract::{FromRequest, Request};
use axum::http::StatusCode;
use serde::de::DeserializeOwned;
use wire::FieldError;

/// A JSON request body.
#[derive(Debug)]
pub struct Body<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for Body<T> {
    type Rejection = ApiErr;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        match axum::Json::<T>::from_request(req, state).await {
            Ok(axum::Json(v)) => Ok(Body(v)),
            Err(JsonRejection::JsonDataError(e)) => {
                // "factors[0].low: invalid type: string "x", expected f64 at line 1 column 40"
                let text = std::error::Error::source(&e).map(|s| s.to_string()).unwrap_or_else(|| e.body_text());
                let (field, reason) = match text.split_once(": ") {
                    Some((f, r)) if !f.contains(' ') => (f.to_string(), r.to_string()),
                    _ => ("body".to_string(), text),
                };
                Err(ApiErr::fields(vec![FieldError::new(field, reason)]))
            }
            Err(JsonRejection::BytesRejection(e)) => {
                Err(ApiErr::new(StatusCode::PAYLOAD_TOO_LARGE, format!("body refused: {}", e.body_text())))
            }
            Err(e) => Err(ApiErr::new(StatusCode::BAD_REQUEST, e.body_text())),
        }
    }
}
