//! Errors as RFC 9457 `application/problem+json`: type, title, status, detail, and for a bad
//! spec the field, the value given and what is allowed. Every error answer is one, the
//! framework's own (405, 413, 408) included. A 500 never shows its cause (a panic's text, a
//! SQL error): the cause goes to the log under an id the answer names.

use std::any::Any;

use axum::extract::{FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::spec::SpecErrors;

/// An error answer (boxed: it travels in `Result`s).
#[derive(Debug)]
pub struct Problem(pub Box<Body>);

/// The JSON of an error answer (`application/problem+json`, RFC 9457).
#[derive(Debug, Serialize, utoipa::ToSchema)]
#[schema(as = Problem)]
pub struct Body {
    /// The kind of problem, `/problems/KIND` (e.g. `/problems/invalid-spec`).
    #[serde(rename = "type")]
    pub kind: String,
    /// The HTTP status's reason phrase.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong, in words.
    pub detail: String,
    /// The dotted spec field or query parameter at fault.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// The value given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
    /// What is allowed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allowed: Option<String>,
    /// Every error of a spec, when there are several.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<crate::spec::SpecError>,
    /// Where the server's log tells the cause of an internal error (`/errors/ID`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
    /// Seconds after which the request may succeed (the `Retry-After` header).
    #[serde(skip)]
    pub retry_after_s: Option<u64>,
}

impl Problem {
    pub fn new(status: StatusCode, kind: &str, detail: impl Into<String>) -> Problem {
        Problem(Box::new(Body {
            kind: format!("/problems/{kind}"),
            title: status.canonical_reason().unwrap_or("error").into(),
            status: status.as_u16(),
            detail: detail.into(),
            field: None,
            value: None,
            allowed: None,
            errors: Vec::new(),
            instance: None,
            retry_after_s: None,
        }))
    }

    pub fn not_found(what: &str) -> Problem {
        Problem::new(StatusCode::NOT_FOUND, "not-found", format!("no {what}"))
    }

    /// A request body that is not JSON.
    pub fn bad_json(e: &serde_json::Error) -> Problem {
        Problem::new(StatusCode::BAD_REQUEST, "bad-json", format!("the body is not valid JSON: {e}"))
    }

    /// A value out of bounds: `field` = `value`, `allowed`.
    pub fn invalid(field: &str, value: impl ToString, allowed: impl Into<String>) -> Problem {
        let (value, allowed) = (value.to_string(), allowed.into());
        let mut p =
            Problem::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid-spec", format!("{field} = {value}: {allowed}"));
        p.0.field = Some(field.into());
        p.0.value = Some(value);
        p.0.allowed = Some(allowed);
        p
    }

    /// A query parameter that cannot be read: 400 naming it, its value and what is allowed.
    pub fn bad_query(field: &str, value: &str, allowed: &str) -> Problem {
        let mut p = Problem::new(
            StatusCode::BAD_REQUEST,
            "bad-query",
            format!("query parameter {field} = {value:?}: {allowed}"),
        );
        p.0.field = Some(field.into());
        p.0.value = Some(value.into());
        p.0.allowed = Some(allowed.into());
        p
    }

    /// An internal error: `cause` goes to the log under a fresh id, the answer names only the id.
    pub fn internal(cause: impl std::fmt::Display) -> Problem {
        let id = format!("{:016x}", rand::random::<u64>());
        tracing::error!(error_id = %id, "internal error: {cause}");
        let mut p = Problem::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            format!("internal error {id}; the server's log has its cause"),
        );
        p.0.instance = Some(format!("/errors/{id}"));
        p
    }

    /// The service cannot answer now (the database is locked, a pre-flight is running): 503
    /// with `Retry-After`.
    pub fn unavailable(kind: &str, detail: impl Into<String>, retry_after_s: u64) -> Problem {
        let mut p = Problem::new(StatusCode::SERVICE_UNAVAILABLE, kind, detail);
        p.0.retry_after_s = Some(retry_after_s);
        p
    }
}

impl From<SpecErrors> for Problem {
    fn from(e: SpecErrors) -> Problem {
        let first = e.0.first().cloned();
        let mut p = match &first {
            Some(f) => Problem::invalid(&f.field, &f.value, f.allowed.clone()),
            None => Problem::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid-spec", "invalid spec"),
        };
        p.0.detail = e.to_string();
        p.0.errors = e.0;
        p
    }
}

/// Seconds a client should wait after the database was busy.
const BUSY_RETRY_S: u64 = 5;

impl From<sqlx::Error> for Problem {
    fn from(e: sqlx::Error) -> Problem {
        if super::store::is_busy(&e) {
            tracing::warn!("database busy: {e}");
            return Problem::unavailable(
                "database-busy",
                "the database is locked or busy (another process holds it); try again shortly",
                BUSY_RETRY_S,
            );
        }
        Problem::internal(e)
    }
}

/// The most characters of a given value (or of the text quoting it) an error answer echoes:
/// enough to recognise it, and a 1 MiB cell answers in well under a kilobyte.
const MAX_ECHO: usize = 200;

/// The most spec errors one answer lists (a spec has far fewer fields).
const MAX_ERRORS: usize = 100;

