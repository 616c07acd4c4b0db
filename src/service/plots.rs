//! The dashboard's figures as SVG (`image/svg+xml`), drawn on the server by `crate::plot`:
//! `GET /runs/{id}/plots` (their names), `GET /runs/{id}/plots/{name}`, and
//! `GET /sweeps/{id}/plots/{moduli | phase-map | convergence | flow-curve | laos}`.

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::problem::{Problem, Query};
use super::shared::{points_of, report_of, runs_of};
use super::state::AppState;
use super::sweeps::{map_points, MAP_AXES};
use super::{fits, flow_curve};
use crate::analysis::sweep;
use crate::plot::figures::{self, MapPoint, SweepRun};
use crate::plot::svg::Figure;

fn svg(figure: Figure) -> Response {
    ([(header::CONTENT_TYPE, "image/svg+xml")], figure.to_svg()).into_response()
}

/// The names of a run's figures.
#[derive(Serialize, utoipa::ToSchema)]
pub struct PlotNames {
    /// Each a `{name}` of `GET /runs/{id}/plots/{name}`.
    pub plots: Vec<String>,
}

/// The names of a run's figures (none until it has a report).
#[utoipa::path(get, path = "/api/v1/runs/{id}/plots", tag = "plots", params(("id" = i64, Path, description = "The run's id")),
    responses((status = 200, description = "The figures' names", body = PlotNames)))]
pub async fn run_names(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<PlotNames>, Problem> {
    let plots = report_of(&state, &run).await?.map(|r| figures::run_figure_names(&r)).unwrap_or_default();
    Ok(Json(PlotNames { plots }))
}

/// One figure of a run.
#[utoipa::path(get, path = "/api/v1/runs/{id}/plots/{name}", tag = "plots", params(("id" = i64, Path, description = "The run's id"),
    ("name" = String, Path, description = "A name from `GET /runs/{id}/plots`")),
    responses((status = 200, description = "The figure", content_type = "image/svg+xml", body = String)))]
pub async fn run_plot(
    State(state): State<AppState>,
    Path((run, name)): Path<(String, String)>,
) -> Result<Response, Problem> {
    let figure = report_of(&state, &run)
        .await?
        .and_then(|r| figures::run_figure(&r, &name))
        .ok_or_else(|| Problem::not_found(&format!("figure {name} of run {run}")))?;
    Ok(svg(figure))
}

/// The runs of a sweep as the sweep figures read them.
fn sweep_runs(runs: &[super::store::RunRow]) -> Vec<SweepRun<'_>> {
    runs.iter().map(|r| SweepRun { id: r.id, spec: &r.spec, report: r.report.as_ref() }).collect()
}

/// The options of a sweep's figure.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct PlotQuery {
    /// `moduli`: `gamma0` or `omega`; default the axis that varies.
    against: Option<String>,
    /// `phase-map`: a dotted spec path, one of pi1, pi2, ga, mu, or a `result.` field.
    x: Option<String>,
    /// `phase-map`: a dotted spec path, one of pi1, pi2, ga, mu, or a `result.` field.
    y: Option<String>,
    /// `phase-map`: `status` (the default), a result field (`regime`) or a dotted spec path.
    color: Option<String>,
    /// `moduli`: a model (as `GET /sweeps/{id}/fit`) fitted to the sweep and drawn over it.
    #[param(value_type = Option<String>, pattern = "^(maxwell(:[1-8])?|kelvin_voigt|zener|burgers|fractional_maxwell)$")]
    fit: Option<String>,
    /// `moduli`: the id of a dataset drawn over it.
    dataset: Option<String>,
}

/// A sweep's figure: `moduli` (`?against=gamma0|omega`, default the axis that varies; a
/// fitted model over it with `?fit=MODEL`, a measured dataset with `?dataset=ID`),
/// `phase-map` (`?x=&y=&color=`), `convergence`, `flow-curve` (σ and η against γ̇ with the fits),
/// `laos` (e3/e1 and v3/v1 against γ0).
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/plots/{name}", tag = "plots", params(("id" = i64, Path, description = "The sweep's id"),
    ("name" = String, Path, description = "`moduli`, `phase-map`, `convergence`, `flow-curve` or `laos`"), PlotQuery),
    responses((status = 200, description = "The figure", content_type = "image/svg+xml", body = String)))]
pub async fn sweep_plot(
    State(state): State<AppState>,
    Path((sweep, name)): Path<(String, String)>,
    Query(q): Query<PlotQuery>,
) -> Result<Response, Problem> {
    let (sweep_id, runs) = runs_of(&state, &sweep).await?;
    // A bad model name is refused whatever the figure, as the contract's pattern says.
    let model = q.fit.as_deref().map(fits::model).transpose()?;
    let figure = match name.as_str() {
        "moduli" => {
            let rows = state.store.moduli(None, Some(sweep_id)).await?;
            let by = q.against.unwrap_or_else(|| {
                let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.gamma0, r.omega)).collect();
                match sweep::axis(&points) {
                    Some(sweep::Axis::Frequency) => "omega",
                    _ => "gamma0",
                }
                .into()
            });
            if by != "gamma0" && by != "omega" {
                return Err(Problem::bad_query("against", &by, "gamma0 or omega"));
            }
            let fit = match model {
                Some(model) => Some(fits::of_sweep(&state, sweep_id, model).await?),
                None => None,
            };
            let dataset = match &q.dataset {
                Some(d) => Some(points_of(&state, d).await?),
                None => None,
            };
            let dataset = dataset.as_ref().map(|(_, name, _, points)| (name.as_str(), points.as_slice()));
            let lve_tolerance = state.store.sweep(sweep_id).await?.and_then(|s| s.3.lve_tolerance);
            figures::moduli(&rows, &by, figures::Overlay { fit: fit.as_ref(), dataset, lve_tolerance })
        }
        "phase-map" => {
            let x = q.x.ok_or_else(|| Problem::bad_query("x", "", MAP_AXES))?;
            let y = q.y.ok_or_else(|| Problem::bad_query("y", "", MAP_AXES))?;
            let color = q.color.unwrap_or_else(|| "status".into());
            let points: Vec<MapPoint> = map_points(&runs, &x, &y, &color)?
                .into_iter()
                .filter_map(|(run_id, x, y, colour)| Some(MapPoint { run_id, x: x.as_f64()?, y: y.as_f64()?, colour }))
                .collect();
            figures::phase_map(&points, &x, &y, &color)
        }
        "flow-curve" => {
            let points = flow_curve::points(&runs);
            let beside = flow_curve::same_material(&state, &runs).await?;
            figures::flow_curve(&points, &flow_curve::fits(&points), &beside)
        }
        "convergence" => figures::convergence(&sweep_runs(&runs)),
        "laos" => figures::laos(&sweep_runs(&runs)),
        other => {
            return Err(Problem::not_found(&format!(
                "sweep figure {other:?} (moduli, phase-map, convergence, flow-curve, laos)"
            )))
        }
    };
    Ok(svg(figure))
}
