//! `GET /sweeps/{id}/flow-curve`: a sweep's steady-shear runs as a flow curve, the points
//! (γ̇, σ, η, steady or not) with the Newtonian, Bingham, Herschel–Bulkley and Carreau laws
//! fitted to the steady ones, and beside them the lab's oscillatory and pipe runs of the same
//! material (JSON, or CSV of the points with `?format=csv`).

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::csv;
use super::problem::{Problem, Query};
use super::results::{wants_csv, Format};
use super::shared::runs_of;
use super::state::AppState;
use super::store::{RunFilter, RunRow};
use crate::analysis::flow_curve::{self, Fits};
use crate::report::Report;
use crate::scene;
use crate::spec;
use crate::table::{ComplexViscosityPoint, FlowPoint, PipeYieldPoint, SameMaterial};

/// A sweep's flow curve.
#[derive(Serialize, utoipa::ToSchema)]
pub struct FlowCurve {
    /// The sweep.
    pub sweep_id: i64,
    /// One point per ended steady-shear run with a steady stress, by shear rate.
    pub points: Vec<FlowPoint>,
    /// The laws fitted to the steady points, and those that could not be.
    pub fits: Fits,
    /// The lab's other tests of the sweep's material; empty when its runs are of several
    /// materials (a sweep over a fluid parameter).
    pub same_material: SameMaterial,
}

/// Most runs of each other scene searched for the same material, newest first.
const SAME_MATERIAL_SEARCH: i64 = 2000;

/// Most runs of each other scene read (their reports loaded) beside a flow curve, newest
/// first: a plot or a table of more says nothing the newest 50 do not, and each costs a
/// report's read (about 0.4 ms: 60 ms at 153).
const SAME_MATERIAL_READ: usize = 50;

/// The completed oscillatory and pipe runs whose material ([`spec::material`]) is that of
/// every run of `runs`; nothing when `runs` hold none or several materials.
pub async fn same_material(state: &AppState, runs: &[RunRow]) -> Result<SameMaterial, Problem> {
    let materials: Vec<serde_json::Value> = runs.iter().map(|r| spec::material(&r.spec)).collect();
    let Some(material) = materials.first().filter(|m| materials.iter().all(|x| x == *m)) else {
        return Ok(SameMaterial::default());
    };
    let mut out = SameMaterial::default();
    for scene in ["oscillatory_shear", "pipe"] {
        let filter = RunFilter {
            scene: Some(scene.into()),
            state: Some("completed".into()),
            limit: SAME_MATERIAL_SEARCH,
            ..RunFilter::default()
        };
        let rows = state.store.runs(&filter).await?;
        for row in rows.into_iter().filter(|row| spec::material(&row.spec) == *material).take(SAME_MATERIAL_READ) {
            let Some(report) = state.store.run(row.id).await?.and_then(|r| r.report) else { continue };
            let Ok(report) = serde_json::from_value::<Report>(report) else { continue };
            match report.result {
                scene::Result::OscillatoryShear(r) => {
                    if let Some((m, corrected)) = r.table_moduli() {
                        out.cox_merz.push(ComplexViscosityPoint {
                            run_id: row.id,
                            angular_frequency: r.angular_frequency,
                            strain_amplitude: r.strain_amplitude,
                            eta_complex_abs: m.eta_complex_abs,
                            corrected,
                        });
                    }
                }
                scene::Result::Pipe(r) => {
                    if let Some(b) = r.bingham {
                        out.pipe_yield.push(PipeYieldPoint {
                            run_id: row.id,
                            wall_shear_stress: r.wall_shear_stress,
                            yield_stress: b.yield_stress,
                            yield_stress_se: b.yield_stress_se,
                        });
                    }
                }
                _ => {}
            }
        }
    }
    out.cox_merz.sort_by(|a, b| a.angular_frequency.total_cmp(&b.angular_frequency));
    out.pipe_yield.sort_by(|a, b| a.wall_shear_stress.total_cmp(&b.wall_shear_stress));
    Ok(out)
}

/// The flow-curve points of a sweep's runs: those whose report is a steady-shear result with
/// a stress, sorted by shear rate.
pub fn points(runs: &[RunRow]) -> Vec<FlowPoint> {
    let mut points: Vec<FlowPoint> = runs
        .iter()
        .filter_map(|run| {
            let report: Report = serde_json::from_value(run.report.clone()?).ok()?;
            let scene::Result::SteadyShear(r) = report.result else { return None };
            let stress = r.stress?;
            Some(FlowPoint {
                run_id: run.id,
                shear_rate: r.shear_rate,
                stress,
                viscosity: stress / r.shear_rate,
                normal_stress: r.normal_stress,
                steady: r.steady_state.reached,
                n1: r.bulk.as_ref().and_then(|b| b.n1),
                psi1: r.bulk.as_ref().and_then(|b| b.psi1),
            })
        })
        .collect();
    points.sort_by(|a, b| a.shear_rate.total_cmp(&b.shear_rate));
    points
}

/// The laws fitted to the steady points.
pub fn fits(points: &[FlowPoint]) -> Fits {
    let steady: Vec<(f64, f64)> = points.iter().filter(|p| p.steady).map(|p| (p.shear_rate, p.stress)).collect();
    flow_curve::fit(&steady)
}

/// A sweep's flow curve: its steady-shear points and the laws fitted to the steady ones
/// (each parameter with its standard error; a law that cannot be fitted is listed with why),
/// with the lab's oscillatory runs of the same material (|η*|(ω), for Cox–Merz) and its pipe
/// runs' Bingham yield stress.
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/flow-curve", tag = "results", params(("id" = i64, Path, description = "The sweep's id"), Format), responses(
    (status = 200, description = "The points and fits; the CSV holds the points, units in its header",
        content((FlowCurve = "application/json"), (String = "text/csv"))),
))]
pub async fn flow_curve(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<Format>,
    headers: HeaderMap,
) -> Result<Response, Problem> {
    let (sweep_id, runs) = runs_of(&state, &sweep).await?;
    let points = points(&runs);
    Ok(if wants_csv(&q, &headers) {
        let text = csv::flow_curve(&points).map_err(Problem::internal)?;
        ([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], text).into_response()
    } else {
        let fits = fits(&points);
        let same_material = same_material(&state, &runs).await?;
        Json(FlowCurve { sweep_id, points, fits, same_material }).into_response()
    })
}
