//! The typed result tables: `GET /runs/{id}/moduli`, `GET /sweeps/{id}/moduli` (JSON, or CSV
//! with `?format=csv` or `Accept: text/csv`), `GET /runs/{id}/profile`, `GET /runs/{id}/energy`.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::json;

use super::problem::{Problem, Query};
use super::store::Modulus;
use super::{csv, id, AppState};

#[derive(Deserialize)]
pub struct Format {
    format: Option<String>,
}

fn wants_csv(q: &Format, headers: &HeaderMap) -> bool {
    let accept = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok()).unwrap_or("");
    q.format.as_deref() == Some("csv") || accept.contains("text/csv")
}

fn table(rows: Vec<Modulus>, csv: bool) -> Result<Response, Problem> {
    Ok(if csv {
        let text = csv::moduli(&rows).map_err(Problem::internal)?;
        ([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], text).into_response()
    } else {
        Json(json!({"moduli": rows})).into_response()
    })
}

async fn known_run(state: &AppState, text: &str) -> Result<i64, Problem> {
    let run = id(text)?;
    state.store.run(run).await?.ok_or_else(|| Problem::not_found(&format!("run {text}")))?;
    Ok(run)
}

/// A run's rheometer-table row (empty until it ends, or for other scenes).
pub async fn run_moduli(
    State(state): State<AppState>,
    Path(run): Path<String>,
    Query(q): Query<Format>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let run = known_run(&state, &run).await?;
    table(state.store.moduli(Some(run), None).await?, wants_csv(&q, &headers))
}

/// A sweep's rheometer table, one row per ended oscillatory run.
pub async fn sweep_moduli(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<Format>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let sweep_id = id(&sweep)?;
    state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    table(state.store.moduli(None, Some(sweep_id)).await?, wants_csv(&q, &headers))
}

/// A pipe run's velocity profile {r (m), u, u_std (m/s), n}.
pub async fn profile(
    State(state): State<AppState>,
    Path(run): Path<String>,
) -> Result<Json<serde_json::Value>, Problem> {
    let run = known_run(&state, &run).await?;
    Ok(Json(json!({"profile": state.store.profile(run).await?})))
}

/// A collapse run's energy series {t (s), kinetic, gravitational, internal, elastic, total (J)}.
pub async fn energy(
    State(state): State<AppState>,
    Path(run): Path<String>,
) -> Result<Json<serde_json::Value>, Problem> {
    let run = known_run(&state, &run).await?;
    Ok(Json(json!({"energy": state.store.energy(run).await?})))
}
