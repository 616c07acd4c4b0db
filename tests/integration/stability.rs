//! The linear stability analysis in the pre-flight and the stabilisers in the engine: the
//! research box's pure SPH case breaks where the analysis says, and runs with the density
//! diffusion it advises; a stabiliser LAMMPS lacks is refused by the export by name.

use rheolab::analysis::linear_stability::Mode;
use rheolab::report::Status;
use rheolab::scene::run;
use rheolab::spec::Spec;
use serde_json::{json, Value};

/// The research box of the paper's oscillatory points (`cases/stability/sweep.json`) at
/// c = 40 m/s, μ = 1 Pa s (c h/ν = 390), for `periods` of ω = 31.4 rad/s.
fn fast_breaking(extra_fluid: Value, periods: u32) -> Spec {
    let mut fluid = json!({"rho0": 1000.0, "c": 40.0, "viscosity": {"model": "morris", "mu": 1.0}, "eps_cs": 0.0});
    for (k, v) in extra_fluid.as_object().unwrap() {
        fluid[k] = v.clone();
    }
    Spec::from_value(json!({
        "scene": "oscillatory_shear",
        "fluid": fluid,
        "lattice": {"kind": "fcc", "dl": 0.005},
        "geometry": {"gap": 0.12, "length_x": 0.03, "length_z": 0.02},
        "drive": {"strain_amplitude": 1e-4, "angular_frequency": 31.4, "periods": periods, "discard_periods": 0},
        "run": {"walls": "lammps"}
    }))
    .unwrap()
}

#[test]
fn the_analysis_predicts_the_break_up_and_the_density_diffusion_it_advises_lets_the_run_finish() {
    let spec = fast_breaking(json!({}), 1);
    let verdict = run::check(&spec).unwrap();
    let s = verdict.predicted.stability.clone().expect("the pre-flight analyses every spec");
    assert_eq!(s.mode, Mode::Integrator, "{s:?}");
    let predicted = s.time_to_break.unwrap();
    let advised = s.smallest_density_diffusion.expect("density diffusion removes the step's instability");
    let warning = verdict.warnings.iter().find(|w| w.contains("linear stability")).expect("a warning");
    assert!(warning.contains("Integrator") && warning.contains("fluid.density_diffusion"), "{warning}");

    let report = run::unattended(&spec).unwrap();
    assert_eq!(report.status, Status::Unstable);
    let measured = report.stability.unstable.as_ref().unwrap().time_s;
    // The criterion: within a factor of 2 (the sweep's c = 40 row: 0.084 s measured).
    assert!((0.5..=2.0).contains(&(measured / predicted)), "measured {measured} s, predicted {predicted} s");

    // δ at the advice, rounded up to two digits, holds the whole period (five times the break).
    let delta = (advised * 100.0).ceil() / 100.0;
    let stabilised = fast_breaking(json!({"density_diffusion": delta}), 1);
    let s = run::check(&stabilised).unwrap().predicted.stability.unwrap();
    assert_eq!((s.mode, s.time_to_break), (Mode::Stable, None));
    let report = run::unattended(&stabilised).unwrap();
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability.unstable);
    assert_eq!(report.spec["fluid"]["density_diffusion"], json!(delta), "a stabilised run reports what it used");
}

