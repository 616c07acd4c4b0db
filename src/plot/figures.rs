//! The figures of a run (by scene, from its report) and of a sweep (from its runs), as the
//! dashboard and `rheolab plot` show them.

use serde_json::Value;

use super::svg::{number, Axis, Figure, Mark, Point, Series, Style};
use crate::analysis::{bingham, sweep};

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

fn nums(v: &Value, key: &str) -> Vec<f64> {
    v.get(key)
        .and_then(Value::as_array)
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

/// The names of a run's figures, by its scene (`report.scene`).
pub fn run_figure_names(report: &Value) -> Vec<String> {
    let names: &[&str] = match report.get("scene").and_then(Value::as_str) {
        Some("oscillatory_shear") => &["stress"],
        Some("pipe") | Some("channel") => &["profile"],
        Some("collapse") => &["energy", "front"],
        _ => &[],
    };
    let mut out: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let snapshots = report["result"].get("snapshots").and_then(Value::as_array).map_or(0, Vec::len);
    out.extend((0..snapshots).map(|k| format!("snapshot-{k}")));
    out
}

/// One figure of a run by name (see [`run_figure_names`]), or `None` for a name the run has
/// not.
pub fn run_figure(report: &Value, name: &str) -> Option<Figure> {
    if !run_figure_names(report).iter().any(|n| n == name) {
        return None;
    }
    let result = &report["result"];
    Some(match name {
        "stress" => stress(result),
        "profile" => profile(result),
        "energy" => energy(result),
        "front" => front(result),
        _ => snapshot(result, name.strip_prefix("snapshot-")?.parse().ok()?)?,
    })
}

/// Wall stress and imposed strain over time, with the stress of the fitted moduli.
fn stress(result: &Value) -> Figure {
    let s = &result["series"];
    let (t, strain, tau) = (nums(s, "t"), nums(s, "strain"), nums(s, "stress"));
    let (g1, g2) = (num(result, "g_storage"), num(result, "g_loss"));
    let title = match (g1, g2) {
        (Some(a), Some(b)) => {
            format!("Wall stress and strain; fit G′ = {} Pa, G″ = {} Pa (apparent)", number(a), number(b))
        }
        _ => "Wall stress and strain (no fit: too few periods)".into(),
    };
    let mut f = Figure::new("stress", &title, Axis::linear("time t (s)"), Axis::linear("shear stress σ (Pa)"));
    f.y2 = Some(Axis::linear("strain γ (–)"));
    f.series.push(Series::xy("stress σ(t)", Style::Line, t.iter().copied().zip(tau.iter().copied())));
    // σ = γ0 (G′ sin ωt + G″ cos ωt) from γ = γ0 sin ωt.
    if let (Some(g1), Some(g2), Some(&t1)) = (g1, g2, t.last()) {
        let gamma0 = strain.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let omega = omega_of(&t, &strain, gamma0);
        if let Some(omega) = omega {
            let fitted = (0..=400).map(|k| {
                let tk = t1 * k as f64 / 400.0;
                (tk, gamma0 * (g1 * (omega * tk).sin() + g2 * (omega * tk).cos()))
            });
            f.series.push(Series::xy("fitted moduli", Style::Dashed, fitted));
        }
    }
    let mut strain_series = Series::xy("strain γ(t)", Style::Line, t.iter().copied().zip(strain.iter().copied()));
    strain_series.right = true;
    f.series.push(strain_series);
    f
}

/// ω (rad/s) of γ0 sin ωt from two samples of it.
fn omega_of(t: &[f64], strain: &[f64], gamma0: f64) -> Option<f64> {
    if gamma0 <= 0.0 {
        return None;
    }
    // The first sample after t = 0 small enough for asin to be single-valued.
    let k = (1..t.len()).find(|&k| t[k] > 0.0 && (strain[k] / gamma0).abs() < 0.5)?;
    let w = (strain[k] / gamma0).asin() / t[k];
    (w.is_finite() && w > 0.0).then_some(w)
}

/// u(r) with the Newtonian and Bingham fits, the plug radius marked.
fn profile(result: &Value) -> Figure {
    let bins: Vec<(f64, f64, f64)> = result["profile"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|b| Some((num(b, "r")?, num(b, "u")?, num(b, "n").unwrap_or(1.0))))
        .collect();
    let regime = result.get("regime").and_then(Value::as_str).unwrap_or("unknown");
    let mut f = Figure::new(
        "profile",
        &format!("Axial velocity profile (regime: {regime})"),
        Axis::linear("radius r (m)"),
        Axis::linear("axial velocity u (m/s)"),
    );
    f.series.push(Series::xy("measured u(r)", Style::Markers, bins.iter().map(|b| (b.0, b.1))));
    let (rs, g) = (num(result, "no_slip_radius"), num(result, "driving"));
    if let (Some(rs), Some(g)) = (rs, g) {
        let grid = |n: usize| (0..=n).map(move |k| rs * k as f64 / n as f64);
        // Newtonian: u = G (Rs² − r²)/(4μ), μ by weighted least squares on the bins.
        let shape = |r: f64| (rs * rs - r * r).max(0.0);
        let (num_, den) =
            bins.iter().fold((0.0, 0.0), |(a, b), &(r, u, n)| (a + n * u * shape(r), b + n * shape(r).powi(2)));
        if den > 0.0 && num_ > 0.0 {
            let a = num_ / den;
            f.series.push(Series::xy(
                &format!("Newtonian fit, μ = {} Pa s", number(g / (4.0 * a))),
                Style::Line,
                grid(100).map(|r| (r, a * shape(r))),
            ));
        }
        let fit = &result["bingham"];
        if let (Some(ty), Some(mp)) = (num(fit, "yield_stress"), num(fit, "plastic_viscosity")) {
            f.series.push(Series::xy(
                &format!("Bingham fit, τy = {} Pa, μp = {} Pa s", number(ty), number(mp)),
                Style::Dashed,
                grid(100).map(|r| (r, bingham::pipe_profile(r, rs, g, ty, mp))),
            ));
            if let Some(rp) = num(fit, "plug_radius").filter(|&rp| rp > 0.0) {
                f.marks.push(Mark::X(rp, format!("plug radius {} m", number(rp))));
            }
        }
        f.marks.push(Mark::X(rs, "no-slip radius".into()));
    }
    f
}

/// The energy budget over time, τ marked.
fn energy(result: &Value) -> Figure {
    let samples = result["energy"].as_array().cloned().unwrap_or_default();
    let mut f = Figure::new(
        "energy",
        "Energy budget (relative to the start)",
        Axis::linear("time t (s)"),
        Axis::linear("energy E (J)"),
    );
    for (key, name) in [
        ("kinetic", "kinetic"),
        ("gravitational", "gravitational"),
        ("internal", "internal (SPH)"),
        ("elastic", "elastic"),
        ("total", "total"),
    ] {
        let points = samples.iter().filter_map(|s| Some((num(s, "t")?, num(s, key)?)));
        f.series.push(Series::xy(name, if key == "total" { Style::Dashed } else { Style::Line }, points));
    }
    if let Some(tau) = num(result, "tau_s") {
        f.marks.push(Mark::X(tau, format!("τ = {} s", number(tau))));
    }
    f
}

/// The front position over time.
fn front(result: &Value) -> Figure {
    let points = result["front"].as_array().into_iter().flatten().filter_map(|s| Some((num(s, "t")?, num(s, "x")?)));
    let mut f =
        Figure::new("front", "Front position", Axis::linear("time t (s)"), Axis::linear("front position x_f (m)"));
    f.series.push(Series::xy("front", Style::Line, points));
    if let Some(tau) = num(result, "tau_s") {
        f.marks.push(Mark::X(tau, "τ".into()));
    }
    f
}

/// A side view of the fluid coloured by speed.
fn snapshot(result: &Value, k: usize) -> Option<Figure> {
    let s = result["snapshots"].get(k)?;
    let t = num(s, "t").unwrap_or(f64::NAN);
    let (x, z, speed) = (nums(s, "x"), nums(s, "z"), nums(s, "speed"));
    let mut f = Figure::new(
        &format!("snapshot-{k}"),
        &format!("Side view at t = {} s", number(t)),
        Axis::linear("x (m)"),
        Axis::linear("height z (m)"),
    );
    let points = x.iter().zip(&z).zip(&speed).map(|((&x, &z), &v)| Point { value: Some(v), ..Point::at(x, z) });
    f.series.push(Series::new("fluid particles", Style::Markers, points.collect()));
    f.colour_bar = Some("speed |v| (m/s)".into());
    Some(f)
}

/// One run of a sweep as the sweep figures need it.
pub struct SweepRun<'a> {
    pub id: i64,
    pub spec: &'a Value,
    pub report: Option<&'a Value>,
}

