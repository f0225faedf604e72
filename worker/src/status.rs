//! What an HTTP status means to the worker: the contract's four kinds of answer.

use reqwest::StatusCode;

/// How the worker treats an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Class {
    /// 2xx: done.
    Success,
    /// 5xx, 429 Too Many Requests, 408 Request Timeout: the server is restarting, overloaded or
    /// behind a proxy that timed out; try again after a backoff.
    Transient,
    /// 409 Conflict: the lease passed to another attempt; stop and drop the job silently.
    LeaseLost,
    /// 413 Payload Too Large: an upload over the server's limit; go on without the file.
    TooLarge,
    /// Any other status (401 bad token, 403 wrong role, 404, 400, a redirect): retrying cannot
    /// help; log the server's error and drop.
    Fatal,
}

/// The class of a status code.
pub(crate) fn classify(status: StatusCode) -> Class {
    match status {
        s if s.is_success() => Class::Success,
        StatusCode::CONFLICT => Class::LeaseLost,
        StatusCode::PAYLOAD_TOO_LARGE => Class::TooLarge,
        StatusCode::TOO_MANY_REQUESTS | StatusCode::REQUEST_TIMEOUT => Class::Transient,
        s if s.is_server_error() => Class::Transient,
        _ => Class::Fatal,
    }
}

/// Whether a request that got no answer (or a broken one) is worth retrying: a refused or reset
/// connection, a timeout, a body cut short. A request that could not be built, or an answer that
/// is not the JSON the contract promises, is not.
pub(crate) fn transport_is_transient(err: &reqwest::Error) -> bool {
    !(err.is_builder() || err.is_decode() || err.is_redirect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn class(code: u16) -> Class {
        classify(StatusCode::from_u16(code).unwrap())
    }

    #[test]
    fn success_codes_including_no_content_are_success() {
        for code in [200, 201, 204] {
            assert_eq!(class(code), Class::Success, "{code}");
        }
    }

    #[test]
    fn server_errors_and_throttling_are_transient() {
        for code in [500, 502, 503, 504, 429, 408] {
            assert_eq!(class(code), Class::Transient, "{code}");
        }
    }

    #[test]
    fn conflict_means_lease_lost_and_413_means_file_too_large() {
        assert_eq!(class(409), Class::LeaseLost);
        assert_eq!(class(413), Class::TooLarge);
    }

    #[test]
    fn other_client_errors_and_redirects_are_fatal() {
        for code in [400, 401, 403, 404, 405, 422, 301, 302] {
            assert_eq!(class(code), Class::Fatal, "{code}");
        }
    }
}
