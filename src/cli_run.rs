//! The `run`, `check` and `sweep` commands.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};
use rheolab::analysis::sweep as reduce;
use rheolab::report::Report;
use rheolab::scene::run::{self, Control};
use rheolab::spec::{Scene, Spec};
use rheolab::sweep;

fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not valid JSON", path.display()))
}

fn load_spec(path: &Path) -> Result<Spec> {
    Spec::from_value(read_json(path)?).map_err(|e| anyhow::anyhow!("invalid spec {}:\n{e}", path.display()))
}

/// Runs `f` on a pool of the spec's thread count (all cores by default).
fn on_pool<T: Send>(spec: &Spec, f: impl FnOnce() -> T + Send) -> Result<T> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = spec.run.threads {
        builder = builder.num_threads(n);
    }
    Ok(builder.build()?.install(f))
}

/// Runs one spec with a progress bar labelled `label`.
fn execute(spec: &Spec, label: &str, out: Option<&Path>) -> Result<Report> {
    let bar = crate::progress(1000);
    bar.set_message(label.to_string());
    let cancel = AtomicBool::new(false);
    let progress = |step: u64, steps: u64| bar.set_position(1000 * step / steps.max(1));
    let layer = 0.5 * spec.lattice.dl;
    let mut written = 0usize;
    let mut failure = None;
    let mut shot = |system: &rheolab::model::System| {
        if let Some(dir) = out {
            let path = dir.join(format!("snapshot_{written:05}.vtk"));
            if let Err(e) = rheolab::vtk::write(&path, system, layer) {
                failure.get_or_insert(e);
            }
            written += 1;
        }
    };
    let snapshot: Option<&mut (dyn FnMut(&rheolab::model::System) + Send)> =
        if out.is_some() && spec.run.snapshot_every.is_some() { Some(&mut shot) } else { None };
    let report =
        on_pool(spec, || run::run(spec, Control { progress: &progress, cancel: &cancel, snapshot, admit: None }))?
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e).context("writing a snapshot");
    }
    Ok(report)
}

pub fn run(path: &Path, json: bool, out: Option<&Path>) -> Result<()> {
    let spec = load_spec(path)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let report = execute(&spec, spec.scene.name(), out)?;
    if let Some(dir) = out {
        std::fs::write(dir.join("report.json"), serde_json::to_string_pretty(&report)?)?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_summary(&report);
    }
    Ok(())
}

fn print_summary(r: &Report) {
    let s = &r.stability;
    println!(
        "{} run: {:?}  ({} particles, {} steps, {:.2} s, {:.3e} particle-steps/s)",
        r.scene, r.status, r.particles, r.steps, r.wall_time_s, r.particle_steps_per_s
    );
    println!("dt = {:.4e} s, limited by {}; expected Mach {:.3}", s.dt, s.limiting, s.mach);
    for (name, dt) in &s.limits {
        println!("  limit {name:<12} {dt:.4e} s");
    }
    for w in &s.warnings {
        println!("warning: {w}");
    }
    if let Some(u) = &s.unstable {
        println!("UNSTABLE at step {} (t = {:.4e} s): {}", u.step, u.time_s, u.reason);
    }
    if let Some(e) = &r.error {
        println!("stopped: {e}");
    }
    if let Some(reference) = &r.reference {
        println!("error against {}: {:.4e}", reference.name, reference.error);
    }
    let g = &r.groups;
    for (name, v) in [("pi1", g.pi1), ("Ga", g.ga), ("pi2", g.pi2)] {
        if let Some(v) = v {
            println!("{name} = {v:.4e}");
        }
    }
    let keys = [
        "g_storage",
        "g_loss",
        "tan_delta",
        "phase_angle_deg",
        "g_complex_abs",
        "eta_complex_abs",
        "i3_i1",
        "gap_loading",
        "fit_r2",
        "corrected",
        "clean",
        "u_max",
        "u_mean",
        "flow_rate",
        "wall_shear_stress",
        "bingham",
        "buckingham_reiner_flow_rate",
        "regime",
        "energy_drift",
        "tau_s",
        "residual_height",
    ];
    for key in keys {
        if let Some(v) = r.result.get(key) {
            println!("{key}: {v}");
        }
    }
}

pub fn check(path: &Path, json: bool) -> Result<()> {
    let spec = load_spec(path)?;
    let verdict = on_pool(&spec, || run::check(&spec))?.map_err(|e| anyhow::anyhow!("{e}"))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&verdict)?);
        return Ok(());
    }
    println!("dt = {:.4e} s, limited by {}; expected Mach {:.3}", verdict.dt, verdict.limiting, verdict.mach);
    for (name, dt) in &verdict.limits {
        println!("  limit {name:<12} {dt:.4e} s");
    }
    if let Some(q) = verdict.gap_loading {
        println!("gap loading |q| = {q:.4}");
    }
    let c = &verdict.cost;
    println!(
        "cost: {} particles x {} steps = {:.3e} particle-steps, about {:.1} s",
        c.particles, c.steps, c.particle_steps, c.estimated_seconds
    );
    for w in &verdict.warnings {
        println!("warning: {w}");
    }
    Ok(())
}

