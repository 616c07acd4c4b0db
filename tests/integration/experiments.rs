//! Specs, verdicts and experiments end to end: bad input gets a message naming the field, the
//! value and the range; stiff and extreme cases get the verdict a user should get.

use proptest::prelude::*;
use rheolab::analysis::regime::Regime;
use rheolab::report::{Report, Status};
use rheolab::scene::run;
use rheolab::scene::{self, oscillatory_shear};
use rheolab::spec::Spec;
use rheolab::validate::run_quietly;
use serde_json::{json, Value};

fn shear(eps_cs: f64, mu: f64, c: f64, gamma0: f64, omega: f64) -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": c, "viscosity": {"model": "morris", "mu": mu}, "eps_cs": eps_cs},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": gamma0, "angular_frequency": omega, "periods": 3, "discard_periods": 1}
    })
}

/// The paper's pipe of figure 23 at c = 0.1 m/s (μ = 1e-3 Pa s, f = 0.5 m/s², R = 2 mm):
/// a Newtonian centre-line speed of 0.5 m/s, Mach 5.
pub fn papers_pipe() -> Value {
    json!({
        "scene": "pipe",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"radius": 2e-3, "length": 7.5e-4},
        "drive": {"body_force": 0.5},
        "run": {"t_end": 1.0}
    })
}

/// The paper's pipe pushed a hundred times harder (f = 50 m/s²): a run that ends unstable
/// within seconds, for the tests that store one. Measured: its lattice comes apart at step 160
/// (t = 0.078 s), where the paper's own body force takes 1,500 steps.
pub fn quickly_unstable_pipe() -> Value {
    let mut v = papers_pipe();
    v["drive"]["body_force"] = json!(50.0);
    v
}

/// The result of an oscillatory shear report.
fn shear_result(report: &Report) -> &oscillatory_shear::Result {
    match &report.result {
        scene::Result::OscillatoryShear(r) => r,
        other => panic!("an oscillatory result, not {}", other.scene()),
    }
}

fn errors(v: Value) -> String {
    Spec::from_value(v).expect_err("the spec is invalid").to_string()
}

/// Runs a valid spec quietly to its report.
pub(crate) fn execute(v: Value) -> Report {
    run_quietly(&Spec::from_value(v).expect("a valid spec"))
}

#[test]
fn bad_specs_name_the_field_the_value_and_the_range() {
    let mut v = shear(0.0, -1e-3, 1.0, 0.05, 1.0);
    let e = errors(v.clone());
    assert!(e.contains("fluid.viscosity.mu = -0.001") && e.contains("≥ 0"), "{e}");
    v["fluid"]["viscosity"]["mu"] = json!(1e-3);
    v["geometry"]["gap"] = json!(8e-4);
    let e = errors(v.clone());
    assert!(e.contains("geometry.gap = 0.0008") && e.contains("2 kernel supports"), "{e}");
    v["geometry"]["gap"] = json!(1e-3);
    v["lattice"]["dl"] = json!(2e-3);
    let e = errors(v.clone());
    assert!(e.contains("geometry.gap = 0.001") && e.contains("smaller than lattice.dl"), "{e}");
    v["lattice"]["dl"] = json!(2.5e-4);
    v["fluid"]["colour"] = json!("blue");
    let e = errors(v);
    assert!(e.contains("unknown field `colour`"), "{e}");
}

