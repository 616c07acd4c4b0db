//! The `run`, `check` and `sweep` commands.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};
use rheolab::analysis::sweep as reduce;
use rheolab::report::Report;
use rheolab::scene::run::{self, Control};
use rheolab::scene::Quantity;
use rheolab::spec::{SnapshotFormat, Spec};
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
    let format = spec.run.snapshot_format.unwrap_or_default();
    let eos = rheolab::model::Tait::new(spec.fluid.rho0, spec.fluid.c);
    let mut frames: Vec<(f64, String)> = Vec::new();
    let mut failure = None;
    let mut shot = |system: &rheolab::model::System| {
        if let Some(dir) = out {
            let k = frames.len();
            let name = match format {
                SnapshotFormat::Vtu => format!("snapshot_{k:05}.vtu"),
                SnapshotFormat::VtkLegacy => format!("snapshot_{k:05}.vtk"),
            };
            let path = dir.join(&name);
            let written = match format {
                SnapshotFormat::Vtu => rheolab::vtk::write_vtu(&path, system, layer, &eos),
                SnapshotFormat::VtkLegacy => rheolab::vtk::write_legacy(&path, system, layer),
            };
            if let Err(e) = written {
                failure.get_or_insert(e);
            }
            frames.push((system.time(), name));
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
    if let (Some(dir), SnapshotFormat::Vtu, false) = (out, format, frames.is_empty()) {
        rheolab::vtk::write_pvd(&dir.join("snapshots.pvd"), &frames).context("writing snapshots.pvd")?;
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

/// A number to 4 significant digits with its unit, e.g. `1.131e-5 Pa`.
fn sig(v: f64, unit: &str) -> String {
    let n = if v.is_finite() { format!("{v:.3e}") } else { format!("{v}") };
    if unit.is_empty() {
        n
    } else {
        format!("{n} {unit}")
    }
}

/// The time-step part of a verdict: dt, its limit, every limit, Mach, warnings.
fn print_verdict(v: &rheolab::stability::Verdict) {
    println!("dt = {}, limited by {}; expected Mach = {}", sig(v.dt, "s"), v.limiting, sig(v.mach, ""));
    for (name, dt) in &v.limits {
        println!("  limit {name:<12} {}", sig(*dt, "s"));
    }
    if let Some(q) = v.gap_loading {
        println!("gap loading |q| = {}", sig(q, ""));
    }
    for w in &v.warnings {
        println!("warning: {w}");
    }
}

fn print_summary(r: &Report) {
    println!(
        "{} run: {}  ({} particles, {} steps, {}, {})",
        r.result.scene(),
        format!("{:?}", r.status).to_lowercase(),
        r.particles,
        r.steps,
        sig(r.wall_time_s, "s"),
        sig(r.particle_steps_per_s, "particle-steps/s")
    );
    print_verdict(&r.stability);
    if let Some(u) = &r.stability.unstable {
        println!("UNSTABLE at step {} (t = {}): {}", u.step, sig(u.time_s, "s"), u.reason);
    }
    if let Some(e) = &r.error {
        println!("stopped: {e}");
    }
    if let Some(reference) = &r.reference {
        println!("error against {} = {}", reference.name, sig(reference.error, ""));
    }
    let g = &r.groups;
    println!("μ = {}", sig(g.mu, "Pa s"));
    if let Some(mu) = g.mu_eq17 {
        println!("μ (eq. 17) = {}", sig(mu, "Pa s"));
    }
    for (name, v, unit) in [("π1", g.pi1, "m⁴"), ("Ga", g.ga, ""), ("π2", g.pi2, "")] {
        if let Some(v) = v {
            println!("{name} = {}", sig(v, unit));
        }
    }
    for fact in r.result.readout().summary() {
        match fact.value {
            Quantity::Number { value, unit } => println!("{} = {}", fact.name, sig(value, unit)),
            Quantity::Text { text } => println!("{}: {text}", fact.name),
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
    print_verdict(&verdict);
    let p = &verdict.predicted;
    println!("predicted: G_el = {}, μ = {}", sig(p.elastic_modulus, "Pa"), sig(p.mu, "Pa s"));
    let lines = [
        ("affine yield strain γ_y", p.yield_strain, ""),
        ("affine yield stress τ_y", p.yield_stress, "Pa"),
        ("G′", p.g_storage, "Pa"),
        ("G″", p.g_loss, "Pa"),
        ("yield-free flow rate", p.newtonian_flow_rate, "m³/s"),
        ("Bingham number", p.bingham_number, ""),
        ("G_el/(ρ g H)", p.elastic_to_gravity, ""),
        ("lattice break-up time", p.break_up_time, "s"),
    ];
    for (name, value, unit) in lines {
        if let Some(v) = value {
            println!("  {name} = {}", sig(v, unit));
        }
    }
    let c = &verdict.cost;
    println!(
        "cost: {} particles × {} steps = {} particle-steps, about {}",
        c.particles,
        c.steps,
        sig(c.particle_steps, ""),
        sig(c.estimated_seconds, "s")
    );
    Ok(())
}

pub fn sweep(path: &Path, json: bool) -> Result<()> {
    let value = read_json(path)?;
    let tolerance = value.get("lve_tolerance").and_then(serde_json::Value::as_f64).unwrap_or(reduce::LINEAR_TOLERANCE);
    let points = sweep::expand(value).map_err(|e| anyhow::anyhow!("invalid sweep {}:\n{e}", path.display()))?;
    let mut reports = Vec::new();
    for (k, point) in points.iter().enumerate() {
        reports.push(execute(&point.spec, &format!("point {}/{}", k + 1, points.len()), None)?);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
        return Ok(());
    }
    let oscillatory = points.iter().all(|p| p.spec.scene.name() == "oscillatory_shear");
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
    rheometer_table(&reports, tolerance);
    Ok(())
}

/// The rheometer table of an oscillatory sweep (the rows the store keeps), with the linear
/// limit (G′ off its plateau by `tolerance`, a fraction) and crossover.
fn rheometer_table(reports: &[Report], tolerance: f64) {
    println!("moduli corrected for fluid inertia (finite-gap relation at the fixed wall); * marks apparent values where no unique correction exists");
    println!(
        "{:>5} {:>10} {:>10} {:>11} {:>11} {:>10} {:>10} {:>11} {:>11} {:>10}  status",
        "point",
        "gamma0(-)",
        "w(rad/s)",
        "G'(Pa)",
        "G''(Pa)",
        "tan_d(-)",
        "d(deg)",
        "|G*|(Pa)",
        "|eta*|(Pa s)",
        "I3/I1(-)"
    );
    let mut rows = Vec::new();
    for (k, r) in reports.iter().enumerate() {
        for m in r.result.readout().tables().moduli {
            let status = format!("{:?}", r.status).to_lowercase();
            let status = if m.clean { status } else { format!("{status} (not clean)") };
            let star = if m.corrected { "" } else { "*" };
            let cell = |x: Option<f64>| sig(x.unwrap_or(f64::NAN), "");
            println!(
                "{:>5} {:>10} {:>10} {:>11} {:>11} {:>10} {:>10} {:>11} {:>11} {:>10}  {status}{star}",
                k + 1,
                sig(m.gamma0, ""),
                sig(m.omega, ""),
                cell(m.g_storage),
                cell(m.g_loss),
                cell(m.tan_delta),
                cell(m.phase_angle_deg),
                cell(m.g_complex_abs),
                cell(m.eta_complex_abs),
                cell(m.i3_i1)
            );
            if let (true, Some(g1), Some(g2)) = (m.clean, m.g_storage, m.g_loss) {
                rows.push((m.gamma0, m.omega, g1, g2));
            }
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
            let percent = 100.0 * tolerance;
            match reduce::linear_limit(&x, &g1, tolerance) {
                Some(l) => {
                    println!("linear-viscoelastic limit (G' off its plateau by {percent} %): gamma0 = {}", sig(l, ""))
                }
                None => {
                    println!("linear-viscoelastic limit: G' stays within {percent} % of its plateau over the sweep")
                }
            }
        }
        let (name, unit) = if amplitude { ("gamma0", "") } else { ("w", "rad/s") };
        match reduce::crossover(&x, &g1, &g2) {
            Some((at, g)) => println!("G' = G'' crossover at {name} = {}, modulus {}", sig(at, unit), sig(g, "Pa")),
            None => println!("no G' = G'' crossover in the sweep"),
        }
    }
}

/// `rheolab plot`: every figure of a run's report, as `out/NAME.svg`.
pub fn plot(report: &Path, out: &Path) -> Result<()> {
    let text = std::fs::read_to_string(report).with_context(|| format!("reading {}", report.display()))?;
    let mut value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", report.display()))?;
    // A run as the service returns it holds the report under `report`.
    if value.get("result").is_none() {
        value = value["report"].take();
    }
    let parsed: Report = serde_json::from_value(value)
        .with_context(|| format!("{} is not a report of this version (scene and result)", report.display()))?;
    let names = rheolab::plot::figures::run_figure_names(&parsed);
    std::fs::create_dir_all(out)?;
    for name in names {
        if let Some(figure) = rheolab::plot::figures::run_figure(&parsed, &name) {
            let path = out.join(format!("{name}.svg"));
            std::fs::write(&path, figure.to_svg())?;
            println!("{}", path.display());
        }
    }
    Ok(())
}

/// `rheolab export lammps`: writes the spec's system as a LAMMPS input into `out` and says
/// what it wrote, and what it changed.
pub fn export_lammps(path: &Path, out: &Path, dump_every: u64, steps: Option<u64>) -> Result<()> {
    let spec = load_spec(path)?;
    let max_steps = rheolab::service::Limits::default().max_steps;
    let e = rheolab::lammps::export::export(&spec, out, dump_every, steps, max_steps)?;
    for note in &e.notes {
        eprintln!("note: {note}");
    }
    println!(
        "wrote {}/{} and {}: {} atoms, {} steps of {:e} s; run: (cd {} && lmp -in {})",
        out.display(),
        rheolab::lammps::export::INPUT,
        rheolab::lammps::export::DATA,
        e.particles,
        e.steps,
        e.dt,
        out.display(),
        rheolab::lammps::export::INPUT
    );
    Ok(())
}
