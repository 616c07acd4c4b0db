//! Inverse calibrations: `POST /calibrations` (a dataset and a base spec), driven by a task of
//! the server that took it, each evaluation an ordinary sweep (queued, cached by spec hash,
//! listed under the calibration's name); `GET /calibrations/{id}`, `GET /calibrations`.

use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::body::parse;
use super::datasets::points_of;
use super::problem::{Problem, Query};
use super::runs::page;
use super::store::{CalibrationRow, ENDED};
use super::sweeps::{queue, Page};
use super::{id, AppState};
use crate::calibrate::{moduli_of, Calibrated, Calibration, DEFAULT_BUDGET};
use crate::report::Report;

/// How often a driver looks whether its evaluation's sweep has ended.
const POLL: Duration = Duration::from_millis(200);

/// A calibration request.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRequest {
    /// A name for the lists (and its sweeps' names), up to 200 characters; optional.
    #[serde(default)]
    pub name: Option<String>,
    /// The measured dataset to match (`POST /datasets`).
    pub dataset: i64,
    /// The `oscillatory_shear` spec whose elastic modulus (`fluid.modulus`, or
    /// `fluid.eps_cs`) and viscosity are searched.
    #[schema(value_type = crate::spec::Spec)]
    pub base: Value,
    /// Most runs (simulations) to spend: evaluations × the dataset's points; default 60.
    #[serde(default)]
    pub budget: Option<usize>,
    /// Also calibrate ε_Soft/ε_CS (the base must give `fluid.eps_cs`); default false.
    #[serde(default)]
    pub soft: bool,
}

/// The answer to a submitted calibration.
#[derive(Serialize, utoipa::ToSchema)]
pub struct CalibrationCreated {
    pub id: i64,
}

/// A calibration: its request, state and result so far.
#[derive(Serialize, utoipa::ToSchema)]
pub struct CalibrationBody {
    pub id: i64,
    pub name: Option<String>,
    /// The dataset matched.
    pub dataset: i64,
    /// Most runs (simulations) it may spend, as submitted or the default.
    pub budget: i64,
    /// Whether ε_Soft/ε_CS is calibrated too.
    pub soft: bool,
    /// `running`, `completed` or `failed`.
    pub state: String,
    /// Runs asked for over the budget (0 to 1); 1 once ended.
    pub progress: f64,
    /// Why it failed.
    pub error: Option<String>,
    /// When it was submitted and when it ended (ms since the Unix epoch).
    pub created_ms: i64,
    pub finished_ms: Option<i64>,
    /// The sweeps of its evaluations, in order.
    pub sweeps: Vec<i64>,
    /// The moduli figure of the best evaluation's sweep with the dataset drawn over it (a
    /// path of this API); null before the first evaluation.
    pub figure: Option<String>,
    /// The base spec as submitted.
    #[schema(value_type = Object)]
    pub base: Value,
    /// The parameters, misfit and runs so far; null before the first evaluation.
    pub result: Option<Calibrated>,
}

/// A page of calibrations, newest first.
#[derive(Serialize, utoipa::ToSchema)]
pub struct CalibrationPage {
    pub calibrations: Vec<CalibrationBody>,
    pub limit: i64,
    pub offset: i64,
}

fn body(row: CalibrationRow) -> CalibrationBody {
    let result: Option<Calibrated> = row.result.and_then(|r| serde_json::from_value(r).ok());
    let progress = match (&result, row.state.as_str()) {
        (_, "completed" | "failed") => 1.0,
        (Some(r), _) => (r.runs as f64 / r.budget.max(1) as f64).min(1.0),
        (None, _) => 0.0,
    };
    let figure = result
        .as_ref()
        .and_then(|r| r.best_evaluation)
        .and_then(|b| row.sweeps.get(b))
        .map(|s| format!("/api/v1/sweeps/{s}/plots/moduli?dataset={}", row.dataset_id));
    CalibrationBody {
        id: row.id,
        name: row.name,
        dataset: row.dataset_id,
        budget: row.budget,
        soft: row.soft,
        state: row.state,
        progress,
        error: row.error,
        created_ms: row.created_ms,
        finished_ms: row.finished_ms,
        sweeps: row.sweeps,
        figure,
        base: row.base,
        result,
    }
}

/// Starts a calibration of `base` against a dataset: 201 {id}. The request is checked at once
/// (the base, the dataset, the budget: a 422 names the field); the search then runs as sweeps
/// named after the calibration, which `GET /calibrations/{id}` follows.
#[utoipa::path(post, path = "/api/v1/calibrations", tag = "calibrations",
    request_body(content = CalibrationRequest, content_type = "application/json"),
    responses((status = 201, description = "Started", body = CalibrationCreated)))]
