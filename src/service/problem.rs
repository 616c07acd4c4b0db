//! Errors as RFC 9457 `application/problem+json`: type, title, status, detail, and for a bad
//! spec the field, the value given and what is allowed.

use axum::extract::FromRequestParts;
use axum::http::request::Parts;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde::Serialize;

use rheolab::spec::SpecErrors;

/// An error answer (boxed: it travels in `Result`s).
#[derive(Debug)]
pub struct Problem(pub Box<Body>);

/// The JSON of an error answer.
#[derive(Debug, Serialize)]
pub struct Body {
    #[serde(rename = "type")]
    pub kind: String,
    pub title: String,
    pub status: u16,
    pub detail: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allowed: Option<String>,
    /// Every error of a spec, when there are several.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<rheolab::spec::SpecError>,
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

    pub fn internal(e: impl std::fmt::Display) -> Problem {
        Problem::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string())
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

impl From<sqlx::Error> for Problem {
    fn from(e: sqlx::Error) -> Problem {
        Problem::internal(e)
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.0.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_string(&self.0).unwrap_or_default();
        (status, [(header::CONTENT_TYPE, "application/problem+json")], body).into_response()
    }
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