pub fn sweep(path: &Path, json: bool) -> Result<()> {
    let points =
        sweep::expand(read_json(path)?).map_err(|e| anyhow::anyhow!("invalid sweep {}:\n{e}", path.display()))?;
    let mut reports = Vec::new();
    for (k, point) in points.iter().enumerate() {
        reports.push(execute(&point.spec, &format!("point {}/{}", k + 1, points.len()), None)?);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
        return Ok(());
    }
    let oscillatory = points.iter().all(|p| matches!(p.spec.scene, Scene::OscillatoryShear { .. }));
    if !oscillatory {
        println!("{:>5}  {:<50} {:<10} {:>12}", "point", "values", "status", "error");
        for (k, (p, r)) in points.iter().zip(&reports).enumerate() {
            let values: Vec<String> = p.values.iter().map(|(n, v)| format!("{n}={v}")).collect();
            let error = r.reference.as_ref().map_or("-".into(), |x| format!("{:.3e}", x.error));
            println!(
                "{:>5}  {:<50} {:<10} {:>12}",
                k + 1,
                values.join(" "),
                format!("{:?}", r.status).to_lowercase(),
                error
            );
        }
        return Ok(());
    }
    rheometer_table(&points, &reports);
    Ok(())
}

/// The rheometer table of an oscillatory sweep, with the linear limit and crossover.
fn rheometer_table(points: &[sweep::Point], reports: &[Report]) {
    println!("moduli corrected for fluid inertia (finite-gap relation at the fixed wall); * marks apparent values where no unique correction exists");
    println!(
        "{:>5} {:>10} {:>10} {:>11} {:>11} {:>9} {:>9} {:>11} {:>11} {:>8}  status",
        "point", "gamma0(%)", "w(rad/s)", "G'(Pa)", "G''(Pa)", "tan_d", "d(deg)", "|G*|(Pa)", "|eta*|(Pa s)", "I3/I1"
    );
    let mut rows = Vec::new();
    for (k, (p, r)) in points.iter().zip(reports).enumerate() {
        let (gamma0, omega) = match p.spec.scene {
            Scene::OscillatoryShear { drive, .. } => (drive.strain_amplitude, drive.angular_frequency),
            _ => unreachable!("an oscillatory sweep"),
        };
        let clean = r.result.get("clean").and_then(|v| v.as_bool()).unwrap_or(false);
        let status = if clean {
            format!("{:?}", r.status).to_lowercase()
        } else {
            format!("{:?} (not clean)", r.status).to_lowercase()
        };
        // Apparent values, where no unique inertia correction exists, are starred.
        let (g1, g2, corrected) = r.table_moduli();
        let (g1, g2, star) = (g1.unwrap_or(f64::NAN), g2.unwrap_or(f64::NAN), if corrected { "" } else { "*" });
        let d = rheolab::analysis::oscillation::derived(g1, g2, omega);
        let i3 = r.result.get("i3_i1").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
        println!(
            "{:>5} {:>10.4} {:>10.4} {:>11.4e} {:>11.4e} {:>9.4} {:>9.3} {:>11.4e} {:>11.4e} {:>8.4}  {status}{star}",
            k + 1,
            100.0 * gamma0,
            omega,
            g1,
            g2,
            d.tan_delta,
            d.phase_angle_deg,
            d.g_complex_abs,
            d.eta_complex_abs,
            i3
        );
        if clean {
            rows.push((gamma0, omega, g1, g2));
        }
    }
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1)).collect();
    if let Some(axis) = reduce::axis(&points) {
        let amplitude = axis == reduce::Axis::Amplitude;
        rows.sort_by(|a, b| if amplitude { a.0.total_cmp(&b.0) } else { a.1.total_cmp(&b.1) });
        let x: Vec<f64> = rows.iter().map(|r| if amplitude { r.0 } else { r.1 }).collect();
        let g1: Vec<f64> = rows.iter().map(|r| r.2).collect();
        let g2: Vec<f64> = rows.iter().map(|r| r.3).collect();
        if amplitude {
            match reduce::linear_limit(&x, &g1, reduce::LINEAR_TOLERANCE) {
                Some(l) => {
                    println!("linear-viscoelastic limit (G' off its plateau by 5 %): gamma0 = {:.4} %", 100.0 * l)
                }
                None => println!("linear-viscoelastic limit: G' stays within 5 % of its plateau over the sweep"),
            }
        }
        let unit = if amplitude { "gamma0" } else { "w (rad/s)" };
        match reduce::crossover(&x, &g1, &g2) {
            Some((at, g)) => println!("G' = G'' crossover at {unit} = {at:.4e}, modulus {g:.4e} Pa"),
            None => println!("no G' = G'' crossover in the sweep"),
        }
    }
}

/// `rheolab plot`: every figure of a run's report, as `out/NAME.svg`.
pub fn plot(report: &Path, out: &Path) -> Result<()> {
    let text = std::fs::read_to_string(report).with_context(|| format!("reading {}", report.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", report.display()))?;
    // A run as the service returns it holds the report under `report`.
    let report_value =
        if value.get("scene").is_some() && value.get("result").is_some() { &value } else { &value["report"] };
    let names = rheolab::plot::figures::run_figure_names(report_value);
    anyhow::ensure!(!names.is_empty(), "{} is not a report with figures (no scene and result)", report.display());
    std::fs::create_dir_all(out)?;
    for name in names {
        if let Some(figure) = rheolab::plot::figures::run_figure(report_value, &name) {
            let path = out.join(format!("{name}.svg"));
            std::fs::write(&path, figure.to_svg())?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