/// One row of a rheometer table: run, γ0 (–), ω (rad/s), G′ and G″ (Pa), and whether the run
/// was clean (only clean rows place the linear limit and the crossover).
pub struct ModuliRow {
    pub run_id: i64,
    pub gamma0: f64,
    pub omega: f64,
    pub g_storage: Option<f64>,
    pub g_loss: Option<f64>,
    pub clean: bool,
}

/// G′ and G″ against γ0 (`against = "gamma0"`) or ω (`"omega"`) on log-log axes, with the end of
/// the linear region and the crossover marked; points link to their runs.
pub fn moduli(rows: &[ModuliRow], against: &str) -> Figure {
    let by_omega = against == "omega";
    let x_of = |r: &ModuliRow| if by_omega { r.omega } else { r.gamma0 };
    let mut sorted: Vec<&ModuliRow> = rows.iter().filter(|r| r.g_storage.is_some() && r.g_loss.is_some()).collect();
    sorted.sort_by(|a, b| x_of(a).total_cmp(&x_of(b)));
    let x_axis =
        if by_omega { Axis::log("angular frequency ω (rad/s)") } else { Axis::log("strain amplitude γ0 (–)") };
    let title = if by_omega { "Frequency sweep" } else { "Amplitude sweep" };
    let mut f = Figure::new("moduli", title, x_axis, Axis::log("G′, G″ (Pa)"));
    f.empty_note = "no moduli yet".into();
    for (name, pick) in [("G′ storage", 0), ("G″ loss", 1)] {
        let points = sorted
            .iter()
            .map(|r| {
                let g = if pick == 0 { r.g_storage } else { r.g_loss }.unwrap_or(f64::NAN);
                Point {
                    label: Some(format!(
                        "run {}: γ0 = {}, ω = {} rad/s, {name} = {} Pa",
                        r.run_id,
                        number(r.gamma0),
                        number(r.omega),
                        number(g)
                    )),
                    href: Some(format!("/run.html?id={}", r.run_id)),
                    data: vec![("run".into(), r.run_id.to_string())],
                    ..Point::at(x_of(r), g)
                }
            })
            .collect();
        f.series.push(Series::new(name, Style::LineAndMarkers, points));
    }
    let clean: Vec<&&ModuliRow> = sorted.iter().filter(|r| r.clean).collect();
    let x: Vec<f64> = clean.iter().map(|r| x_of(r)).collect();
    let g1: Vec<f64> = clean.iter().filter_map(|r| r.g_storage).collect();
    let g2: Vec<f64> = clean.iter().filter_map(|r| r.g_loss).collect();
    if !by_omega && x.len() >= 3 {
        if let Some(limit) = sweep::linear_limit(&x, &g1, sweep::LINEAR_TOLERANCE) {
            f.marks.push(Mark::X(limit, format!("linear limit γ0 = {}", number(limit))));
        }
    }
    if let Some((xc, gc)) = sweep::crossover(&x, &g1, &g2) {
        f.marks.push(Mark::X(xc, format!("crossover G′ = G″ = {} Pa", number(gc))));
    }
    f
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
    let point = |p: &MapPoint, value: Option<f64>| Point {
        label: Some(format!(
            "run {}: {x} = {}, {y} = {}, {colour} = {}",
            p.run_id,
            number(p.x),
            number(p.y),
            text(&p.colour)
        )),
        href: Some(format!("/run.html?id={}", p.run_id)),
        data: vec![("run".into(), p.run_id.to_string()), ("colour".into(), text(&p.colour))],
        value,
        ..Point::at(p.x, p.y)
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
            Some(Point {
                label: Some(format!(
                    "run {}: dL = {} m, {} s, error {}",
                    r.id,
                    number(dl),
                    number(time),
                    number(error)
                )),
                href: Some(format!("/run.html?id={}", r.id)),
                data: vec![("run".into(), r.id.to_string())],
                ..Point::at(time, error)
            })
        })
        .collect();
    f.series.push(Series::new("runs", Style::LineAndMarkers, points));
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
        "lattice.dl" => "lattice spacing dL (m)",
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
    use serde_json::json;

    #[test]
    fn a_pipe_figure_overlays_both_fits_and_marks_the_plug() {
        let (rs, g, ty, mp) = (1e-3, 500.0, 0.05, 1e-3);
        let profile: Vec<Value> = (0..10)
            .map(|k| {
                let r = rs * k as f64 / 10.0;
                json!({"r": r, "u": bingham::pipe_profile(r, rs, g, ty, mp), "n": 10})
            })
            .collect();
        let report = json!({"scene": "pipe", "result": {
            "profile": profile, "no_slip_radius": rs, "driving": g, "regime": "bingham",
            "bingham": {"yield_stress": ty, "plastic_viscosity": mp, "plug_radius": 2.0 * ty / g}
        }});
        let svg = run_figure(&report, "profile").unwrap().to_svg();
        assert!(svg.contains("Newtonian fit") && svg.contains("Bingham fit, τy = 0.05 Pa"), "{svg}");
        assert!(svg.contains("plug radius 2e-4 m"));
        assert!(run_figure(&report, "energy").is_none());
    }

    #[test]
    fn an_amplitude_sweep_marks_its_linear_limit() {
        let rows: Vec<ModuliRow> = [0.01, 0.1, 0.3, 1.0]
            .iter()
            .enumerate()
            .map(|(k, &g)| ModuliRow {
                run_id: k as i64 + 1,
                gamma0: g,
                omega: 1.0,
                g_storage: Some(if g < 0.2 { 10.0 } else { 5.0 }),
                g_loss: Some(1.0),
                clean: true,
            })
            .collect();
        let svg = moduli(&rows, "gamma0").to_svg();
        assert!(svg.contains("linear limit γ0"), "{svg}");
        assert_eq!(svg.matches(r#"href="/run.html?id=3""#).count(), 2);
    }
}
