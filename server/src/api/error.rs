//! Errors as HTTP answers: a status and a `wire::ApiError` body.

use crate::store::StoreError;
use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use wire::{ApiError, FieldError};

/// An error answer.
#[derive(Debug)]
pub struct ApiErr {
    /// The status.
    pub status: StatusCode,
    /// The body.
    pub body: ApiError,
}

impl ApiErr {
    /// An answer with a message.
    pub fn new(status: StatusCode, error: impl Into<String>) -> Self {
        ApiErr { status, body: ApiError { error: error.into(), fields: Vec::new() } }
    }

    /// 422 naming each bad field.
    pub fn fields(fields: Vec<FieldError>) -> Self {
        let n = fields.len();
        ApiErr {
            status: StatusCode::UNPROCESSABLE_ENTITY,
            body: ApiError {
                error: format!("the request has {n} invalid field{}", if n == 1 { "" } else { "s" }),
                fields,
            },
        }
    }

    /// 404.
    pub fn not_found(what: impl Into<String>) -> Self {
        ApiErr::new(StatusCode::NOT_FOUND, format!("{} not found", what.into()))
    }
}

impl From<StoreError> for ApiErr {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound(what) => ApiErr::not_found(what),
            StoreError::Conflict(why) => ApiErr::new(StatusCode::CONFLICT, why),
            StoreError::State(why) => ApiErr::new(StatusCode::CONFLICT, why),
            other => {
                tracing::error!("storage: {other}");
                ApiErr::new(StatusCode::INTERNAL_SERVER_ERROR, other.to_string())
            }
        }
    }
}

impl IntoResponse for ApiErr {
    fn into_response(self) -> Response {
        (self.status, Json(self.body)).into_response()
    }
}

/// Handler result.
pub type ApiResult<T> = Result<T, ApiErr>;
