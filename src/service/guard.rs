//! Who may talk to the service, checked before any handler runs:
//!
//! - bound to loopback, every request's `Host` must name the bound address (`127.0.0.1:PORT`,
//!   `localhost:PORT`) or a configured name, so that a page whose DNS name was rebound to
//!   127.0.0.1 cannot read or write the lab (DNS rebinding);
//! - with a token configured, every write (each POST handler) needs
//!   `Authorization: Bearer <token>` (the scheme matched case-insensitively, RFC 7235);
//! - a write without the token must come from the service's own pages: an `Origin` header,
//!   when there is one, must be this very host, and `Sec-Fetch-Site: cross-site` is refused,
//!   so that a page on another site cannot post to a lab server its user has open;
//! - every write must be `Content-Type: application/json` (415 otherwise), which no HTML form
//!   can send and which makes a browser ask before a cross-origin fetch; the dataset import
//!   also takes `text/csv`, which is just as safe: no HTML form can send it either, and it is
//!   not one of the CORS-safelisted types, so a cross-origin fetch of it is asked first too.
//!   The body limit is the same 1 MiB for both.

use std::net::SocketAddr;

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::problem::Problem;
use super::state::AppState;

/// Checks every request's `Host` (the first rule above; [`writes`] checks the others); the
/// answer of a refused request is a problem.
pub async fn guard(State(state): State<AppState>, request: Request, next: Next) -> Result<Response, Problem> {
    let headers = request.headers();
    let host = headers.get(header::HOST).and_then(|v| v.to_str().ok()).unwrap_or("");
    if state.local.ip().is_loopback() && !host_allowed(host, state.local, &state.config.allowed_hosts) {
        return Err(Problem::new(
            StatusCode::FORBIDDEN,
            "host-not-allowed",
            format!(
                "Host {host:?} is not this server: bound to {}, it answers only to that address, localhost:{} \
                 or a name given with --allow-host",
                state.local,
                state.local.port()
            ),
        ));
    }
    Ok(next.run(request).await)
}

/// Checks a write against the token, origin and content-type rules. It wraps each writing
/// handler, so a method a route lacks gets the router's 405 and an unknown path its 404,
/// whatever their headers.
pub async fn writes(State(state): State<AppState>, request: Request, next: Next) -> Result<Response, Problem> {
    let headers = request.headers();
    let host = headers.get(header::HOST).and_then(|v| v.to_str().ok()).unwrap_or("");
    if let Err(problem) = check_write(headers, host, state.config.token.as_deref(), JSON) {
        return Ok(refused(problem));
    }
    Ok(next.run(request).await)
}

/// [`writes`] for a write that may also be a CSV file (`text/csv`): the dataset import.
pub async fn csv_writes(State(state): State<AppState>, request: Request, next: Next) -> Result<Response, Problem> {
    let headers = request.headers();
    let host = headers.get(header::HOST).and_then(|v| v.to_str().ok()).unwrap_or("");
    if let Err(problem) = check_write(headers, host, state.config.token.as_deref(), JSON_OR_CSV) {
        return Ok(refused(problem));
    }
    Ok(next.run(request).await)
}

/// A refused write's answer. Its body is never read, so the server closes the connection
/// after answering; `Connection: close` says so, where a client would otherwise send its next
/// request on a connection already going away and lose it.
fn refused(problem: Problem) -> Response {
    let mut response = problem.into_response();
    response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
    response
}

/// The media types of a write.
const JSON: &[&str] = &["application/json"];
/// The media types of a write that may be a CSV file.
const JSON_OR_CSV: &[&str] = &["application/json", "text/csv"];

/// Whether `host` (a `Host` header) names the loopback address `local` is bound to.
fn host_allowed(host: &str, local: SocketAddr, allowed: &[String]) -> bool {
    let host = host.to_ascii_lowercase();
    let port = local.port();
    let own = [local.to_string(), format!("localhost:{port}")];
    let named = allowed.iter().any(|name| {
        let name = name.to_ascii_lowercase();
        host == name || host == format!("{name}:{port}")
    });
    own.contains(&host) || named
}

/// The token, origin and content-type rules of a write whose media type is one of `media`.
fn check_write(headers: &HeaderMap, host: &str, token: Option<&str>, media: &[&str]) -> Result<(), Problem> {
    let bearer = headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(bearer_token);
    let authorised = match token {
        Some(token) if !bearer.is_some_and(|given| same_secret(given, token)) => {
            return Err(Problem::new(
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "a write needs Authorization: Bearer <token> (the server's --token)",
            ));
        }
        Some(_) => true,
        None => false,
    };
    if !authorised {
        if let Some(origin) = headers.get(header::ORIGIN) {
            let origin = origin.to_str().unwrap_or("");
            let origin_host = origin.strip_prefix("http://").or_else(|| origin.strip_prefix("https://"));
            if !origin_host.is_some_and(|o| o.eq_ignore_ascii_case(host)) {
                return Err(cross_site(&format!("Origin {origin:?} is not this server ({host})")));
            }
        }
        let fetch_site = headers.get("sec-fetch-site").and_then(|v| v.to_str().ok()).unwrap_or("");
        if fetch_site.eq_ignore_ascii_case("cross-site") {
            return Err(cross_site("Sec-Fetch-Site: cross-site"));
        }
    }
    let kind = headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
    let given = kind.split(';').next().unwrap_or("").trim();
    if !media.iter().any(|m| given.eq_ignore_ascii_case(m)) {
        let allowed = media.join(" or ");
        let mut p = Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            format!("this write needs Content-Type: {allowed}, not {kind:?}"),
        );
        p.0.field = Some("Content-Type".into());
        p.0.value = Some(kind.into());
        p.0.allowed = Some(allowed);
        return Err(p);
    }
    Ok(())
}

