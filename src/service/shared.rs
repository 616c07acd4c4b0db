//! What the handlers share: the page of a list ([`Page`], [`page`]), the queueing of a sweep
//! ([`queue`], for `POST /sweeps` and the calibrations' evaluations alike), and the look-ups of a
//! sweep's runs, a run's report and a dataset's points by their path id.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::experiments::{new_run, validate};
use super::preflight::preflight;
use super::problem::Problem;
use super::state::{id, AppState};
use super::store::{NewRun, RunRow, SweepLabel};
use crate::analysis::measured::Measured;
use crate::report::{Report, VERSION};
use crate::spec::Spec;
use crate::sweep;

/// Longest page of a list.
const MAX_LIMIT: i64 = 500;

/// The `limit` (1 to [`MAX_LIMIT`], default 50) and `offset` (≥ 0, default 0) of a list page.
pub fn page(limit: Option<i64>, offset: Option<i64>) -> Result<(i64, i64), Problem> {
    let limit = limit.unwrap_or(50);
    if !(1..=MAX_LIMIT).contains(&limit) {
        return Err(Problem::bad_query("limit", &limit.to_string(), &format!("an integer from 1 to {MAX_LIMIT}")));
    }
    let offset = offset.unwrap_or(0);
    if offset < 0 {
        return Err(Problem::bad_query("offset", &offset.to_string(), "an integer ≥ 0"));
    }
    Ok((limit, offset))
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

/// Total estimated particles of the sweep points pre-flighted within the request (building
/// takes about 1.5 µs a particle, so this is about 3 s); the workers pre-flight the rest when
/// they claim them, and a point over the limits then fails with the same message.
pub(super) const PREFLIGHT_BUDGET: f64 = 2e6;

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

/// Expands, validates, pre-flights (within [`PREFLIGHT_BUDGET`]) and queues the sweep `value`,
/// as [`submit`] does: the calibrations' evaluations are queued through it too. Returns the
/// sweep and whether it is new: a sweep of the same points (and `rerun`) that is still queued
/// or running is returned instead of a second one ([`super::store::Store::insert_sweep`]).
pub async fn queue(state: &AppState, value: Value, rerun: bool) -> Result<(SweepCreated, bool), Problem> {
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

/// A dataset's points, or 404.
pub async fn points_of(state: &AppState, text: &str) -> Result<(i64, String, i64, Vec<Measured>), Problem> {
    let dataset = id(text)?;
    let (name, created_ms, points) =
        state.store.dataset(dataset).await?.ok_or_else(|| Problem::not_found(&format!("dataset {text}")))?;
    Ok((dataset, name, created_ms, points))
}

/// A run's report, `None` until it has one (or for a report stored by a version whose result
/// this one does not read); 404 for a run that does not exist.
pub async fn report_of(state: &AppState, text: &str) -> Result<Option<Report>, Problem> {
    let run = state.store.run(id(text)?).await?.ok_or_else(|| Problem::not_found(&format!("run {text}")))?;
    Ok(run.report.and_then(|r| serde_json::from_value(r).ok()))
}
