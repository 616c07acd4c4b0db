//! The figures of a run (by scene, from its report) and of a sweep (from its runs), as the
//! dashboard and `rheolab plot` show them.

use serde_json::Value;

use super::svg::{number, Axis, Figure, Mark, Point, Series, Style};
use crate::analysis::fit::Fit;
use crate::analysis::flow_curve::Fits;
use crate::analysis::laos;
use crate::analysis::measured::Measured;
use crate::analysis::sweep;
use crate::report::Report;
use crate::table::{FlowPoint, Modulus, SameMaterial};

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

/// The names of a run's figures, by its scene.
pub fn run_figure_names(report: &Report) -> Vec<String> {
    report.result.readout().figure_names()
}

/// One figure of a run by name (see [`run_figure_names`]), or `None` for a name the run has
/// not; drawn knowing the run's error against its exact solution, if it has one.
pub fn run_figure(report: &Report, name: &str) -> Option<Figure> {
    report.result.readout().figure_knowing(name, report.reference.as_ref())
}

/// One run of a sweep as the sweep figures need it.
pub struct SweepRun<'a> {
    pub id: i64,
    pub spec: &'a Value,
    pub report: Option<&'a Value>,
}

/// What a moduli figure draws over a sweep's own points.
#[derive(Clone, Copy, Default)]
pub struct Overlay<'a> {
    /// A model fitted to the moduli, drawn as its G′(ω) and G″(ω) curves (against ω only).
    pub fit: Option<&'a Fit>,
    /// A measured dataset, its name and points, drawn as markers (a point lacking the
    /// figure's abscissa is left out).
    pub dataset: Option<(&'a str, &'a [Measured])>,
    /// How far G′ may leave its plateau inside the linear region (–, a fraction), for the
    /// linear-limit mark of an amplitude sweep; `None`: [`sweep::LINEAR_TOLERANCE`].
    pub lve_tolerance: Option<f64>,
}

/// Points on each fitted curve.
const CURVE_POINTS: usize = 60;

