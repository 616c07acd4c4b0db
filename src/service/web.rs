//! The dashboard (`web/`), embedded in the binary so that `rheolab serve` serves it from any
//! working directory, and the security headers of every answer: `nosniff`, no framing, and a
//! Content-Security-Policy that lets a page run only this server's scripts and the inline
//! scripts of the embedded pages (allowed by their SHA-256, computed here from the pages).
//!
//! The pages of `docs/` are embedded too (by `build.rs`) and served as Markdown under `/docs/`,
//! for the dashboard's page `/doc.html?page=NAME`, which renders one: the links of the paper
//! page's cells (rows of `docs/paper.md`) open there, anchors and all.

use axum::extract::Request;
use axum::http::{header, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use base64::Engine;
use sha2::{Digest, Sha256};

use super::problem::Problem;

/// The dashboard's files: (URL path, content type, contents).
const FILES: [(&str, &str, &str); 9] = [
    ("/index.html", "text/html; charset=utf-8", include_str!("../../web/index.html")),
    ("/run.html", "text/html; charset=utf-8", include_str!("../../web/run.html")),
    ("/sweep.html", "text/html; charset=utf-8", include_str!("../../web/sweep.html")),
    ("/new.html", "text/html; charset=utf-8", include_str!("../../web/new.html")),
    ("/paper.html", "text/html; charset=utf-8", include_str!("../../web/paper.html")),
    ("/calibrate.html", "text/html; charset=utf-8", include_str!("../../web/calibrate.html")),
    ("/doc.html", "text/html; charset=utf-8", include_str!("../../web/doc.html")),
    ("/app.js", "text/javascript; charset=utf-8", include_str!("../../web/app.js")),
    ("/app.css", "text/css; charset=utf-8", include_str!("../../web/app.css")),
];

/// The pages of `docs/`: (file name, Markdown), in name order.
mod docs {
    include!(concat!(env!("OUT_DIR"), "/docs.rs"));
}

/// The content type and contents of a dashboard file or of a page of `docs/` (its name after
/// the path `/docs/`).
fn lookup(path: &str) -> Option<(&'static str, &'static str)> {
    FILES.iter().find(|f| f.0 == path).map(|f| (f.1, f.2)).or_else(|| {
        let name = path.strip_prefix("/docs/")?;
        docs::DOCS.iter().find(|d| d.0 == name).map(|d| ("text/markdown; charset=utf-8", d.1))
    })
}

/// A dashboard file (`/` is `/index.html`) or a page of `docs/`, or a 404 problem.
pub async fn file(method: Method, request: Request) -> Response {
    let path = match request.uri().path() {
        "/" => "/index.html",
        other => other,
    };
    match lookup(path) {
        Some(_) if method != Method::GET && method != Method::HEAD => {
            Problem::new(StatusCode::METHOD_NOT_ALLOWED, "method-not-allowed", format!("{method} {path}: only GET"))
                .into_response()
        }
        Some((kind, body)) => ([(header::CONTENT_TYPE, kind)], body).into_response(),
        None => Problem::not_found("such resource").into_response(),
    }
}

/// The Content-Security-Policy of every answer.
fn content_security_policy() -> String {
    let hashes: Vec<String> = FILES
        .iter()
        .filter(|f| f.0.ends_with(".html"))
        .flat_map(|f| inline_scripts(f.2))
        .map(|script| format!("'sha256-{}'", base64::engine::general_purpose::STANDARD.encode(Sha256::digest(script))))
        .collect();
    // Inline styles stay allowed: the pages set widths of bars and positions of the hover
    // box, and the figures are SVG with style attributes; no script can enter through them.
    format!(
        "default-src 'none'; script-src 'self' {}; style-src 'self' 'unsafe-inline'; img-src 'self' data:; \
         connect-src 'self'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'",
        hashes.join(" ")
    )
}

/// The bodies of a page's inline `<script>` elements (those without a `src`).
fn inline_scripts(page: &str) -> Vec<&str> {
    page.split("<script>").skip(1).filter_map(|rest| rest.split_once("</script>").map(|(body, _)| body)).collect()
}

/// Adds the security headers to every answer.
pub async fn security_headers(request: Request, next: Next) -> Response {
    static POLICY: std::sync::OnceLock<HeaderValue> = std::sync::OnceLock::new();
    let policy = POLICY.get_or_init(|| HeaderValue::from_str(&content_security_policy()).expect("an ASCII policy"));
    let mut response = next.run(request).await;
    let headers = response.headers_mut();
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    headers.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    headers.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    headers.insert(header::CONTENT_SECURITY_POLICY, policy.clone());
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_page_of_docs_is_served_and_nothing_else() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
        let mut pages: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".md"))
            .collect();
        pages.sort();
        let served: Vec<&str> = docs::DOCS.iter().map(|d| d.0).collect();
        assert_eq!(served, pages);
        assert!(lookup("/docs/model.md")
            .is_some_and(|(kind, text)| kind.starts_with("text/markdown") && text.starts_with("# ")));
        for absent in ["/docs/../Cargo.toml", "/docs/", "/docs/model", "/docs/sub/model.md"] {
            assert!(lookup(absent).is_none(), "{absent}");
        }
    }

    #[test]
    fn every_inline_script_of_the_pages_is_allowed_by_its_hash() {
        let policy = content_security_policy();
        let pages = FILES.iter().filter(|f| f.0.ends_with(".html")).count();
        // Each page has one inline script today; a page added without one changes nothing.
        assert!(policy.matches("'sha256-").count() >= pages, "{policy}");
        assert_eq!(
            inline_scripts("<p><script>a()</script><script src=x></script><script>b()</script>"),
            ["a()", "b()"]
        );
        let script_src = policy.split(';').find(|d| d.trim_start().starts_with("script-src")).unwrap();
        assert!(!script_src.contains("unsafe"), "{script_src}");
    }
}