pub async fn submit(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<(StatusCode, Json<CalibrationCreated>), Problem> {
    let request: CalibrationRequest = serde_json::from_value(parse(&body)?).map_err(|e| {
        Problem::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-calibration",
            format!("the body: {e}; allowed: {{name, dataset, base, budget, soft}}"),
        )
    })?;
    if let Some(name) = &request.name {
        if name.chars().count() > crate::sweep::MAX_NAME {
            return Err(Problem::invalid(
                "name",
                "(too long)",
                format!("at most {} characters", crate::sweep::MAX_NAME),
            ));
        }
    }
    let (dataset, dataset_name, _, points) = points_of(&state, &request.dataset.to_string()).await?;
    let budget = request.budget.unwrap_or(DEFAULT_BUDGET);
    let label = request.name.clone().unwrap_or_else(|| format!("calibration to {dataset_name}"));
    let calibration = Calibration::new(request.base.clone(), &points, budget, request.soft, &label)?;
    let id = state
        .store
        .insert_calibration(request.name.as_deref(), dataset, &request.base, budget as i64, request.soft)
        .await?;
    tokio::spawn(drive(state, id, calibration));
    Ok((StatusCode::CREATED, Json(CalibrationCreated { id })))
}

/// Runs a calibration to its end: each evaluation queued as a sweep and waited for, the result
/// written after each; a failure is stored with its reason.
async fn drive(state: AppState, id: i64, mut calibration: Calibration) {
    let mut sweeps = Vec::new();
    let end = loop {
        let Some(sweep) = calibration.ask() else { break Ok(()) };
        let moduli = match evaluate(&state, sweep).await {
            Ok((sweep_id, moduli)) => {
                sweeps.push(sweep_id);
                moduli
            }
            Err(e) => break Err(e),
        };
        calibration.tell(&moduli);
        let result = serde_json::to_value(calibration.result()).ok();
        if let Err(e) = state.store.update_calibration(id, result.as_ref(), &sweeps, None).await {
            tracing::warn!(calibration = id, "writing progress: {e}");
        }
    };
    let result = serde_json::to_value(calibration.result()).ok();
    let (status, error) = match &end {
        Ok(()) => ("completed", None),
        Err(e) => ("failed", Some(e.as_str())),
    };
    if let Err(e) = state.store.update_calibration(id, result.as_ref(), &sweeps, Some((status, error))).await {
        tracing::error!(calibration = id, "could not store the calibration's end: {e}");
    }
}

/// Queues one evaluation's sweep and waits for its runs: the sweep's id and each point's
/// moduli (G′, G″) (Pa), `None` for a run that ended without them.
async fn evaluate(state: &AppState, sweep: Value) -> Result<(i64, Vec<Option<(f64, f64)>>), String> {
    let created = queue(state, sweep, false).await.map_err(|p| p.0.detail)?;
    loop {
        let counts = state.store.sweep_counts(created.id).await.map_err(|e| e.to_string())?;
        if counts.iter().all(|c| ENDED.contains(&c.0.as_str())) {
            break;
        }
        tokio::time::sleep(POLL).await;
    }
    let runs = state.store.sweep_runs(created.id).await.map_err(|e| e.to_string())?;
    let moduli = runs
        .iter()
        .map(|r| {
            let report: Option<Report> = r.report.clone().and_then(|v| serde_json::from_value(v).ok());
            report.as_ref().and_then(moduli_of)
        })
        .collect();
    Ok((created.id, moduli))
}

/// A calibration: its state, progress, sweeps, figure and result so far.
#[utoipa::path(get, path = "/api/v1/calibrations/{id}", tag = "calibrations", params(("id" = i64, Path, description = "The calibration's id")),
    responses((status = 200, description = "The calibration", body = CalibrationBody)))]
pub async fn show(State(state): State<AppState>, Path(text): Path<String>) -> Result<Json<CalibrationBody>, Problem> {
    let row =
        state.store.calibration(id(&text)?).await?.ok_or_else(|| Problem::not_found(&format!("calibration {text}")))?;
    Ok(Json(body(row)))
}

/// The calibrations, newest first, paginated (`limit` ≤ 500).
#[utoipa::path(get, path = "/api/v1/calibrations", tag = "calibrations", params(Page),
    responses((status = 200, description = "A page of calibrations", body = CalibrationPage)))]
pub async fn list(State(state): State<AppState>, Query(q): Query<Page>) -> Result<Json<CalibrationPage>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let calibrations = state.store.calibrations(limit, offset).await?.into_iter().map(body).collect();
    Ok(Json(CalibrationPage { calibrations, limit, offset }))
}