/// G′ and G″ of rheometer-table rows against γ0 (`against = "gamma0"`) or ω (`"omega"`) on
/// log-log axes, one pair of series per value of the other variable (a γ0 × ω sweep draws one
/// amplitude sweep per ω, as the paper's figures do), with the end of the linear region and the
/// crossover of each marked (from the clean rows only), and the `overlay`; points link to their
/// runs.
pub fn moduli(rows: &[Modulus], against: &str, overlay: Overlay<'_>) -> Figure {
    let by_omega = against == "omega";
    let x_of = |r: &Modulus| if by_omega { r.omega } else { r.gamma0 };
    let other_of = |r: &Modulus| if by_omega { r.gamma0 } else { r.omega };
    let mut sorted: Vec<&Modulus> = rows.iter().filter(|r| r.g_storage.is_some() && r.g_loss.is_some()).collect();
    sorted.sort_by(|a, b| other_of(a).total_cmp(&other_of(b)).then(x_of(a).total_cmp(&x_of(b))));
    let x_axis =
        if by_omega { Axis::log("angular frequency ω (rad/s)") } else { Axis::log("strain amplitude γ0 (–)") };
    let title = if by_omega { "Frequency sweep" } else { "Amplitude sweep" };
    let mut f = Figure::new("moduli", title, x_axis, Axis::log("G′, G″ (Pa)"));
    f.empty_note = "no moduli yet".into();
    let groups: Vec<&[&Modulus]> = sorted.chunk_by(|a, b| same_value(other_of(a), other_of(b))).collect();
    for group in &groups {
        // One group (a plain amplitude or frequency sweep) keeps the plain series names.
        let suffix = match groups.len() {
            1 => String::new(),
            _ if by_omega => format!(", γ0 = {}", number(group[0].gamma0)),
            _ => format!(", ω = {} rad/s", number(group[0].omega)),
        };
        // A run's stress `name` (Pa) at its γ0 or ω.
        let point = |r: &Modulus, name: &str, stress: f64| {
            let label = format!(
                "run {}: γ0 = {}, ω = {} rad/s, {name} = {} Pa",
                r.run_id,
                number(r.gamma0),
                number(r.omega),
                number(stress)
            );
            Point::of_run(r.run_id, x_of(r), stress, label)
        };
        for (name, pick) in [("G′ storage", 0), ("G″ loss", 1)] {
            let points = group
                .iter()
                .map(|r| point(r, name, if pick == 0 { r.g_storage } else { r.g_loss }.unwrap_or(f64::NAN)))
                .collect();
            f.series.push(Series::new(&format!("{name}{suffix}"), Style::LineAndMarkers, points));
        }
        // A bulk (Lees–Edwards) run's mean N1, a stress on the same axis (∝ γ0² at small
        // strain); a log axis shows the positive ones.
        let n1: Vec<Point> =
            group.iter().filter_map(|r| r.n1.filter(|&n| n > 0.0).map(|n| point(r, "N1", n))).collect();
        if !n1.is_empty() {
            f.y = Axis::log("G′, G″, N1 (Pa)");
            f.series.push(Series::new(&format!("N1 (mean){suffix}"), Style::Markers, n1));
        }
        let clean: Vec<&&Modulus> = group.iter().filter(|r| r.clean).collect();
        let x: Vec<f64> = clean.iter().map(|r| x_of(r)).collect();
        let g1: Vec<f64> = clean.iter().filter_map(|r| r.g_storage).collect();
        let g2: Vec<f64> = clean.iter().filter_map(|r| r.g_loss).collect();
        if !by_omega && x.len() >= 3 {
            if let Some(limit) = sweep::linear_limit(&x, &g1, overlay.lve_tolerance.unwrap_or(sweep::LINEAR_TOLERANCE))
            {
                f.marks.push(Mark::X(limit, format!("linear limit γ0 = {}{suffix}", number(limit))));
            }
        }
        if let Some((xc, gc)) = sweep::crossover(&x, &g1, &g2) {
            f.marks.push(Mark::X(xc, format!("crossover G′ = G″ = {} Pa{suffix}", number(gc))));
        }
    }
    if let Some((name, points)) = overlay.dataset {
        let x_of = |p: &Measured| if by_omega { p.omega } else { p.gamma0 };
        for (label, pick) in [("G′", 0), ("G″", 1)] {
            let xy = points.iter().filter_map(|p| Some((x_of(p)?, if pick == 0 { p.g_storage } else { p.g_loss })));
            f.series.push(Series::xy(&format!("{name} {label} (measured)"), Style::Markers, xy));
        }
    }
    if let (Some(fit), true) = (overlay.fit, by_omega) {
        let omegas = sorted
            .iter()
            .map(|r| r.omega)
            .chain(overlay.dataset.into_iter().flat_map(|(_, points)| points.iter().filter_map(|p| p.omega)));
        let (lo, hi) = omegas.filter(|w| *w > 0.0).fold((f64::INFINITY, 0.0f64), |(lo, hi), w| (lo.min(w), hi.max(w)));
        if lo <= hi {
            let (model, values) = (fit.model(), fit.values());
            let grid: Vec<f64> =
                (0..CURVE_POINTS).map(|k| lo * (hi / lo).powf(k as f64 / (CURVE_POINTS - 1) as f64)).collect();
            for (label, pick) in [("G′", 0), ("G″", 1)] {
                let xy = grid.iter().map(|&w| {
                    let (g1, g2) = model.moduli(&values, w);
                    (w, if pick == 0 { g1 } else { g2 })
                });
                f.series.push(Series::xy(&format!("{} fit {label}", fit.model), Style::Dashed, xy));
            }
        }
    }
    f
}

