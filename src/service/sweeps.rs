//! `POST /sweeps` (a base spec and axes, expanded to queued runs), `GET /sweeps/{id}` and
//! `GET /sweeps/{id}/phase-map`.

use std::collections::BTreeMap;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::body::parse;
use super::experiments::{new_run, validate, Rerun};
use super::preflight::preflight;
use super::problem::{Problem, Query};
use super::runs::page;
use super::store::{NewRun, RunRow, SweepLabel, ENDED};
use super::{id, AppState};
use crate::report::VERSION;
use crate::spec::Spec;
use crate::sweep;

/// Total estimated particles of the sweep points pre-flighted within the request (building
/// takes about 1.5 µs a particle, so this is about 3 s); the workers pre-flight the rest when
/// they claim them, and a point over the limits then fails with the same message.
const PREFLIGHT_BUDGET: f64 = 2e6;

/// The answer to a submitted sweep.
#[derive(Serialize, utoipa::ToSchema)]
pub struct SweepCreated {
    /// The sweep.
    pub id: i64,
    /// Its runs, one per point, in the order of the expansion.
    pub runs: Vec<i64>,
    /// Points that took an earlier run's results.
    pub cached: usize,
    /// Points pre-flighted within the request.
    pub preflighted: usize,
}

/// Expands and queues a sweep: 201 {id, runs: [ids], cached, preflighted}. Every point is
/// validated; points within the pre-flight memory budget are pre-flighted in order until
/// [`PREFLIGHT_BUDGET`]; points whose spec already completed at this code version take that
/// run's results (unless `?rerun=true`).
#[utoipa::path(post, path = "/api/v1/sweeps", tag = "sweeps", params(Rerun),
    request_body(content = crate::sweep::RawSweep, content_type = "application/json"),
    responses(
        (status = 201, description = "Queued", body = SweepCreated),
        (status = 200, description = "The same sweep, submitted before and still queued or running", body = SweepCreated),
    ))]
pub async fn submit(
    State(state): State<AppState>,
    Query(q): Query<Rerun>,
    body: Bytes,
) -> Result<(StatusCode, Json<SweepCreated>), Problem> {
    let (created, new) = queue(&state, parse(&body)?, q.rerun).await?;
    Ok((if new { StatusCode::CREATED } else { StatusCode::OK }, Json(created)))
}

/// Expands, validates, pre-flights (within [`PREFLIGHT_BUDGET`]) and queues the sweep `value`,
/// as [`submit`] does: the calibrations' evaluations are queued through it too. Returns the
/// sweep and whether it is new: a sweep of the same points (and `rerun`) that is still queued
/// or running is returned instead of a second one ([`super::store::Store::insert_sweep`]).
pub(super) async fn queue(state: &AppState, value: Value, rerun: bool) -> Result<(SweepCreated, bool), Problem> {
    let axes = value.get("axes").cloned().unwrap_or(Value::Null);
    let points = sweep::expand(value.clone())?;
    // The base is stored as its normalised spec, so it must be one on its own.
    let base = value.get("base").cloned().unwrap_or(Value::Null);
    let base = Spec::from_value(base).map_err(|e| within("base", e.into()))?.to_value();
    let max = state.config.max_sweep;
    if points.len() > max {
        return Err(Problem::invalid("axes", points.len(), format!("a sweep may have at most {max} points")));
    }
    let at_point = |k: usize| move |p: Problem| within(&format!("point {k}:"), p);
    let specs = points
        .into_iter()
        .enumerate()
        .map(|(k, point)| validate(state, point.spec.to_value()).map_err(at_point(k)))
        .collect::<Result<Vec<_>, _>>()?;
    // Before any pre-flight: a refused sweep builds nothing.
    if let Some((k, j)) = repeated(specs.iter().map(Spec::canonical_hash)) {
        return Err(Problem::invalid(
            "axes",
            format!("points {k} and {j}"),
            "every point a different spec: an axis repeats a value (or two values normalise to one spec)",
        ));
    }
    let (mut runs, mut built, mut preflighted) = (Vec::with_capacity(specs.len()), 0.0, 0);
    for (k, spec) in specs.into_iter().enumerate() {
        let particles = spec.estimated_particles();
        let spec = if built + particles <= PREFLIGHT_BUDGET && state.config.preflight.fits(particles) {
            built += particles;
            preflighted += 1;
            preflight(state, spec).await.map_err(at_point(k))?.0
        } else {
            spec
        };
        runs.push(new_run(state, &spec, rerun).await?);
    }
    let cached = runs.iter().filter(|r| r.cached.is_some()).count();
    // `sweep::expand` has checked the name and the note.
    let text = |key: &str| value.get(key).and_then(Value::as_str).map(str::to_owned);
    let lve_tolerance = value.get("lve_tolerance").and_then(Value::as_f64);
    let label = SweepLabel { name: text("name"), note: text("note"), lve_tolerance };
    let live_key = (cached < runs.len()).then(|| live_key(&runs, rerun));
    let (sweep_id, ids, new) =
        state.store.insert_sweep(&base, &axes, &label, &runs, VERSION, live_key.as_deref()).await?;
    Ok((SweepCreated { id: sweep_id, runs: ids, cached, preflighted }, new))
}

