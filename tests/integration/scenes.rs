//! Every scene end to end on a small case: its report reads back from the JSON it is stored
//! as, every figure carries its data points, the moduli printed side by side agree with
//! their tan δ, and a user's `run.dt` keeps the sampling on the real run.

use crate::experiments::execute;
use rheolab::report::{Report, Status};
use rheolab::scene;
use rheolab::scene::run;
use rheolab::spec::Spec;
use serde_json::{json, Value};

/// A clean oscillatory run of about 300 particles and 1,300 steps at gap loading |q| ≈ 0.3.
fn oscillatory() -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-2}, "eps_cs": 1e-15},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": 0.05, "angular_frequency": 20.0, "periods": 2, "discard_periods": 1}
    })
}

/// A Newtonian pipe of about 1,400 particles, 0.2 s.
fn pipe() -> Value {
    json!({
        "scene": "pipe",
        "fluid": {"rho0": 1000.0, "c": 0.05, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"radius": 1e-3, "length": 7.5e-4},
        "drive": {"body_force": 0.01},
        "run": {"t_end": 0.2}
    })
}

/// A small prism collapsing for 5 ms.
fn collapse() -> Value {
    json!({
        "scene": "collapse",
        "fluid": {"rho0": 1000.0, "c": 2.0, "viscosity": {"model": "artificial", "alpha": 0.2}},
        "lattice": {"kind": "fcc", "dl": 2.5e-4, "h": 5.25e-4},
        "geometry": {"shape": "prism", "width": 1e-3, "depth": 7.5e-4, "height": 1e-3, "box": [2e-3, 7.5e-4, 1.5e-3]},
        "drive": {"gravity": 9.81},
        "run": {"t_end": 5e-3}
    })
}

/// Start-up Couette flow across 10 cells, 21 steps.
fn channel() -> Value {
    json!({
        "scene": "channel",
        "fluid": {"rho0": 1000.0, "c": 0.02, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 1e-4},
        "geometry": {"gap": 1e-3, "length_x": 3e-4, "length_z": 3e-4},
        "drive": {"wall_velocity": 1e-3},
        "run": {"t_end": 0.02}
    })
}

/// The report as the store keeps it and a reader gets it back.
fn stored(report: &Report) -> Report {
    let text = serde_json::to_string(report).unwrap();
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("the stored report reads back: {e}\n{text}"))
}