/// Whether two values of a sweep axis are the same point (to round-off of their decimal form).
fn same_value(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// A point of a phase map: its run, its two coordinates and its colour (a category or a
/// number).
pub struct MapPoint {
    pub run_id: i64,
    pub x: f64,
    pub y: f64,
    pub colour: Value,
}

/// Points on two fields (log axes when every value is positive), coloured by category (one
/// series each) or by a number (a colour bar); points link to their runs.
pub fn phase_map(points: &[MapPoint], x: &str, y: &str, colour: &str) -> Figure {
    let positive = |f: fn(&MapPoint) -> f64| !points.is_empty() && points.iter().all(|p| f(p) > 0.0);
    let axis = |name: &str, log: bool| {
        let label = field_label(name);
        if log {
            Axis::log(&label)
        } else {
            Axis::linear(&label)
        }
    };
    let mut f = Figure::new(
        "phase-map",
        &format!("Phase map coloured by {colour}"),
        axis(x, positive(|p| p.x)),
        axis(y, positive(|p| p.y)),
    );
    f.empty_note = "no points yet".into();
    let point = |p: &MapPoint, value: Option<f64>| {
        let label =
            format!("run {}: {x} = {}, {y} = {}, {colour} = {}", p.run_id, number(p.x), number(p.y), text(&p.colour));
        let mut point = Point { value, ..Point::of_run(p.run_id, p.x, p.y, label) };
        point.data.push(("colour".into(), text(&p.colour)));
        point
    };
    if points.iter().any(|p| p.colour.is_number()) {
        let all = points.iter().map(|p| point(p, p.colour.as_f64())).collect();
        f.series.push(Series::new(&format!("runs ({colour})"), Style::Markers, all));
        f.colour_bar = Some(colour.into());
    } else {
        let mut categories: Vec<String> = points.iter().map(|p| text(&p.colour)).collect();
        categories.sort();
        categories.dedup();
        for c in categories {
            let members = points.iter().filter(|p| text(&p.colour) == c).map(|p| point(p, None)).collect();
            f.series.push(Series::new(&c, Style::Markers, members));
        }
    }
    f
}

/// Error against the exact answer over wall time (log-log), one point per run that has both.
pub fn convergence(runs: &[SweepRun<'_>]) -> Figure {
    let mut f = Figure::new(
        "convergence",
        "Error against run time",
        Axis::log("wall time (s)"),
        Axis::log("relative error against the exact answer (–)"),
    );
    f.empty_note = "no run with an exact reference".into();
    let points = runs
        .iter()
        .filter_map(|r| {
            let report = r.report?;
            let (time, error) = (num(report, "wall_time_s")?, num(&report["reference"], "error")?);
            let dl = num(&r.spec["lattice"], "dl").unwrap_or(f64::NAN);
            let label = format!("run {}: dL = {} m, {} s, error {}", r.id, number(dl), number(time), number(error));
            Some(Point::of_run(r.id, time, error, label))
        })
        .collect();
    f.series.push(Series::new("runs", Style::LineAndMarkers, points));
    f
}

/// A flow curve on log-log axes: σ(γ̇) on the left, η(γ̇) on the right, steady points
/// filled and linked to their runs (unsteady ones apart), each fitted law drawn over the range
/// of the points as σ and as η; beside them the same material's |η*| at γ̇ = ω (Cox–Merz, on
/// the η axis) and its pipe runs' Bingham τy (a level line on the σ axis).
pub fn flow_curve(points: &[FlowPoint], fits: &Fits, beside: &SameMaterial) -> Figure {
    let mut f =
        Figure::new("flow-curve", "Flow curve", Axis::log("shear rate γ̇ (1/s)"), Axis::log("shear stress σ (Pa)"));
    f.y2 = Some(Axis::log("viscosity η (Pa s)"));
    f.empty_note = "no steady-shear results yet".into();
    let point = |p: &FlowPoint, y: f64, what: &str| {
        let steady = if p.steady { "" } else { " (not steady)" };
        let label = format!("run {}: γ̇ = {} 1/s, {what}{steady}", p.run_id, number(p.shear_rate));
        Point::of_run(p.run_id, p.shear_rate, y, label)
    };
    for steady in [true, false] {
        let chosen: Vec<&FlowPoint> = points.iter().filter(|p| p.steady == steady).collect();
        if chosen.is_empty() {
            continue;
        }
        let tag = if steady { "" } else { ", not steady" };
        let sigma = chosen.iter().map(|p| point(p, p.stress, &format!("σ = {} Pa", number(p.stress)))).collect();
        f.series.push(Series::new(&format!("σ{tag}"), Style::Markers, sigma));
        let eta = chosen.iter().map(|p| point(p, p.viscosity, &format!("η = {} Pa s", number(p.viscosity)))).collect();
        let mut eta = Series::new(&format!("η{tag}"), Style::Markers, eta);
        eta.right = true;
        f.series.push(eta);
        // Bulk (Lees–Edwards) points carry N1, a stress on the same axis; a log axis shows the
        // positive ones.
        let n1: Vec<Point> = chosen
            .iter()
            .filter_map(|p| p.n1.filter(|&n| n > 0.0).map(|n| (p, n)))
            .map(|(p, n)| {
                let psi = p.psi1.map_or(String::new(), |v| format!(", Ψ1 = {} Pa s²", number(v)));
                point(p, n, &format!("N1 = {} Pa{psi}", number(n)))
            })
            .collect();
        if !n1.is_empty() {
            f.series.push(Series::new(&format!("N1{tag}"), Style::Markers, n1));
        }
    }
    let (lo, hi) =
        points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.shear_rate), h.max(p.shear_rate)));
    if lo < hi {
        for fit in &fits.fits {
            let rates: Vec<f64> = (0..=60).map(|k| lo * (hi / lo).powf(k as f64 / 60.0)).collect();
            let name = fit.model.replace('_', "–");
            f.series.push(Series::xy(
                &format!("{name} fit σ"),
                Style::Dashed,
                rates.iter().map(|&g| (g, fit.stress(g))),
            ));
            let mut eta =
                Series::xy(&format!("{name} fit η"), Style::Dashed, rates.iter().map(|&g| (g, fit.stress(g) / g)));
            eta.right = true;
            f.series.push(eta);
        }
        for p in &beside.pipe_yield {
            f.series.push(Series::xy(
                &format!("pipe Bingham τy, run {}", p.run_id),
                Style::Dashed,
                [(lo, p.yield_stress), (hi, p.yield_stress)],
            ));
        }
    }
    if !beside.cox_merz.is_empty() {
        let eta_star = beside
            .cox_merz
            .iter()
            .map(|p| {
                let label = format!(
                    "run {}: ω = {} rad/s, γ0 = {}, |η*| = {} Pa s",
                    p.run_id,
                    number(p.angular_frequency),
                    number(p.strain_amplitude),
                    number(p.eta_complex_abs)
                );
                Point::of_run(p.run_id, p.angular_frequency, p.eta_complex_abs, label)
            })
            .collect();
        let mut eta_star = Series::new("|η*|(ω), Cox–Merz", Style::Markers, eta_star);
        eta_star.right = true;
        f.series.push(eta_star);
    }
    f
}