#[test]
fn stabilisers_are_checked_and_left_out_of_the_hash_when_off() {
    let base = fast_breaking(json!({}), 1);
    assert_eq!(
        fast_breaking(json!({"density_diffusion": 0.0, "background_pressure": 0.0}), 1).canonical_hash(),
        base.canonical_hash()
    );
    assert_ne!(fast_breaking(json!({"density_diffusion": 0.1}), 1).canonical_hash(), base.canonical_hash());
    let with_kernel = |kernel: &str| {
        let mut v = base.to_value();
        v["lattice"]["kernel"] = json!(kernel);
        Spec::from_value(v)
    };
    assert_eq!(with_kernel("lucy").unwrap().canonical_hash(), base.canonical_hash());
    assert_ne!(with_kernel("wendland_c2").unwrap().canonical_hash(), base.canonical_hash());
    let e = with_kernel("cubic").unwrap_err().to_string();
    assert!(e.contains("lattice.kernel") && e.contains("wendland_c2"), "{e}");
    for (field, value, allowed) in [("density_diffusion", 1.5, "≤ 1e0"), ("background_pressure", -1.0, "≥ 0e0")] {
        let mut v = base.to_value();
        v["fluid"][field] = json!(value);
        let e = Spec::from_value(v).unwrap_err().to_string();
        assert!(e.contains(&format!("fluid.{field}")) && e.contains(allowed), "{e}");
    }
}

#[test]
fn the_lammps_export_refuses_a_stabiliser_lammps_lacks_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (field, value) in [("density_diffusion", 0.1), ("background_pressure", 100.0)] {
        let spec = fast_breaking(json!({ field: value }), 1);
        let e = rheolab::lammps::export::export(&spec, dir.path(), 10, Some(10), u64::MAX).unwrap_err().to_string();
        assert!(e.contains(&format!("fluid.{field}")), "{e}");
    }
    let mut v = fast_breaking(json!({}), 1).to_value();
    v["lattice"]["kernel"] = json!("wendland_c2");
    let e = rheolab::lammps::export::export(&Spec::from_value(v).unwrap(), dir.path(), 10, Some(10), u64::MAX)
        .unwrap_err()
        .to_string();
    assert!(e.contains("lattice.kernel"), "{e}");
}

#[test]
fn the_default_step_is_the_largest_stable_one_where_that_costs_at_most_eight_times_the_steps() {
    // The research box at c = 10 m/s, μ = 1 Pa s (c h/ν = 97.5): both engines break it at
    // 0.48 s at 0.1 h/c; the analysis finds it stable at 0.22 of that.
    let spec = |run: Value| {
        Spec::from_value(json!({
            "scene": "oscillatory_shear",
            "fluid": {"rho0": 1000.0, "c": 10.0, "viscosity": {"model": "morris", "mu": 1.0}, "eps_cs": 0.0},
            "lattice": {"kind": "fcc", "dl": 0.005},
            "geometry": {"gap": 0.12, "length_x": 0.03, "length_z": 0.02},
            "drive": {"strain_amplitude": 1e-4, "angular_frequency": 2.0 * std::f64::consts::PI, "periods": 1, "discard_periods": 0},
            "run": run
        }))
        .unwrap()
    };
    let verdict = run::check(&spec(json!({"walls": "lammps"}))).unwrap();
    assert_eq!(verdict.limiting, "integrator", "{:?}", verdict.warnings);
    let acoustic = verdict.limits["acoustic"];
    assert!(verdict.dt < 0.3 * acoustic && verdict.dt >= acoustic / 8.0, "dt {} against {acoustic}", verdict.dt);
    assert!(verdict.warnings.iter().any(|w| w.contains("the largest the linear stability analysis finds stable")));
    let s = verdict.predicted.stability.unwrap();
    assert_eq!((s.mode, s.time_to_break), (Mode::Stable, None));
    // A dt the spec gives is kept, and the analysis warns of the break instead.
    let given = run::check(&spec(json!({"walls": "lammps", "dt": acoustic}))).unwrap();
    // Shrunk only to divide the period into whole steps (10,262 of them: by 4e-5 of itself).
    assert!(given.limiting == "acoustic" && given.dt <= acoustic && given.dt > 0.9999 * acoustic, "{}", given.dt);
    assert_eq!(given.predicted.stability.unwrap().mode, Mode::Integrator);
    // At c = 40 m/s the stable step is past the factor of 8: the limits' step and the advice.
    let far = run::check(&fast_breaking(json!({}), 1)).unwrap();
    assert_eq!(far.limiting, "acoustic");
}
