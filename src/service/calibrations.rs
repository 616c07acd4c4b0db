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
use super::problem::{Problem, Query};
use super::shared::{page, points_of, queue, Page};
use super::state::{id, AppState};
use super::store::{CalibrationRow, ENDED};
use crate::calibrate::{moduli_of, Calibrated, Calibration, DEFAULT_BUDGET};
use crate::report::{Report, VERSION};
use crate::spec::Spec;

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
    /// `running`, `completed`, `cancelled` or `failed`.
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
        (_, "completed" | "cancelled" | "failed") => 1.0,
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

/// Starts a calibration of `base` against a dataset: 201 {id}, or 200 {id} of the same
/// calibration (dataset, base, budget, `soft`, code version) submitted before and still running.
/// The request is checked at once (the base, the dataset, the budget: a 422 names the field);
/// the search then runs as sweeps named after the calibration, which `GET /calibrations/{id}`
/// follows.
#[utoipa::path(post, path = "/api/v1/calibrations", tag = "calibrations",
    request_body(content = CalibrationRequest, content_type = "application/json"),
    responses(
        (status = 201, description = "Started", body = CalibrationCreated),
        (status = 200, description = "The same calibration, submitted before and still running", body = CalibrationCreated),
    ))]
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
    let budget = request.budget.unwrap_or(DEFAULT_BUDGET);
    let (dataset, calibration) =
        prepare(&state, &request.base, request.dataset, request.name.as_deref(), budget, request.soft).await?;
    let base_hash = Spec::from_value(request.base.clone())?.canonical_hash();
    let key = live_key(dataset, &base_hash, budget, request.soft);
    let (id, new) = state
        .store
        .insert_calibration(request.name.as_deref(), dataset, &request.base, budget as i64, request.soft, &key)
        .await?;
    if !new {
        return Ok((StatusCode::OK, Json(CalibrationCreated { id })));
    }
    tokio::spawn(drive(state, id, calibration));
    Ok((StatusCode::CREATED, Json(CalibrationCreated { id })))
}

/// The search of a calibration request: the dataset's id and the calibration, or a 422 naming
/// the field at fault (an unknown dataset among them).
async fn prepare(
    state: &AppState,
    base: &Value,
    dataset: i64,
    name: Option<&str>,
    budget: usize,
    soft: bool,
) -> Result<(i64, Calibration), Problem> {
    let (dataset, dataset_name, _, points) = points_of(state, &dataset.to_string()).await.map_err(|p| {
        if p.0.status == StatusCode::NOT_FOUND.as_u16() {
            Problem::invalid("dataset", dataset, "the id of a stored dataset (POST /datasets)")
        } else {
            p
        }
    })?;
    let label = name.map_or_else(|| format!("calibration to {dataset_name}"), str::to_owned);
    Ok((dataset, Calibration::new(base.clone(), &points, budget, soft, &label)?))
}

/// A calibration's identity while it runs: SHA-256 (hex) of the code version, the dataset,
/// the base spec's canonical hash, the budget and `soft` (not its name).
fn live_key(dataset: i64, base_hash: &str, budget: usize, soft: bool) -> String {
    crate::spec::sha256_hex(format!("{VERSION}\n{dataset}\n{base_hash}\n{budget}\n{soft}").as_bytes())
}

/// Takes up the calibrations a stopped server was driving (on SQLite, at a server's start),
/// from the beginning: the evaluations it had finished are served from the store by spec
/// hash, and the one in flight meets its own sweep, whose runs the restart put back in the
/// queue, so nothing is simulated again. One that can no longer be prepared (its dataset
/// gone) fails with the reason.
pub async fn resume(state: AppState) -> sqlx::Result<()> {
    for row in state.store.running_calibrations().await? {
        let budget = usize::try_from(row.budget).unwrap_or(DEFAULT_BUDGET);
        match prepare(&state, &row.base, row.dataset_id, row.name.as_deref(), budget, row.soft).await {
            Ok((_, calibration)) => {
                tracing::info!(calibration = row.id, "resuming a calibration a stopped server was driving");
                tokio::spawn(drive(state.clone(), row.id, calibration));
            }
            Err(p) => {
                let why = format!("could not be resumed after a restart: {}", p.0.detail);
                state
                    .store
                    .update_calibration(row.id, row.result.as_ref(), &row.sweeps, Some(("failed", Some(&why))))
                    .await?;
            }
        }
    }
    Ok(())
}

/// Why a calibration stopped before its search ended.
enum Stop {
    /// Its cancellation was asked, or an evaluation's runs were cancelled.
    Cancelled(String),
    /// An evaluation could not be queued or read.
    Failed(String),
}