/// `text`, or its first [`MAX_ECHO`] characters and how long it was.
fn bounded(text: &mut String) {
    if let Some((cut, _)) = text.char_indices().nth(MAX_ECHO) {
        let len = text.len();
        text.truncate(cut);
        text.push_str(&format!("… ({len} bytes in all)"));
    }
}

impl IntoResponse for Problem {
    fn into_response(mut self) -> Response {
        let status = StatusCode::from_u16(self.0.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let b = &mut self.0;
        b.errors.truncate(MAX_ERRORS);
        for e in &mut b.errors {
            bounded(&mut e.value);
        }
        // The detail quotes the value (and, for a spec, every error): as long as all of them
        // bounded, with room for the words around them.
        let detail_bound = (b.errors.len().max(1)) * 2 * MAX_ECHO + 1000;
        if let Some((cut, _)) = b.detail.char_indices().nth(detail_bound) {
            b.detail.truncate(cut);
            b.detail.push('…');
        }
        if let Some(v) = &mut b.value {
            bounded(v);
        }
        let body = serde_json::to_string(&self.0).unwrap_or_default();
        let mut response = (status, [(header::CONTENT_TYPE, "application/problem+json")], body).into_response();
        if let Some(s) = self.0.retry_after_s {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        response
    }
}

/// Makes every error answer that is not one yet (the framework's 405, 408, 413 and
/// rejections) a problem+json of the same status and headers; a 4xx keeps its text as the
/// detail, a 5xx shows none.
pub async fn as_problems(request: Request, next: Next) -> Response {
    let response = next.run(request).await;
    let status = response.status();
    // A JSON answer (a problem, or `/health`'s 503) already says what it means.
    let is_json = response.headers().get(header::CONTENT_TYPE).is_some_and(|v| {
        v.as_bytes().starts_with(b"application/problem+json") || v.as_bytes().starts_with(b"application/json")
    });
    if status.as_u16() < 400 || is_json {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let text = axum::body::to_bytes(body, 4096).await.map(|b| String::from_utf8_lossy(&b).into_owned());
    let problem = match status {
        StatusCode::METHOD_NOT_ALLOWED => {
            let allow = parts.headers.get(header::ALLOW).and_then(|v| v.to_str().ok()).unwrap_or("");
            Problem::new(status, "method-not-allowed", format!("this resource allows only {allow}"))
        }
        StatusCode::PAYLOAD_TOO_LARGE => Problem::new(
            status,
            "body-too-large",
            format!("the request body is over the limit of {} bytes", super::limits::BODY_LIMIT),
        ),
        StatusCode::REQUEST_TIMEOUT => Problem::new(
            status,
            "timeout",
            format!("the request took longer than {} s", super::limits::REQUEST_TIMEOUT.as_secs()),
        ),
        s if s.is_server_error() => {
            let mut p = Problem::internal(format!("{s} answered as {:?}", text.unwrap_or_default()));
            p.0.status = s.as_u16();
            p.0.title = s.canonical_reason().unwrap_or("error").into();
            p
        }
        s => Problem::new(s, "bad-request", text.ok().filter(|t| !t.is_empty()).unwrap_or_else(|| s.to_string())),
    };
    parts.headers.remove(header::CONTENT_LENGTH);
    let answer = problem.into_response();
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
    Response::from_parts(parts, answer.into_body())
}

/// The answer to a handler that panicked: a 500 naming an id under which the log holds the
/// panic's message.
pub fn panicked(panic: Box<dyn Any + Send + 'static>) -> Response {
    let text = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("a panic without a message");
    Problem::internal(format!("a handler panicked: {text}")).into_response()
}

/// `axum::extract::Query` whose rejection is a problem+json 400 naming the parameter.
pub struct Query<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequestParts<S> for Query<T> {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Problem> {
        match axum::extract::Query::<T>::from_request_parts(parts, state).await {
            Ok(q) => Ok(Query(q.0)),
            Err(e) => {
                // serde_urlencoded says "Failed to deserialize query string: FIELD: why".
                let text = e.body_text();
                let (field, why) = text
                    .split_once("query string: ")
                    .and_then(|(_, rest)| rest.split_once(": "))
                    .unwrap_or(("query", text.as_str()));
                let value = parts
                    .uri
                    .query()
                    .into_iter()
                    .flat_map(|q| q.split('&'))
                    .find_map(|pair| pair.strip_prefix(field).and_then(|v| v.strip_prefix('=')))
                    .unwrap_or("");
                Err(Problem::bad_query(field, value, why))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    async fn body_of(response: Response) -> String {
        let bytes = axum::body::to_bytes(response.into_body(), 1 << 16).await.unwrap();
        String::from_utf8(bytes.to_vec()).unwrap()
    }

    #[tokio::test]
    async fn a_500_names_an_id_and_never_its_cause() {
        let body =
            body_of(Problem::internal("error returned from database: (code: 1) no such table: runs").into_response())
                .await;
        assert!(!body.contains("no such table") && !body.contains("database"), "{body}");
        let id = body.split("/errors/").nth(1).map(|rest| &rest[..16]).unwrap();
        assert!(body.contains(&format!("internal error {id}")), "{body}");
        let response = panicked(Box::new(String::from("index out of bounds: the len is 3 but the index is 7")));
        assert_eq!(response.status(), StatusCode::INTERNAL_SERVER_ERROR);
        let body = body_of(response).await;
        assert!(!body.contains("index out of bounds") && body.contains("/errors/"), "{body}");
    }
}