/// The first two points with one spec hash (k < j) among `hashes`, if any.
fn repeated(hashes: impl Iterator<Item = String>) -> Option<(usize, usize)> {
    let mut seen = std::collections::HashMap::new();
    hashes.enumerate().find_map(|(j, h)| seen.insert(h, j).map(|k| (k, j)))
}

/// A sweep's identity while it may run: SHA-256 (hex) of the code version, `rerun` and its
/// points' spec hashes in order (what it computes, not its name or note).
fn live_key(runs: &[NewRun], rerun: bool) -> String {
    let hashes: Vec<&str> = runs.iter().map(|r| r.spec_hash.as_str()).collect();
    crate::spec::sha256_hex(format!("{VERSION}\n{rerun}\n{}\n", hashes.join("\n")).as_bytes())
}

/// A problem of a part of the sweep request: its field prefixed with `part` (`base`,
/// `point 3:`).
fn within(part: &str, mut p: Problem) -> Problem {
    let sep = if part.ends_with(':') { " " } else { "." };
    p.0.field = p.0.field.take().map(|f| format!("{part}{sep}{f}"));
    for e in &mut p.0.errors {
        e.field = format!("{part}{sep}{}", e.field);
    }
    p
}

/// A sweep's id and runs (with reports), or 404.
pub async fn runs_of(state: &AppState, text: &str) -> Result<(i64, Vec<RunRow>), Problem> {
    let sweep_id = id(text)?;
    if state.store.sweep(sweep_id).await?.is_none() {
        return Err(Problem::not_found(&format!("sweep {text}")));
    }
    Ok((sweep_id, state.store.sweep_runs(sweep_id).await?))
}

/// A sweep in a list.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Summary {
    /// The sweep.
    pub id: i64,
    /// When it was submitted (ms since the Unix epoch).
    pub created_ms: i64,
    /// Its name, as submitted; null without one.
    pub name: Option<String>,
    /// Its free-text note, as submitted; null without one.
    pub note: Option<String>,
    /// How far G′ may leave its plateau inside the linear region (–, a fraction) in its
    /// amplitude-sweep analysis (the moduli figure's linear limit): as submitted, else 0.05.
    pub lve_tolerance: f64,
    /// `queued`, `running`, or `completed` once every run ended.
    pub state: &'static str,
    /// How many runs it has.
    pub runs: i64,
    /// Its runs by state.
    pub counts: BTreeMap<String, i64>,
    /// Fraction done (0 to 1).
    pub progress: f64,
}

/// A sweep: its summary, base spec and axes.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Sweep {
    #[serde(flatten)]
    pub summary: Summary,
    /// The base spec, normalised.
    #[schema(value_type = super::openapi::StoredSpec)]
    pub base: Value,
    /// The axes as submitted.
    pub axes: Value,
}

