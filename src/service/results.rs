//! The typed result tables: `GET /runs/{id}/moduli`, `GET /sweeps/{id}/moduli` (JSON, or CSV
//! with `?format=csv` or `Accept: text/csv`), `GET /runs/{id}/profile`, `GET /runs/{id}/energy`.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::csv;
use super::problem::{Problem, Query};
use super::shared::report_of;
use super::state::{id, AppState};
use super::store::Modulus;
use crate::scene::Fact;
use crate::table::{EnergySample, ProfileBin};

/// `?format=csv` answers a table as CSV (so does `Accept: text/csv`).
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Format {
    /// `json` (the default) or `csv`.
    #[param(value_type = Option<String>, pattern = "^(json|csv)$")]
    format: Option<String>,
}

/// The rheometer table as JSON.
#[derive(Serialize, utoipa::ToSchema)]
pub struct ModuliTable {
    pub moduli: Vec<Modulus>,
}

/// A pipe run's velocity profile as JSON.
#[derive(Serialize, utoipa::ToSchema)]
pub struct ProfileTable {
    pub profile: Vec<ProfileBin>,
}

/// A collapse run's energy series as JSON.
#[derive(Serialize, utoipa::ToSchema)]
pub struct EnergyTable {
    pub energy: Vec<EnergySample>,
}

pub(super) fn wants_csv(q: &Format, headers: &HeaderMap) -> bool {
    let accept = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok()).unwrap_or("");
    q.format.as_deref() == Some("csv") || accept.contains("text/csv")
}

fn table(rows: Vec<Modulus>, csv: bool) -> Result<Response, Problem> {
    Ok(if csv {
        let text = csv::moduli(&rows).map_err(Problem::internal)?;
        ([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], text).into_response()
    } else {
        Json(ModuliTable { moduli: rows }).into_response()
    })
}

async fn known_run(state: &AppState, text: &str) -> Result<i64, Problem> {
    let run = id(text)?;
    state.store.run(run).await?.ok_or_else(|| Problem::not_found(&format!("run {text}")))?;
    Ok(run)
}

/// A run's rheometer-table row (empty until it ends, or for other scenes).
#[utoipa::path(get, path = "/api/v1/runs/{id}/moduli", tag = "results", params(("id" = i64, Path, description = "The run's id"), Format), responses(
    (status = 200, description = "The rows; the CSV has the same columns, units in its header",
        content((ModuliTable = "application/json"), (String = "text/csv"))),
))]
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
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/moduli", tag = "results", params(("id" = i64, Path, description = "The sweep's id"), Format), responses(
    (status = 200, description = "The rows; the CSV has the same columns, units in its header",
        content((ModuliTable = "application/json"), (String = "text/csv"))),
))]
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

/// A run's summary: the numbers its scene reports, each with its unit.
#[derive(Serialize, utoipa::ToSchema)]
pub struct RunSummary {
    /// Each `{name, value, unit}` (value null where not finite) or `{name, text}`, in the
    /// scene's order; none until the run has a report.
    pub facts: Vec<Fact>,
}

/// A run's summary: its scene's numbers with their units, as `rheolab run` prints them and the
/// run page shows them.
#[utoipa::path(get, path = "/api/v1/runs/{id}/summary", tag = "results", params(("id" = i64, Path, description = "The run's id")),
    responses((status = 200, description = "The facts (none until the run has a report)", body = RunSummary)))]
pub async fn summary(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<RunSummary>, Problem> {
    let facts = report_of(&state, &run).await?.map(|r| r.result.readout().summary()).unwrap_or_default();
    Ok(Json(RunSummary { facts }))
}

/// A pipe run's velocity profile {r (m), u, u_std (m/s), n}.
#[utoipa::path(get, path = "/api/v1/runs/{id}/profile", tag = "results", params(("id" = i64, Path, description = "The run's id")),
    responses((status = 200, description = "The bins (none for other scenes)", body = ProfileTable)))]
pub async fn profile(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<ProfileTable>, Problem> {
    let run = known_run(&state, &run).await?;
    Ok(Json(ProfileTable { profile: state.store.profile(run).await? }))
}

/// A collapse run's energy series {t (s), kinetic, gravitational, internal, elastic, total (J)}.
#[utoipa::path(get, path = "/api/v1/runs/{id}/energy", tag = "results", params(("id" = i64, Path, description = "The run's id")),
    responses((status = 200, description = "The samples (none for other scenes)", body = EnergyTable)))]
pub async fn energy(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<EnergyTable>, Problem> {
    let run = known_run(&state, &run).await?;
    Ok(Json(EnergyTable { energy: state.store.energy(run).await? }))
}