#[test]
fn every_figure_of_every_scene_carries_its_data_points() {
    for (spec, figures) in [
        (oscillatory(), &["stress", "lissajous-elastic", "lissajous-viscous"][..]),
        (pipe(), &["profile"][..]),
        (collapse(), &["energy", "front", "snapshot-0", "snapshot-1", "snapshot-2", "snapshot-3"][..]),
        (channel(), &["profile"][..]),
    ] {
        let report = stored(&execute(spec));
        let scene = report.result.scene();
        assert_eq!(report.status, Status::Completed, "{scene}: {:?}", report.stability);
        let names = rheolab::plot::figures::run_figure_names(&report);
        assert_eq!(names, figures, "{scene}");
        for name in &names {
            let figure = rheolab::plot::figures::run_figure(&report, name).unwrap();
            // The measured series is the first one of every run figure.
            let measured = &figure.series[0];
            let finite = measured.points.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).count();
            assert!(finite >= 3, "{scene} {name}: {finite} finite points in {:?}", measured.name);
            let svg = figure.to_svg();
            assert!(!svg.contains(r#"class="empty""#), "{scene} {name} is drawn empty");
        }
        // The serialised report is the one the readers see: the same JSON after a round trip.
        assert_eq!(serde_json::to_value(&report).unwrap(), serde_json::to_value(stored(&report)).unwrap());
    }
}

#[test]
fn a_channel_reports_and_draws_its_profile_across_the_gap() {
    let report = stored(&execute(channel()));
    let scene::Result::Channel(r) = &report.result else { panic!("a channel result") };
    // 10 cells across the gap, two lattice layers (bins dL/2 wide) a cell.
    assert_eq!(r.profile.len(), 20, "{:?}", r.profile);
    assert!(r.profile.iter().all(|b| b.y > 0.0 && b.y < r.gap && b.n > 0));
    let svg = rheolab::plot::figures::run_figure(&report, "profile").unwrap().to_svg();
    // Every bin is a marker with its data.
    assert_eq!(svg.matches(r#"<circle class="point""#).count(), 20, "{svg}");
    let facts: Vec<&str> = report.result.readout().summary().iter().map(|f| f.name).collect();
    assert!(facts.contains(&"u_max"), "{facts:?}");
}

#[test]
fn tan_delta_is_the_ratio_of_the_moduli_it_is_printed_beside() {
    let report = stored(&execute(oscillatory()));
    let scene::Result::OscillatoryShear(r) = &report.result else { panic!("an oscillatory result") };
    let apparent = r.apparent.expect("fitted over a whole period");
    let corrected = r.corrected.expect("a unique correction at |q| about 0.3");
    // The inertia correction moves the moduli at this gap loading: the two tan δ differ.
    assert!((apparent.tan_delta / corrected.tan_delta - 1.0).abs() > 1e-3);
    for m in [apparent, corrected] {
        // The same division, so equal to the last bit.
        assert_eq!(m.tan_delta, m.g_loss / m.g_storage, "{m:?}");
    }
    let row = &report.result.readout().tables().moduli[0];
    assert!(row.corrected);
    assert_eq!((row.g_storage, row.g_loss), (Some(corrected.g_storage), Some(corrected.g_loss)));
    assert_eq!(row.tan_delta, Some(row.g_loss.unwrap() / row.g_storage.unwrap()));
    // The summary prints each tan δ under the name of its own moduli.
    let summary = report.result.readout().summary();
    let value = |name: &str| match summary.iter().find(|f| f.name == name).map(|f| &f.value) {
        Some(scene::Quantity::Number { value, .. }) => *value,
        other => panic!("{name}: {other:?}"),
    };
    assert_eq!(value("tan δ corrected"), value("G″ corrected") / value("G′ corrected"));
    assert_eq!(value("tan δ apparent"), value("G″ apparent") / value("G′ apparent"));
}

/// The stable dt of a spec (s), from its pre-flight.
fn stable_dt(v: &Value) -> f64 {
    run::check(&Spec::from_value(v.clone()).unwrap()).unwrap().dt
}

#[test]
fn a_users_dt_keeps_the_collapse_samples_and_side_views_on_the_run() {
    let mut v = collapse();
    v["run"]["dt"] = json!(0.5 * stable_dt(&v));
    let report = execute(v);
    assert_eq!(report.status, Status::Completed);
    let scene::Result::Collapse(r) = &report.result else { panic!("a collapse result") };
    let t_end = 5e-3;
    let last = r.snapshots.last().unwrap();
    // The last side view is the end of the run (to the rounding of steps × dt).
    assert!((last.t / t_end - 1.0).abs() < 1e-9, "last side view at {} s of {t_end} s", last.t);
    assert_eq!(r.snapshots.len(), 4);
    // The energy budget is sampled to the end of the run, at least 200 times.
    let end = r.energy.last().unwrap().t;
    assert!(r.energy.len() > 200 && (end / t_end - 1.0).abs() < 0.01, "{} samples to {end} s", r.energy.len());
}

#[test]
fn a_users_dt_keeps_the_pipe_average_to_its_samples() {
    let mut v = pipe();
    v["run"]["dt"] = json!(0.25 * stable_dt(&v));
    let report = execute(v);
    let scene::Result::Pipe(r) = &report.result else { panic!("a pipe result") };
    // 50 samples in the last fifth of the run's steps, at a stride rounded down to whole
    // steps; the window's edges may each take one sample more or less. A stride from the
    // stable dt's step count (a quarter of these) would sample every step.
    let window = 0.2 * report.steps as f64;
    let every = ((window as u64) / 50).max(1) as f64;
    let expected = window / every;
    assert!(
        every > 1.0 && (r.samples_averaged as f64 - expected).abs() <= 1.5,
        "{} samples, {expected} expected",
        r.samples_averaged
    );
}

#[test]
fn a_collapse_is_not_glued_to_its_box_unless_asked() {
    assert!(!Spec::from_value(collapse()).unwrap().fluid.elastic_walls);
    let mut v = collapse();
    v["fluid"]["elastic_walls"] = json!(true);
    assert!(Spec::from_value(v).unwrap().fluid.elastic_walls);
    assert!(Spec::from_value(pipe()).unwrap().fluid.elastic_walls, "a gel adheres to its pipe");
}

/// Whether `text` is a number to 4 significant digits in the `{:.3e}` form, e.g. `1.131e-5`.
fn four_digits(text: &str) -> bool {
    let Some((mantissa, exponent)) = text.split_once('e') else { return false };
    let digits = mantissa.trim_start_matches('-');
    digits.len() == 5
        && digits.as_bytes()[1] == b'.'
        && digits.replace('.', "").bytes().all(|b| b.is_ascii_digit())
        && exponent.trim_start_matches('-').parse::<u32>().is_ok()
}

#[test]
fn the_cli_prints_every_number_with_its_unit_to_four_digits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spec.json");
    std::fs::write(&path, oscillatory().to_string()).unwrap();
    let cli = |command: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args([command, path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let summary = cli("run");
    for (name, unit) in [("G′ apparent", "Pa"), ("G″ corrected", "Pa"), ("|η*| corrected", "Pa s"), ("μ", "Pa s")]
    {
        let line = summary
            .lines()
            .find(|l| l.starts_with(&format!("{name} = ")))
            .unwrap_or_else(|| panic!("{name}:\n{summary}"));
        let value = line[name.len() + 3..].strip_suffix(&format!(" {unit}")).unwrap_or_else(|| panic!("{line}"));
        assert!(four_digits(value), "{line}");
    }
    let line = summary.lines().find(|l| l.starts_with("tan δ apparent = ")).unwrap();
    assert!(four_digits(&line["tan δ apparent = ".len()..]), "{line}");
    let check = cli("check");
    let dt = check.lines().next().unwrap();
    let value =
        dt.strip_prefix("dt = ").and_then(|l| l.split_once(" s,")).map(|(v, _)| v).unwrap_or_else(|| panic!("{check}"));
    assert!(four_digits(value), "{check}");
}

#[test]
fn a_short_pipe_far_from_steady_flow_says_so_and_is_developing() {
    // νt/R² = 0.2: the start-up's wall takes well under the body force.
    let report = execute(pipe());
    assert_eq!(report.status, Status::Completed);
    let scene::Result::Pipe(r) = &report.result else { panic!("a pipe result") };
    let steady = &r.steady_state;
    assert!(!steady.reached && steady.value.unwrap() > steady.threshold, "{steady:?}");
    assert_eq!(r.regime, rheolab::analysis::regime::Regime::Developing);
    // ν = 1e-6 m²/s, t = 0.2 s, R = 1 mm (to the rounding of steps × dt).
    assert!((r.fourier_number - 0.2).abs() < 1e-9, "{}", r.fourier_number);
    // A start-up accelerates: Q grows, and the wall takes less than the body force.
    assert!(r.flow_rate_change.unwrap() > 0.0 && r.force_balance.unwrap() < 0.9, "{r:?}");
}

#[test]
fn a_pipe_run_until_steady_stops_once_the_wall_takes_the_body_force() {
    let mut v = pipe();
    v["run"] = json!({"t_end": 2.0, "until_steady": true});
    let report = execute(v);
    assert_eq!(report.status, Status::Completed);
    let scene::Result::Pipe(r) = &report.result else { panic!("a pipe result") };
    assert!(r.steady_state.reached, "{:?}", r.steady_state);
    // Steady within 2 % from νt/R² ≈ 0.6 on (the slowest mode's e^{−5.78 νt/R²}, and the
    // window's change of Q): it stops well before the cap at νt/R² = 2.
    assert!(r.fourier_number > 0.3 && r.fourier_number < 1.5, "stopped at νt/R² = {}", r.fourier_number);
    assert!((r.force_balance.unwrap() - 1.0).abs() <= r.steady_state.threshold);
    assert_ne!(r.regime, rheolab::analysis::regime::Regime::Developing);
}

#[test]
fn an_oscillatory_run_says_whether_its_last_two_periods_agree() {
    // One fitted period: nothing to compare it with.
    let report = execute(oscillatory());
    let scene::Result::OscillatoryShear(r) = &report.result else { panic!("an oscillatory result") };
    assert!(!r.steady_state.reached && r.steady_state.value.is_none(), "{:?}", r.steady_state);
    assert_eq!((r.periods_discarded, r.periods_fitted), (1, 1));
    // Two fitted periods of a Newtonian fluid at |q| ≈ 0.3: periodic after the first.
    let mut v = oscillatory();
    v["drive"]["periods"] = json!(3);
    let report = execute(v);
    let scene::Result::OscillatoryShear(r) = &report.result else { panic!("an oscillatory result") };
    assert!(r.steady_state.reached, "{:?}", r.steady_state);
    assert_eq!(r.periods_discarded + r.periods_fitted, 3);
}

#[test]
fn a_collapse_counts_its_bounces_and_reads_tau_only_from_a_plateau() {
    let report = execute(collapse());
    let scene::Result::Collapse(r) = &report.result else { panic!("a collapse result") };
    // 5 ms is a few free-fall times of a 1 mm column: still falling, no plateau, no τ.
    assert!(!r.steady_state.reached, "{:?}", r.steady_state);
    assert_eq!(r.tau_s, None);
    let facts: Vec<&str> = report.result.readout().summary().iter().map(|f| f.name).collect();
    assert!(facts.contains(&"potential-energy maxima") && facts.contains(&"steady state"), "{facts:?}");
}

#[test]
fn an_oscillatory_run_until_steady_goes_past_its_periods_only_as_far_as_it_must() {
    let mut v = oscillatory();
    let period = 2.0 * std::f64::consts::PI / 20.0;
    // Two periods with one discarded leave nothing to compare: it must run a third, and the
    // Newtonian response at |q| ≈ 0.3 is periodic by then, well before the cap of 6.
    v["run"] = json!({"until_steady": true, "t_end": 6.0 * period});
    let report = execute(v.clone());
    let scene::Result::OscillatoryShear(r) = &report.result else { panic!("an oscillatory result") };
    assert!(r.steady_state.reached, "{:?}", r.steady_state);
    let periods = r.periods_discarded + r.periods_fitted;
    assert!((3..6).contains(&periods), "{periods} periods run");
    // A cap shorter than drive.periods is refused, naming the field.
    v["run"]["t_end"] = json!(period);
    let e = Spec::from_value(v).expect_err("a cap below drive.periods").to_string();
    assert!(e.contains("run.t_end") && e.contains("drive.periods"), "{e}");
}