/// A sweep's summary: its state, run count, counts by state and progress, from its (state,
/// count, summed progress) rows.
fn summary(id: i64, created_ms: i64, label: SweepLabel, counts: &[(String, i64, f64)]) -> Summary {
    let total: i64 = counts.iter().map(|c| c.1).sum();
    let ended: i64 = counts.iter().filter(|c| ENDED.contains(&c.0.as_str())).map(|c| c.1).sum();
    let done: f64 = counts.iter().map(|c| if ENDED.contains(&c.0.as_str()) { c.1 as f64 } else { c.2 }).sum();
    let running = counts.iter().any(|c| c.0 == "running");
    let sweep_state = if ended == total {
        "completed"
    } else if running || ended > 0 {
        "running"
    } else {
        "queued"
    };
    Summary {
        id,
        created_ms,
        name: label.name,
        note: label.note,
        lve_tolerance: label.lve_tolerance.unwrap_or(crate::analysis::sweep::LINEAR_TOLERANCE),
        state: sweep_state,
        runs: total,
        counts: counts.iter().map(|c| (c.0.clone(), c.1)).collect(),
        progress: if total == 0 { 1.0 } else { done / total as f64 },
    }
}

/// A sweep: its summary (see [`summary`]), base and axes.
#[utoipa::path(get, path = "/api/v1/sweeps/{id}", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id")),
    responses((status = 200, description = "The sweep", body = Sweep)))]
pub async fn show(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<Sweep>, Problem> {
    let sweep_id = id(&sweep)?;
    let (base, axes, created_ms, label) =
        state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    let summary = summary(sweep_id, created_ms, label, &state.store.sweep_counts(sweep_id).await?);
    Ok(Json(Sweep { summary, base, axes }))
}

/// A page of a list.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Page {
    /// Page length, 1 to 500; default 50.
    #[param(minimum = 1, maximum = 500)]
    pub(super) limit: Option<i64>,
    /// Items to skip, ≥ 0; default 0.
    #[param(minimum = 0)]
    pub(super) offset: Option<i64>,
}

/// The answer to a sweep's cancel.
#[derive(Serialize, utoipa::ToSchema)]
pub struct SweepCancel {
    /// The sweep.
    pub id: i64,
    /// How many of its runs were asked to cancel.
    pub cancel_requested: u64,
}

/// A page of sweeps, newest first.
#[derive(Serialize, utoipa::ToSchema)]
pub struct SweepPage {
    pub sweeps: Vec<Summary>,
    pub limit: i64,
    pub offset: i64,
}

/// Cancels every queued or running run of a sweep (see `POST /runs/{id}/cancel`): {id,
/// cancel_requested: how many runs were asked}; 409 if every run had ended.
#[utoipa::path(post, path = "/api/v1/sweeps/{id}/cancel", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id")),
    request_body(content = serde_json::Value, content_type = "application/json", description = "Any JSON, e.g. `{}`: it is not read, but a write must be JSON"),
    responses(
    (status = 200, description = "Cancel asked for", body = SweepCancel),
    (status = 409, description = "Every run already ended", body = super::problem::Body, content_type = "application/problem+json"),
))]
pub async fn cancel(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<SweepCancel>, Problem> {
    let sweep_id = id(&sweep)?;
    state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    let asked = state.store.cancel_sweep(sweep_id).await?;
    if asked == 0 {
        return Err(Problem::new(
            StatusCode::CONFLICT,
            "sweep-ended",
            format!("every run of sweep {sweep_id} already ended; there is nothing to cancel"),
        ));
    }
    Ok(Json(SweepCancel { id: sweep_id, cancel_requested: asked }))
}

/// The newest sweeps with their summaries, paginated (`limit` ≤ 500).
#[utoipa::path(get, path = "/api/v1/sweeps", tag = "sweeps", params(Page),
    responses((status = 200, description = "A page of sweeps", body = SweepPage)))]
pub async fn list(State(state): State<AppState>, Query(q): Query<Page>) -> Result<Json<SweepPage>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let sweeps = state
        .store
        .sweeps(limit, offset)
        .await?
        .into_iter()
        .map(|(id, created_ms, label, counts)| summary(id, created_ms, label, &counts))
        .collect();
    Ok(Json(SweepPage { sweeps, limit, offset }))
}

/// The axes and colour of a phase map.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct MapQuery {
    /// A dotted spec path (e.g. `fluid.eps_cs`), one of pi1, pi2, ga, mu, or a `result.` field.
    x: String,
    /// A dotted spec path, one of pi1, pi2, ga, mu, or a `result.` field.
    y: String,
    /// `status` (the default), a result field (`regime`) or a dotted spec path (`fluid.eps_cs`).
    color: Option<String>,
}