/// Runs a calibration to its end: each evaluation queued as a sweep and waited for, the result
/// written after each; a failure or cancellation is stored with its reason.
async fn drive(state: AppState, id: i64, mut calibration: Calibration) {
    let mut sweeps = Vec::new();
    let end = loop {
        let Some(sweep) = calibration.ask() else { break Ok(()) };
        let moduli = match evaluate(&state, id, sweep, &mut sweeps, &calibration).await {
            Ok(moduli) => moduli,
            Err(e) => break Err(e),
        };
        calibration.tell(&moduli);
        if let Err(e) = state.store.update_calibration(id, stored_result(&calibration).as_ref(), &sweeps, None).await {
            tracing::warn!(calibration = id, "writing progress: {e}");
        }
    };
    let result = stored_result(&calibration);
    let (status, error) = match &end {
        Ok(()) => ("completed", None),
        Err(Stop::Cancelled(why)) => ("cancelled", Some(why.as_str())),
        Err(Stop::Failed(why)) => ("failed", Some(why.as_str())),
    };
    if let Err(e) = state.store.update_calibration(id, result.as_ref(), &sweeps, Some((status, error))).await {
        tracing::error!(calibration = id, "could not store the calibration's end: {e}");
    }
}

/// A calibration's result as stored: none before its first evaluation (the contract's null).
fn stored_result(calibration: &Calibration) -> Option<Value> {
    let so_far = calibration.result();
    if so_far.evaluations > 0 {
        serde_json::to_value(so_far).ok()
    } else {
        None
    }
}

/// Queues one evaluation's sweep (its id appended to `sweeps` and stored at once, so that the
/// calibration names the sweep it waits for) and waits for its runs: each point's moduli (G′,
/// G″) (Pa), `None` for a run that ended without them. A cancellation asked meanwhile cancels
/// the sweep, if this calibration queued it (not one it met, queued by another); a sweep with
/// a cancelled run stops the calibration, rather than feed the search a point that was not
/// measured.
async fn evaluate(
    state: &AppState,
    id: i64,
    sweep: Value,
    sweeps: &mut Vec<i64>,
    calibration: &Calibration,
) -> Result<Vec<Option<(f64, f64)>>, Stop> {
    let failed = |e: sqlx::Error| Stop::Failed(e.to_string());
    let (created, new) = queue(state, sweep, false).await.map_err(|p| Stop::Failed(p.0.detail))?;
    sweeps.push(created.id);
    state.store.update_calibration(id, stored_result(calibration).as_ref(), sweeps, None).await.map_err(failed)?;
    loop {
        if state.store.calibration_cancel_requested(id).await.map_err(failed)? {
            if new {
                state.store.cancel_sweep(created.id).await.map_err(failed)?;
            }
            return Err(Stop::Cancelled("cancelled by request".into()));
        }
        let counts = state.store.sweep_counts(created.id).await.map_err(failed)?;
        if counts.iter().all(|c| ENDED.contains(&c.state.as_str())) {
            if counts.iter().any(|c| c.state == "cancelled") {
                return Err(Stop::Cancelled(format!("runs of its evaluation sweep {} were cancelled", created.id)));
            }
            break;
        }
        tokio::time::sleep(POLL).await;
    }
    let runs = state.store.sweep_runs(created.id).await.map_err(failed)?;
    Ok(runs
        .iter()
        .map(|r| {
            let report: Option<Report> = r.report.clone().and_then(|v| serde_json::from_value(v).ok());
            report.as_ref().and_then(moduli_of)
        })
        .collect())
}

/// The answer to a calibration's cancellation.
#[derive(Serialize, utoipa::ToSchema)]
pub struct CalibrationCancel {
    pub id: i64,
    /// `running` until its driver sees the request (within a poll, 0.2 s), then `cancelled`.
    pub state: String,
}

/// Asks a running calibration to stop: its driver cancels the evaluation sweep it waits for
/// and ends it `cancelled`, keeping its result so far; 409 if it had ended.
#[utoipa::path(post, path = "/api/v1/calibrations/{id}/cancel", tag = "calibrations", params(("id" = i64, Path, description = "The calibration's id")),
    request_body(content = serde_json::Value, content_type = "application/json", description = "Any JSON, e.g. `{}`: it is not read, but a write must be JSON"),
    responses(
    (status = 200, description = "Cancel asked for", body = CalibrationCancel),
    (status = 409, description = "It had already ended", body = super::problem::Body, content_type = "application/problem+json"),
))]
pub async fn cancel(
    State(state): State<AppState>,
    Path(text): Path<String>,
) -> Result<Json<CalibrationCancel>, Problem> {
    let id = id(&text)?;
    match state.store.request_calibration_cancel(id).await? {
        None => Err(Problem::not_found(&format!("calibration {text}"))),
        Some(s) if s == "running" => Ok(Json(CalibrationCancel { id, state: s })),
        Some(s) => Err(Problem::new(
            StatusCode::CONFLICT,
            "calibration-ended",
            format!("calibration {id} already ended ({s}); there is nothing to cancel"),
        )),
    }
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