/// The LAOS ratios e3/e1 and v3/v1 of each run's `result.laos` against its strain amplitude
/// γ0 (log x, linear y: the ratios change sign between stiffening and softening, thickening
/// and thinning); points link to their runs. A ratio whose denominator is within its error of
/// zero (`laos::first_harmonic_errors`) is no measure: it is left out, and the series' legend
/// counts the runs left out.
pub fn laos(runs: &[SweepRun<'_>]) -> Figure {
    let mut f = Figure::new(
        "laos",
        "LAOS: third-harmonic Chebyshev ratios",
        Axis::log("strain amplitude γ0 (–)"),
        Axis::linear("e3/e1, v3/v1 (–)"),
    );
    f.empty_note = "no LAOS measures yet".into();
    let mut rows: Vec<(i64, f64, Option<f64>, Option<f64>)> = runs
        .iter()
        .filter_map(|r| {
            let report = r.report?;
            let result = &report["result"];
            let l = &result["laos"];
            let (e1, v1) = (num(l, "e1")?, num(l, "v1")?);
            let (e3, v3) = (num(l, "e3")?, num(l, "v3")?);
            // The moduli the first harmonic is (see the scene), with their errors.
            let corrected = l["first_harmonic_corrected"].as_bool() == Some(true);
            let m = &result[if corrected { "corrected" } else { "apparent" }];
            let se = (num(m, "g_storage_se"), num(m, "g_loss_se"));
            let g_abs = num(m, "g_complex_abs").unwrap_or(f64::NAN);
            let omega = num(result, "angular_frequency").unwrap_or(f64::NAN);
            let (e1_error, v1_error) =
                laos::first_harmonic_errors(se, g_abs, num(&report["reference"], "error"), omega);
            let (e, v) = (laos::ratio(e3, e1, e1_error), laos::ratio(v3, v1, v1_error));
            Some((r.id, num(result, "strain_amplitude")?, e, v))
        })
        .collect();
    rows.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (name, pick, first) in [("e3/e1 elastic", 2, "e1"), ("v3/v1 viscous", 3, "v1")] {
        let ratios = rows.iter().map(|&(id, gamma0, e, v)| (id, gamma0, if pick == 2 { e } else { v }));
        let points: Vec<Point> = ratios
            .clone()
            .filter_map(|(id, gamma0, y)| {
                let y = y?;
                let label = format!("run {id}: γ0 = {}, {name} = {}", number(gamma0), number(y));
                Some(Point::of_run(id, gamma0, y, label))
            })
            .collect();
        let undefined = ratios.filter(|r| r.2.is_none()).count();
        let legend = match undefined {
            0 => name.to_string(),
            k => format!("{name} ({k} of {} not defined: {first} within its error of zero)", rows.len()),
        };
        f.series.push(Series::new(&legend, Style::LineAndMarkers, points));
    }
    f
}

/// An axis label with its unit for a spec path or group.
fn field_label(name: &str) -> String {
    let unit = match name {
        "pi1" => "π1 = g ρ² h⁷/μ² (m⁴)",
        "pi2" => "π2 = μ h c³/(g ε_CS) (–)",
        "ga" => "Galileo number g h³/ν² (–)",
        "mu" => "viscosity μ (Pa s)",
        "fluid.eps_cs" => "ε_CS (J)",
        "fluid.c" => "sound speed c (m/s)",
        "drive.strain_amplitude" => "strain amplitude γ0 (–)",
        "drive.angular_frequency" => "angular frequency ω (rad/s)",
        "drive.body_force" => "body force g (m/s²)",
        "drive.shear_rate" => "shear rate γ̇ (1/s)",
        "lattice.dl" => "lattice spacing dL (m)",
        "fluid.viscosity.mu" => "viscosity μ (Pa s)",
        "result.bingham.yield_stress" => "yield stress τ0 (Pa)",
        "result.bingham.plastic_viscosity" => "plastic viscosity μp (Pa s)",
        "result.tau_s" => "characteristic time τ (s)",
        _ => return name.into(),
    };
    unit.into()
}

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => "none".into(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), number),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{ComplexViscosityPoint, PipeYieldPoint};

    #[test]
    fn an_amplitude_sweep_marks_its_linear_limit() {
        let rows: Vec<Modulus> = [0.01, 0.1, 0.3, 1.0]
            .iter()
            .enumerate()
            .map(|(k, &g)| Modulus {
                run_id: k as i64 + 1,
                gamma0: g,
                omega: 1.0,
                g_storage: Some(if g < 0.2 { 10.0 } else { 5.0 }),
                g_loss: Some(1.0),
                clean: true,
                ..Modulus::default()
            })
            .collect();
        let svg = moduli(&rows, "gamma0", Overlay::default()).to_svg();
        assert!(svg.contains("linear limit γ0"), "{svg}");
        assert_eq!(svg.matches(r#"href="/run.html?id=3""#).count(), 2);
    }

    #[test]
    fn a_bulk_amplitude_sweep_draws_its_n1_beside_the_moduli() {
        let rows: Vec<Modulus> = [(0.01, Some(1e-6)), (0.1, Some(1e-4)), (0.3, None)]
            .iter()
            .enumerate()
            .map(|(k, &(gamma0, n1))| Modulus {
                run_id: k as i64 + 1,
                gamma0,
                omega: 40.0,
                g_storage: Some(1.0),
                g_loss: Some(0.5),
                n1,
                ..Modulus::default()
            })
            .collect();
        let f = moduli(&rows, "gamma0", Overlay::default());
        let n1 = f.series.iter().find(|s| s.name == "N1 (mean)").expect("an N1 series");
        assert_eq!(n1.points.len(), 2);
        assert_eq!(f.y.label, "G′, G″, N1 (Pa)");
        // Between plates (no N1 anywhere) the figure is as it was.
        let plates: Vec<Modulus> = rows.iter().map(|r| Modulus { n1: None, ..r.clone() }).collect();
        let f = moduli(&plates, "gamma0", Overlay::default());
        assert!(f.series.iter().all(|s| !s.name.starts_with("N1")) && f.y.label == "G′, G″ (Pa)");
    }

    #[test]
    fn an_amplitude_sweep_at_several_frequencies_draws_one_series_pair_per_frequency() {
        let rows: Vec<Modulus> = [(0.01, 1.0), (0.1, 1.0), (0.01, 2.0), (0.1, 2.0), (1.0, 2.0)]
            .iter()
            .enumerate()
            .map(|(k, &(gamma0, omega))| Modulus {
                run_id: k as i64 + 1,
                gamma0,
                omega,
                g_storage: Some(10.0),
                g_loss: Some(omega),
                clean: true,
                ..Modulus::default()
            })
            .collect();
        let f = moduli(&rows, "gamma0", Overlay::default());
        let names: Vec<&str> = f.series.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            ["G′ storage, ω = 1 rad/s", "G″ loss, ω = 1 rad/s", "G′ storage, ω = 2 rad/s", "G″ loss, ω = 2 rad/s"]
        );
        assert_eq!(f.series.iter().map(|s| s.points.len()).collect::<Vec<_>>(), [2, 2, 3, 3]);
    }

    #[test]
    fn a_flow_curve_draws_its_points_and_fits_on_both_axes() {
        let points: Vec<FlowPoint> = [0.1, 1.0, 10.0]
            .iter()
            .enumerate()
            .map(|(k, &g)| FlowPoint {
                run_id: k as i64 + 1,
                shear_rate: g,
                stress: 0.5 + 0.01 * g,
                viscosity: (0.5 + 0.01 * g) / g,
                normal_stress: None,
                steady: k < 2,
                n1: None,
                psi1: None,
            })
            .collect();
        let fits = crate::analysis::flow_curve::fit(&[(0.1, 0.501), (1.0, 0.51), (10.0, 0.6)]);
        let beside = SameMaterial {
            cox_merz: vec![ComplexViscosityPoint {
                run_id: 7,
                angular_frequency: 1.0,
                strain_amplitude: 0.01,
                eta_complex_abs: 0.6,
                corrected: true,
            }],
            pipe_yield: vec![PipeYieldPoint {
                run_id: 8,
                wall_shear_stress: 1.0,
                yield_stress: 0.5,
                yield_stress_se: None,
            }],
        };
        let svg = flow_curve(&points, &fits, &beside).to_svg();
        assert!(svg.contains("bingham fit σ") && svg.contains("bingham fit η"), "{svg}");
        assert!(svg.contains("σ, not steady") && svg.contains("(not steady)"));
        // Each run is linked from its σ and its η point.
        assert_eq!(svg.matches(r#"href="/run.html?id=3""#).count(), 2);
        assert!(svg.contains("|η*|(ω), Cox–Merz") && svg.contains(r#"href="/run.html?id=7""#), "{svg}");
        assert!(svg.contains("pipe Bingham τy, run 8"), "{svg}");
    }

    #[test]
    fn the_laos_figure_plots_the_ratios_of_each_run_with_laos() {
        let spec = serde_json::json!({});
        let reports: Vec<Value> = [(0.01, 0.1, 1.0), (1.0, -0.2, 4.0)]
            .iter()
            .map(|&(gamma0, e3, v3)| {
                serde_json::json!({"result": {"strain_amplitude": gamma0,
                    "laos": {"e1": 2.0, "e3": e3, "v1": 8.0, "v3": v3}}})
            })
            .collect();
        let without = serde_json::json!({"result": {"strain_amplitude": 0.1}});
        let runs: Vec<SweepRun> = [Some(&reports[1]), Some(&reports[0]), Some(&without), None]
            .into_iter()
            .enumerate()
            .map(|(k, report)| SweepRun { id: k as i64 + 1, spec: &spec, report })
            .collect();
        let svg = laos(&runs).to_svg();
        // Two runs carry LAOS, two series each: run 1 (γ0 = 1) and run 2 (γ0 = 0.01).
        assert_eq!(svg.matches(r#"href="/run.html?id=1""#).count(), 2, "{svg}");
        assert_eq!(svg.matches(r#"href="/run.html?id=2""#).count(), 2, "{svg}");
        assert!(!svg.contains("id=3") && !svg.contains("id=4"), "{svg}");
        // e3/e1 of run 1 is −0.2/2 and v3/v1 is 4/8.
        assert!(svg.contains("e3/e1 elastic = -0.1") && svg.contains("v3/v1 viscous = 0.5"), "{svg}");
        // Water: e1 within its error of zero (its 0.72 % error against the exact solution of
        // |G*|), v1 not: no e3/e1 point, and the legend says why.
        let water = serde_json::json!({"reference": {"name": "exact", "error": 0.0072},
            "result": {"strain_amplitude": 0.05, "angular_frequency": 0.125,
                "corrected": {"g_storage_se": 8.4e-11, "g_loss_se": 1.2e-11, "g_complex_abs": 1.241e-4},
                "laos": {"e1": 7.3e-8, "e3": 1.8e-8, "v1": 9.9e-4, "v3": -2.3e-7, "first_harmonic_corrected": true}}});
        let runs = [SweepRun { id: 5, spec: &spec, report: Some(&water) }];
        let svg = laos(&runs).to_svg();
        assert_eq!(svg.matches(r#"href="/run.html?id=5""#).count(), 1, "{svg}");
        assert!(svg.contains("e3/e1 elastic (1 of 1 not defined: e1 within its error of zero)"), "{svg}");
        assert!(!svg.contains("e3/e1 elastic =") && svg.contains("v3/v1 viscous ="), "{svg}");
    }
}