/// A sweep's phase map.
#[derive(Serialize, utoipa::ToSchema)]
pub struct PhaseMap {
    pub sweep_id: i64,
    pub x: String,
    pub y: String,
    pub color: String,
    pub points: Vec<MapPointBody>,
}

/// One run of a phase map: its x, y and colour (JSON values in the units of what they name;
/// null where the run has none) and state.
#[derive(Serialize, utoipa::ToSchema)]
pub struct MapPointBody {
    pub run_id: i64,
    pub x: Value,
    pub y: Value,
    pub color: Value,
    pub state: String,
}

/// The prefixes of a colour that names a spec path (`fluid.eps_cs`: Figure 29's series)
/// rather than a result field.
const SPEC_PARTS: [&str; 5] = ["fluid.", "lattice.", "geometry.", "drive.", "run."];

/// The dimensionless groups a map axis may name.
const GROUPS: [&str; 4] = ["pi1", "pi2", "ga", "mu"];

/// The value at a dotted path of JSON.
fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

/// What a map axis may name.
pub const MAP_AXES: &str =
    "a dotted spec path (e.g. fluid.eps_cs), one of pi1, pi2, ga, mu, or a result field (e.g. result.bingham.yield_stress)";

/// An axis value of a run: a group or a `result.` field from its report, or a dotted path of
/// its spec.
fn axis(run: &RunRow, path: &str) -> Value {
    let found = if GROUPS.contains(&path) {
        run.report.as_ref().and_then(|r| at(r, &format!("groups.{path}")))
    } else if path.starts_with("result.") {
        run.report.as_ref().and_then(|r| at(r, path))
    } else {
        at(&run.spec, path)
    };
    found.cloned().unwrap_or(Value::Null)
}

/// The points of a sweep's phase map: x and y are dotted spec paths (`fluid.eps_cs`), groups
/// (`pi1`, `pi2`, `ga`, `mu`) or result fields (`result.bingham.yield_stress`: the paper's
/// Figure 29 draws τ0 against π1); color is `status`, a result field (`regime`) or a dotted
/// spec path (`fluid.eps_cs`). Each is
/// (run, x, y, colour) as JSON values (null where a run has none).
pub fn map_points(runs: &[RunRow], x: &str, y: &str, color: &str) -> Result<Vec<(i64, Value, Value, Value)>, Problem> {
    for (name, path) in [("x", x), ("y", y)] {
        if path.is_empty() {
            return Err(Problem::bad_query(name, path, MAP_AXES));
        }
        // A result field may be absent from every run so far (none finished, or none with a
        // Bingham fit): it is known by its prefix, not by the reports.
        let known =
            GROUPS.contains(&path) || path.starts_with("result.") || runs.iter().any(|r| at(&r.spec, path).is_some());
        if !known && !runs.is_empty() {
            return Err(Problem::invalid(name, path, MAP_AXES));
        }
    }
    Ok(runs
        .iter()
        .map(|r| {
            let c = match color {
                "status" => Value::from(r.state.clone()),
                path if SPEC_PARTS.iter().any(|part| path.starts_with(part)) => axis(r, path),
                field => r
                    .report
                    .as_ref()
                    .and_then(|rep| at(rep, &format!("result.{field}")))
                    .cloned()
                    .unwrap_or(Value::Null),
            };
            (r.id, axis(r, x), axis(r, y), c)
        })
        .collect())
}

/// Points {run_id, x, y, color, state} of a sweep (see [`map_points`]; color defaults to
/// `status`).
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/phase-map", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id"), MapQuery),
    responses((status = 200, description = "The points", body = PhaseMap)))]
pub async fn phase_map(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<MapQuery>,
) -> Result<Json<PhaseMap>, Problem> {
    let (sweep_id, runs) = runs_of(&state, &sweep).await?;
    let color = q.color.unwrap_or_else(|| "status".into());
    let points = map_points(&runs, &q.x, &q.y, &color)?
        .into_iter()
        .zip(&runs)
        .map(|((run_id, x, y, color), r)| MapPointBody { run_id, x, y, color, state: r.state.clone() })
        .collect();
    Ok(Json(PhaseMap { sweep_id, x: q.x, y: q.y, color, points }))
}