fn cross_site(why: &str) -> Problem {
    Problem::new(
        StatusCode::FORBIDDEN,
        "cross-site",
        format!("{why}: a write from another site needs the server's token (Authorization: Bearer <token>)"),
    )
}

/// The token of an `Authorization: Bearer <token>` value; the scheme is case-insensitive.
fn bearer_token(value: &str) -> Option<&str> {
    let (scheme, token) = value.trim().split_once(' ')?;
    scheme.eq_ignore_ascii_case("bearer").then(|| token.trim())
}

/// Whether two secrets are equal, in a time that does not depend on where they differ.
fn same_secret(given: &str, token: &str) -> bool {
    given.len() == token.len() && given.bytes().zip(token.bytes()).fold(0u8, |acc, (a, b)| acc | (a ^ b)) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(pairs: &[(&'static str, &'static str)]) -> HeaderMap {
        pairs.iter().map(|(k, v)| (header::HeaderName::from_static(k), v.parse().unwrap())).collect()
    }

    #[test]
    fn bearer_scheme_is_case_insensitive_and_the_token_exact() {
        assert_eq!(bearer_token("Bearer s3cret"), Some("s3cret"));
        assert_eq!(bearer_token("bearer s3cret"), Some("s3cret"));
        assert_eq!(bearer_token("BEARER  s3cret "), Some("s3cret"));
        assert_eq!(bearer_token("Basic s3cret"), None);
        assert!(same_secret("s3cret", "s3cret"));
        assert!(!same_secret("s3cre", "s3cret") && !same_secret("s3creT", "s3cret"));
    }

    #[test]
    fn loopback_answers_to_its_own_address_localhost_and_named_hosts_only() {
        let local: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let named = ["lab.example".to_string()];
        for host in ["127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "lab.example", "lab.example:8080"] {
            assert!(host_allowed(host, local, &named), "{host}");
        }
        for host in ["evil.example:8080", "127.0.0.1:9090", "localhost", "", "lab.example:1"] {
            assert!(!host_allowed(host, local, &named), "{host}");
        }
    }

    #[test]
    fn writes_need_json_and_the_same_origin_unless_they_carry_the_token() {
        let json = ("content-type", "application/json");
        let host = "127.0.0.1:8080";
        assert!(check_write(&headers(&[json]), host, None, JSON).is_ok());
        assert!(check_write(&headers(&[json, ("origin", "http://127.0.0.1:8080")]), host, None, JSON).is_ok());
        let status = |h: &[(&'static str, &'static str)], token| {
            check_write(&headers(h), host, token, JSON).unwrap_err().0.status
        };
        assert_eq!(status(&[("content-type", "text/plain")], None), 415);
        assert_eq!(status(&[], None), 415);
        assert_eq!(status(&[json, ("origin", "http://evil.example")], None), 403);
        assert_eq!(status(&[json, ("origin", "null")], None), 403);
        assert_eq!(status(&[("content-type", "text/plain"), ("origin", "http://evil.example")], None), 403);
        assert_eq!(status(&[json, ("sec-fetch-site", "cross-site")], None), 403);
        // The token lets a write through from anywhere, but it still has to be JSON.
        let token = Some("s3cret");
        assert_eq!(status(&[json], token), 401);
        assert_eq!(status(&[json, ("authorization", "Bearer wrong")], token), 401);
        let cross = [json, ("authorization", "bearer s3cret"), ("origin", "http://evil.example")];
        assert!(check_write(&headers(&cross), host, token, JSON).is_ok());
        assert_eq!(status(&[("authorization", "Bearer s3cret"), ("content-type", "text/plain")], token), 415);
        // CSV only where it is allowed, and still under the origin rules.
        let csv = ("content-type", "text/csv; charset=utf-8");
        assert_eq!(status(&[csv], None), 415);
        assert!(check_write(&headers(&[csv]), host, None, JSON_OR_CSV).is_ok());
        let cross_csv = headers(&[csv, ("origin", "http://evil.example")]);
        assert_eq!(check_write(&cross_csv, host, None, JSON_OR_CSV).unwrap_err().0.status, 403);
    }
}