#[test]
fn every_deserialisation_error_names_the_dotted_field_and_the_value() {
    let plates = json!({"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4});
    let drive = json!({"strain_amplitude": 0.05, "angular_frequency": 2.0});
    let with = |path: &[&str], value: Value| {
        let mut v = json!({"scene": "oscillatory_shear", "geometry": plates, "drive": drive});
        let (last, parents) = path.split_last().unwrap();
        let mut node = &mut v;
        for key in parents {
            node = node.as_object_mut().unwrap().entry(key.to_string()).or_insert(json!({}));
        }
        node[*last] = value;
        v
    };
    // (spec, the field named, the value shown)
    let cases = [
        (with(&["fluid", "rho0"], json!("1000")), "fluid.rho0", "\"1000\""),
        (with(&["fluid", "colour"], json!("blue")), "fluid.colour", "\"blue\""),
        (with(&["lattice", "dl"], json!([1])), "lattice.dl", "[1]"),
        (with(&["run", "until_steady"], json!(1)), "run.until_steady", "1"),
        (with(&["fluid", "density_sum_every"], json!(-1)), "fluid.density_sum_every", "-1"),
        (with(&["run", "threads"], json!(1.5)), "run.threads", "1.5"),
        (with(&["geometry", "gap"], json!("wide")), "geometry.gap", "\"wide\""),
        (with(&["geometry", "height"], json!(1.0)), "geometry.height", "1.0"),
        (with(&["drive", "strain_amplitude"], json!(null)), "drive.strain_amplitude", "null"),
        (with(&["drive", "periods"], json!(-3)), "drive.periods", "-3"),
        (with(&["scene"], json!(7)), "scene", "7"),
    ];
    for (spec, field, value) in cases {
        let errors = Spec::from_value(spec.clone()).expect_err("the spec is invalid").0;
        let e = &errors[0];
        assert_eq!((e.field.as_str(), e.value.as_str()), (field, value), "{spec}: {errors:?}");
    }
    // A missing field is named inside its part, with the part as given.
    let mut v = with(&["scene"], json!("collapse"));
    v["geometry"] = json!({"shape": "prism", "width": 1e-3, "depth": 1e-3, "height": 1e-3});
    v["drive"] = json!({"gravity": 9.81});
    let e = &Spec::from_value(v).unwrap_err().0[0];
    assert_eq!(e.field, "geometry", "{e:?}");
    assert!(e.allowed.contains("missing field `box`"), "{e:?}");
    v = with(&["geometry", "box"], json!([1e-3, 1e-3]));
    v["scene"] = json!("collapse");
    v["geometry"] = json!({"shape": "prism", "width": 1e-3, "depth": 1e-3, "height": 1e-3, "box": [1e-2, 1e-2]});
    v["drive"] = json!({"gravity": 9.81});
    let e = &Spec::from_value(v).unwrap_err().0[0];
    assert_eq!((e.field.as_str(), e.value.as_str()), ("geometry.box", "[0.01,0.01]"), "{e:?}");
}

#[test]
fn periodic_lengths_are_checked_as_they_will_be_built() {
    // dL = 5e-4 m, h = 9.75e-4 m: 1.1e-3 m passes 1.1 h = 1.0725e-3 m but rounds down to two
    // cells, 1.0e-3 m, shorter than the cutoff plus the skin the neighbour lists need.
    let mut v = shear(0.0, 1e-3, 1.0, 0.05, 1.0);
    v["lattice"]["dl"] = json!(5e-4);
    v["geometry"] = json!({"gap": 2e-3, "length_x": 1.1e-3, "length_z": 1.1e-3});
    let errors = Spec::from_value(v.clone()).unwrap_err().0;
    let fields: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
    assert_eq!(fields, ["geometry.length_x", "geometry.length_z"], "{errors:?}");
    assert!(errors[0].allowed.contains("rounds to 1e-3"), "{errors:?}");
    // Three cells build.
    v["geometry"]["length_x"] = json!(1.5e-3);
    v["geometry"]["length_z"] = json!(1.5e-3);
    run::check(&Spec::from_value(v).unwrap()).unwrap();
    // The pipe's periodic length the same, at 1.1 h.
    let mut p = papers_pipe();
    p["lattice"]["dl"] = json!(5e-4);
    // 1.08e-3 m ≥ 1.1 h = 1.0725e-3 m, rounded to 1.0e-3 m.
    p["geometry"]["length"] = json!(1.08e-3);
    let e = Spec::from_value(p).unwrap_err().to_string();
    assert!(e.starts_with("geometry.length = ") && e.contains("rounds to"), "{e}");
}

#[test]
fn the_cli_exits_non_zero_on_a_bad_spec() {
    let dir = std::env::temp_dir().join(format!("rheolab-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.json");
    std::fs::write(&path, shear(0.0, 1e-3, -2.0, 0.05, 1.0).to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rheolab")).arg("check").arg(&path).output().unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("fluid.c = -2"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn defaults_are_the_papers_and_the_hash_is_canonical() {
    let spec = Spec::from_value(shear(1e-15, 1e-3, 0.1, 0.05, 2.0)).unwrap();
    let dl = 2.5e-4;
    assert_eq!(spec.lattice.h, 1.95 * dl);
    assert_eq!(spec.fluid.sigma, std::f64::consts::SQRT_2 * dl / 2.0);
    assert_eq!((spec.fluid.rc_cs, spec.fluid.rc_soft, spec.fluid.eps_soft), (dl, 0.955 * dl, 0.4 * 1e-15));
    assert!(spec.fluid.elastic_walls, "a rheometer sample is anchored to its plates");
    // The same spec written with its defaults spelled out, keys in another order and a
    // thread count hashes the same; a changed value does not.
    let mut explicit = spec.to_value();
    explicit["run"]["threads"] = json!(1);
    let again = Spec::from_value(explicit).unwrap();
    assert_eq!(again.canonical_hash(), spec.canonical_hash());
    let other = Spec::from_value(shear(1e-15, 1e-3, 0.1, 0.05, 2.5)).unwrap();
    assert_ne!(other.canonical_hash(), spec.canonical_hash());
}

#[test]
fn a_stiff_elastic_potential_sets_the_time_step() {
    let spec = Spec::from_value(shear(1e-6, 1e-3, 0.1, 0.05, 2.0)).unwrap();
    let verdict = run::check(&spec).unwrap();
    assert_eq!(verdict.limiting, "elastic", "{verdict:?}");
    assert!(verdict.dt < verdict.limits["acoustic"]);
    // A spec dt above the limit is an error unless forced.
    let mut v = shear(1e-6, 1e-3, 0.1, 0.05, 2.0);
    v["run"] = json!({"dt": 2.0 * verdict.dt});
    let e = run::check(&Spec::from_value(v.clone()).unwrap()).unwrap_err().to_string();
    assert!(e.contains("run.dt") && e.contains("elastic limit"), "{e}");
    v["run"]["force_dt"] = json!(true);
    let forced = run::check(&Spec::from_value(v).unwrap()).unwrap();
    assert!(forced.warnings.iter().any(|w| w.contains("forced")));
}

#[test]
fn the_papers_pipe_at_c_0_1_is_flagged_before_and_stopped_while_running() {
    let v = papers_pipe();
    let verdict = run::check(&Spec::from_value(v.clone()).unwrap()).unwrap();
    // u = f R²/(4ν) = 0.5 m/s against c = 0.1 m/s.
    assert!((verdict.mach - 5.0).abs() < 1e-9, "{}", verdict.mach);
    assert!(verdict.warnings.iter().any(|w| w.contains("fluid.c ≥ 5")), "{:?}", verdict.warnings);
    let report = execute(v);
    // Mach and density deviation are warnings now; measured: the flow reaches Mach 3.2 and a
    // density deviation of 0.28, and the lattice comes apart (particles clustering) at 0.74 s.
    assert_eq!(report.status, Status::Unstable);
    let why = report.stability.unstable.as_ref().unwrap();
    assert!(why.reason.contains("lattice come apart"), "{why:?}");
    assert!(why.time_s < 1.0);
    assert!(report.stability.warnings.iter().any(|w| w.contains("Mach number reached")), "{:?}", report.stability);
}

#[test]
fn a_tiny_viscosity_ends_in_a_clear_verdict() {
    let report = execute(shear(1e-15, 1e-6, 0.1, 0.05, 2.0));
    // Measured: the nearly inviscid slab rings, compresses by 25 % (an accuracy warning) and
    // its lattice comes apart (half the particles clustered) within two periods.
    assert_eq!(report.status, Status::Unstable);
    assert!(report.stability.unstable.as_ref().unwrap().reason.contains("lattice"), "{:?}", report.stability);
    assert!(report.stability.warnings.iter().any(|w| w.contains("density deviated")), "{:?}", report.stability);
    assert!(!shear_result(&report).clean);
}

/// The paper's collapse (section 5.3: c = 10 m/s, α = 0.8, ε_CS = 1e-4 J, a 0.5 × 0.5 × 0.9 m
/// prism in a 1 m box), at dL = 0.05 m, h = 0.105 m, for `t_end` (s).
fn papers_collapse(t_end: f64) -> Value {
    json!({
        "scene": "collapse",
        "fluid": {"rho0": 1000.0, "c": 10.0, "viscosity": {"model": "artificial", "alpha": 0.8}, "eps_cs": 1e-4},
        "lattice": {"kind": "fcc", "dl": 0.05, "h": 0.105},
        "geometry": {"shape": "prism", "width": 0.5, "depth": 0.5, "height": 0.9, "box": [1.0, 1.0, 1.0]},
        "drive": {"gravity": 9.81},
        "run": {"t_end": t_end}
    })
}

#[test]
fn the_papers_collapse_runs_on_with_a_density_warning() {
    // It used to stop as unstable at 0.27 s on a density deviation of 0.115, with the energy
    // conserved; LAMMPS runs it to 1.5 s (ρ max 1310). Measured here over 1.5 s: completed,
    // density deviation up to 0.308, energy drift −3.9e-6.
    let report = execute(papers_collapse(0.4));
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    assert!(report.stability.warnings.iter().any(|w| w.contains("density deviated")), "{:?}", report.stability);
    // A stable run conserves energy to round-off and O(dt²): 2e-5 in LAMMPS over 1.5 s; 1e-3
    // is fifty times that and still two hundred times below the stop at 0.2.
    let scene::Result::Collapse(result) = &report.result else { panic!("a collapse result") };
    let drift = result.energy_drift;
    assert!(drift.abs() < 1e-3, "{drift}");
}

#[test]
fn a_time_step_forced_past_its_limit_still_stops_as_unstable() {
    let mut v = papers_collapse(0.4);
    // Five times the acoustic limit of 1.05e-3 s.
    v["run"]["dt"] = json!(5.25e-3);
    v["run"]["force_dt"] = json!(true);
    let report = execute(v);
    // Measured: densities run away (deviation 1.35) at step 32. Before the per-step checks
    // this run grew to 23 GB in its neighbour grid and was killed by the kernel.
    assert_eq!(report.status, Status::Unstable);
    let why = report.stability.unstable.as_ref().unwrap();
    assert!(why.reason.contains("running away") || why.reason.contains("non-finite"), "{why:?}");
    assert!(why.step < 200, "{why:?}");
}

#[test]
fn a_strain_of_one_breaks_the_lattice_and_says_so() {
    let mut v = shear(1e-15, 1e-3, 0.1, 1.0, 4.0);
    // A 2 mm gap: the top plate travels 2 mm, eight lattice cells, each way.
    v["geometry"]["gap"] = json!(2e-3);
    let report = execute(v);
    assert_eq!(report.status, Status::Unstable, "{:?}", report.stability);
    let why = report.stability.unstable.as_ref().unwrap();
    assert!(why.reason.contains("lattice"), "{why:?}");
    // Moduli over a broken lattice are never reported as clean.
    assert!(!shear_result(&report).clean);
}

#[test]
fn a_small_strain_viscoelastic_slab_has_kelvin_voigt_moduli() {
    let report = execute(shear(1e-15, 1e-3, 0.1, 0.05, 2.0));
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    let r = shear_result(&report);
    let corrected = r.corrected.expect("a unique inertia correction at this gap loading");
    let (g1, g2) = (corrected.g_storage, corrected.g_loss);
    eprintln!("corrected G' = {g1:.4e} Pa, G'' = {g2:.4e} Pa");
    // `docs/validation.md` §4.8: G' ≈ the affine 27.7 ε/dL³ = 1.77e-3 Pa (LAMMPS measured 0.96–1.17 of
    // it) and G'' ≈ μω = 2e-3 Pa (0.91 of it with the dynamic-wall gap): within 30 %.
    assert!((g1 / 1.77e-3 - 1.0).abs() < 0.3, "G' = {g1}");
    assert!((g2 / 2e-3 - 1.0).abs() < 0.3, "G'' = {g2}");
    assert!(r.fit_r2.unwrap() > 0.99);
    assert!(r.clean);
}

#[test]
fn run_out_writes_the_report_and_vtk_snapshots_only_when_asked() {
    let dir = std::env::temp_dir().join(format!("rheolab-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut spec = json!({
        "scene": "channel",
        "fluid": {"rho0": 1000.0, "c": 0.02, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 1e-4},
        "geometry": {"gap": 1e-3, "length_x": 3e-4, "length_z": 3e-4},
        "drive": {"wall_velocity": 1e-3},
        "run": {"t_end": 0.02, "snapshot_every": 10}
    });
    let cli = |spec: &Value, out: &std::path::Path| {
        let path = dir.join("spec.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args(["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        let mut names: Vec<String> =
            std::fs::read_dir(out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        names.sort();
        names
    };
    let names = cli(&spec, &dir.join("with"));
    // 21 steps of dt = t_end/21 at the acoustic limit: snapshots at steps 0, 10, 20, VTK XML by
    // default, with their series.
    assert_eq!(
        names,
        ["report.json", "snapshot_00000.vtu", "snapshot_00001.vtu", "snapshot_00002.vtu", "snapshots.pvd"]
    );
    spec["run"]["snapshot_format"] = json!("vtk_legacy");
    let names = cli(&spec, &dir.join("legacy"));
    assert_eq!(names, ["report.json", "snapshot_00000.vtk", "snapshot_00001.vtk", "snapshot_00002.vtk"]);
    let vtk = std::fs::read_to_string(dir.join("legacy/snapshot_00001.vtk")).unwrap();
    for field in ["POINTS", "VECTORS velocity", "SCALARS density", "SCALARS kind", "SCALARS timeline"] {
        assert!(vtk.contains(field), "{field} missing");
    }
    let report: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("with/report.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "completed");
    spec["run"]["snapshot_every"] = Value::Null;
    assert_eq!(cli(&spec, &dir.join("without")), ["report.json"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_spec_too_large_for_memory_is_refused_before_anything_is_built() {
    let mut v = shear(0.0, 1e-3, 1.0, 0.05, 1.0);
    v["geometry"] = json!({"gap": 0.1, "length_x": 0.1, "length_z": 0.1});
    let e = errors(v);
    assert!(e.contains("geometry = about") && e.contains("particles"), "{e}");
}

#[test]
fn the_lattice_coming_apart_under_flow_is_reported_with_its_time() {
    // ε_CS = 1e-14 J at dL = 2.5e-4 m, μ = 1e-3 Pa s: LAMMPS reports the lattice coming apart
    // after about 1.3 s; this pipe's lattice clusters within its 3 s.
    let report = execute(json!({
        "scene": "pipe",
        "fluid": {"rho0": 1000.0, "c": 0.05, "viscosity": {"model": "morris", "mu": 1e-3}, "eps_cs": 1e-14},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"radius": 1.5e-3, "length": 7.5e-4},
        "drive": {"body_force": 0.01},
        "run": {"t_end": 3.0}
    }));
    assert_eq!(report.status, Status::Unstable);
    let why = report.stability.unstable.as_ref().unwrap();
    eprintln!("{why:?}");
    assert!(why.reason.contains("lattice come apart"), "{why:?}");
    assert!(why.time_s > 0.1 && why.time_s < 3.0);
    match &report.result {
        scene::Result::Pipe(r) => assert_eq!(r.regime, Regime::Unstable),
        other => panic!("a pipe result, not {}", other.scene()),
    }
}

/// A spec near the limits of every check: lengths from half a support to a few, on each
/// lattice, with and without the elastic pairs.
fn edge_spec() -> impl Strategy<Value = Value> {
    let lattice =
        (prop_oneof![Just("fcc"), Just("bcc"), Just("sc")], prop_oneof![Just(2.5e-4), Just(5e-4)], 1.0..3.0f64);
    let lengths = proptest::collection::vec(0.4..4.0f64, 6);
    (0..4usize, lattice, lengths, prop_oneof![Just(0.0), Just(1e-15)]).prop_map(|(scene, (kind, dl, hf), l, eps)| {
        let h = hf * dl;
        let (scene, geometry, drive) = match scene {
            0 => (
                "oscillatory_shear",
                json!({"gap": l[0] * h, "length_x": l[1] * h, "length_z": l[2] * h}),
                json!({"strain_amplitude": 0.05, "angular_frequency": 100.0, "periods": 1, "discard_periods": 0}),
            ),
            1 => (
                "channel",
                json!({"gap": l[0] * h, "length_x": l[1] * h, "length_z": l[2] * h}),
                json!({"body_force": 1.0}),
            ),
            2 => ("pipe", json!({"radius": l[0] * h, "length": l[1] * h}), json!({"body_force": 1.0})),
            _ => (
                "collapse",
                json!({"shape": if l[5] > 2.0 { "prism" } else { "cylinder" }, "width": l[0] * h, "depth": l[1] * h,
                       "height": l[2] * h, "box": [l[0] * h * (1.0 + l[3]), l[1] * h * (1.0 + l[4]), l[2] * h * 1.5]}),
                json!({"gravity": 9.81}),
            ),
        };
        json!({
            "scene": scene,
            "fluid": {"c": 1.0, "eps_cs": eps},
            "lattice": {"kind": kind, "dl": dl, "h": h},
            "geometry": geometry,
            "drive": drive,
            "run": if scene == "oscillatory_shear" { json!({}) } else { json!({"t_end": 1e-3}) }
        })
    })
}

proptest! {
    // 64 small builds, a few seconds: enough to cross every rounding edge of the checks.
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn every_spec_that_validates_passes_its_pre_flight_without_a_panic(v in edge_spec()) {
        if let Ok(spec) = Spec::from_value(v) {
            // An error (a dt over a limit) is an answer; a panic is the defect.
            let _ = run::check(&spec);
        }
    }
}

/// An elastic oscillatory spec given by its modulus G_el (Pa) instead of ε_CS.
fn shear_of_modulus(modulus: f64) -> Value {
    let mut v = shear(0.0, 1e-3, 1.0, 0.05, 2.0);
    v["fluid"].as_object_mut().unwrap().remove("eps_cs");
    v["fluid"]["modulus"] = json!(modulus);
    v
}

#[test]
fn a_modulus_sets_eps_cs_and_the_check_predicts_the_kelvin_voigt_moduli() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spec.json");
    std::fs::write(&path, shear_of_modulus(2e-3).to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["check", "--json"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let verdict: Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = &verdict["predicted"];
    // ε_CS from the modulus by the Born sum, and back by the same sum: the modulus asked for,
    // to the Born sum's second difference at a strain step of 1e-3, which keeps about ten
    // digits of the lattice energy (4e-10 seen).
    let g_storage = p["g_storage"].as_f64().unwrap();
    assert!((g_storage / 2e-3 - 1.0).abs() < 1e-9, "{p}");
    // G″ = ωμ = 2 rad/s × 1e-3 Pa s, exactly.
    assert_eq!(p["g_loss"].as_f64(), Some(2e-3), "{p}");
    // The strain amplitude 0.05 stays below the lattice's yield strain: no break-up.
    assert!(p["yield_strain"].as_f64().unwrap() > 0.05 && p["break_up_time"].is_null(), "{p}");
    // The same material at half the lattice constant takes an ε_CS eight times smaller.
    let eps = |v: Value| Spec::from_value(v).unwrap().fluid.eps_cs;
    let mut fine = shear_of_modulus(2e-3);
    fine["lattice"]["dl"] = json!(1.25e-4);
    // The lattice sums scale exactly with dL in binary (a halving): a few roundings.
    assert!((eps(shear_of_modulus(2e-3)) / eps(fine) / 8.0 - 1.0).abs() < 1e-12);
}

#[test]
fn a_modulus_and_an_eps_cs_together_are_refused_unless_they_agree() {
    let mut both = shear_of_modulus(2e-3);
    both["fluid"]["eps_cs"] = json!(1e-15);
    let e = errors(both);
    assert!(e.contains("fluid.eps_cs = ") && e.contains("not both") && e.contains("fluid.modulus"), "{e}");
    assert!(errors(shear_of_modulus(-1.0)).contains("fluid.modulus = -1"));
    // A normalised spec carries both, in agreement: it reads back as itself.
    let spec = Spec::from_value(shear_of_modulus(2e-3)).unwrap();
    let again = Spec::from_value(spec.to_value()).unwrap();
    assert_eq!(again.canonical_hash(), spec.canonical_hash());
}

#[test]
fn the_check_predicts_a_pipes_flow_rate_and_a_collapses_elastic_to_gravity_ratio() {
    let check = |v: Value| run::check(&Spec::from_value(v).unwrap()).unwrap().predicted;
    let mut pipe = papers_pipe();
    pipe["fluid"]["eps_cs"] = json!(1e-14);
    let p = check(pipe);
    // π R⁴ ρ f / (8μ) for R = 2 mm, ρ f = 500 Pa/m, μ = 1e-3 Pa s (a few roundings).
    let q = std::f64::consts::PI * 2e-3f64.powi(4) * 500.0 / 8e-3;
    assert!((p.newtonian_flow_rate.unwrap() / q - 1.0).abs() < 1e-14, "{p:?}");
    // Bn = 8 τ_y/(ρ f R) from the lattice's affine yield stress.
    assert!((p.bingham_number.unwrap() - 8.0 * p.yield_stress.unwrap() / (500.0 * 2e-3)).abs() < 1e-14);
    let collapse = json!({
        "scene": "collapse",
        "fluid": {"c": 2.0, "viscosity": {"model": "artificial", "alpha": 0.2}, "modulus": 5.0},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"shape": "prism", "width": 1e-3, "depth": 7.5e-4, "height": 1e-3, "box": [2e-3, 7.5e-4, 1.5e-3]},
        "drive": {"gravity": 9.81},
        "run": {"t_end": 5e-3}
    });
    let p = check(collapse);
    // G_el/(ρ g H) = 5 / (1000 × 9.81 × 1e-3), to the Born sum's ten digits (see above).
    assert!((p.elastic_to_gravity.unwrap() / (5.0 / 9.81) - 1.0).abs() < 1e-9, "{p:?}");
}

#[test]
fn the_effective_viscosity_table_is_what_a_channel_measures() {
    use rheolab::analysis::effective_viscosity::{self, fit_poiseuille};
    // The calibration of `analysis::effective_viscosity`: 10 FCC cells across the gap at
    // h = 1.95 dL, α = 1, f = 1e-3 m/s², c = 0.05 m/s, for about 1.5 H²/ν_eff.
    let dl = 1e-4;
    let v = json!({
        "scene": "channel",
        "fluid": {"rho0": 1000.0, "c": 0.05, "viscosity": {"model": "artificial", "alpha": 1.0}},
        "lattice": {"kind": "fcc", "dl": dl},
        "geometry": {"gap": 10.0 * dl, "length_x": 3.0 * dl, "length_z": 3.0 * dl},
        "drive": {"body_force": 1e-3},
        "run": {"t_end": 3.0}
    });
    let spec = Spec::from_value(v.clone()).unwrap();
    let nu_eq17 = spec.eq17_viscosity().unwrap() / 1000.0;
    let report = execute(v);
    let scene::Result::Channel(r) = &report.result else { panic!("a channel result") };
    let (y, u): (Vec<f64>, Vec<f64>) = r.profile.iter().map(|b| (b.y, b.u)).unzip();
    let offsets = (0..=60).map(|k| (k as f64 / 40.0 - 0.5) * dl);
    let fit = fit_poiseuille(&y, &u, r.t, r.gap, 1e-3, nu_eq17, offsets).unwrap();
    let measured = fit.nu / nu_eq17;
    let table = effective_viscosity::ratio(rheolab::model::LatticeKind::Fcc, 1.95, 1.0).unwrap();
    eprintln!(
        "μ_eff/μ_eq17 = {measured:.4} (table {table}), offset {:.3} dL, fit error {:.2e}",
        fit.offset / dl,
        fit.error
    );
    // The table's 0.484–0.486 came from repeated runs of this case; 1 % holds the offset grid
    // (dL/40) and the wall layout the fit absorbs.
    assert!((measured / table - 1.0).abs() < 0.01, "measured {measured}, table {table}");
    // And the run reports that μ, with eq. 17's beside it.
    assert_eq!(report.groups.mu_eq17, Some(nu_eq17 * 1000.0));
    assert!((report.groups.mu / (table * nu_eq17 * 1000.0) - 1.0).abs() < 1e-12);
}

#[test]
fn table_1s_bcc_cutoffs_beyond_h_are_accepted_where_the_periodic_lengths_hold_them() {
    let dl = 2.5e-4;
    let mut v = shear(1e-15, 1e-3, 1.0, 0.05, 2.0);
    v["lattice"] = json!({"kind": "bcc", "dl": dl});
    v["fluid"]["rc_cs"] = json!(2.1 * dl);
    v["geometry"] = json!({"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4});
    let spec = Spec::from_value(v.clone()).expect("rc_CS = 2.1 dL, beyond h = 1.95 dL");
    assert!(spec.fluid.rc_soft > spec.lattice.h);
    run::check(&spec).expect("the lists reach the elastic cutoff");
    // 2 cells (5e-4 m) hold h and its skin but not rc_Soft = 2.205 dL and the skin.
    v["geometry"]["length_x"] = json!(5e-4);
    let e = errors(v);
    assert!(e.contains("geometry.length_x = 0.0005") && e.contains("elastic cutoff"), "{e}");
}

#[test]
fn density_summation_is_chosen_in_the_spec() {
    let mut v = shear(0.0, 1e-3, 1.0, 0.05, 2.0);
    let model = |v: &Value| rheolab::scene::setup::model(&Spec::from_value(v.clone()).unwrap(), [0.0; 3]);
    assert_eq!(model(&v).density_sum_every, 0);
    v["fluid"]["density_sum_every"] = json!(10);
    assert_eq!(model(&v).density_sum_every, 10);
}

#[test]
fn a_pipe_shorter_than_its_development_time_expects_the_mach_of_its_free_acceleration() {
    // R²/(4ν) = 1 s for the paper's pipe: a run of 0.01 s reaches at most f t = 5e-3 m/s.
    let mut v = papers_pipe();
    v["run"]["t_end"] = json!(0.01);
    let mach = run::check(&Spec::from_value(v).unwrap()).unwrap().mach;
    // 0.5 m/s² × 0.01 s / 0.1 m/s, a few roundings.
    assert!((mach - 0.05).abs() < 1e-15, "{mach}");
}
