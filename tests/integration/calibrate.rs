//! Inverse calibration: `rheolab calibrate` on a moduli table rheolab made from known
//! parameters.

use std::process::Command;
use std::time::Instant;

use rheolab::scene::run;
use rheolab::spec::Spec;
use rheolab::table::Modulus;
use serde_json::{json, Value};

/// The true material: G_el = 1 Pa, μ = 0.05 Pa s.
const MODULUS: f64 = 1.0;
const MU: f64 = 0.05;
/// The measured frequencies (rad/s).
const OMEGAS: [f64; 2] = [16.0, 32.0];

/// A small oscillatory cell (288 particles, 4 cells of gap, one period fitted from the start:
/// the table is made by the same runs, so their start-up is in both) of a material of modulus
/// `modulus` (Pa) and Morris viscosity `mu` (Pa s). The gap loading ρωH²/μ stays below 0.7,
/// where the inertia correction has a unique answer.
pub(crate) fn cell(modulus: f64, mu: f64) -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": mu}, "modulus": modulus},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": 0.05, "angular_frequency": 16.0, "periods": 1, "discard_periods": 0}
    })
}

/// rheolab's own moduli table (the header and rows of `GET /sweeps/{id}/moduli?format=csv`)
/// of the true material at [`OMEGAS`].
pub(crate) fn measured_csv() -> String {
    let mut out = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    out.write_record(Modulus::CSV_HEADER).unwrap();
    for w in OMEGAS {
        let mut spec = cell(MODULUS, MU);
        spec["drive"]["angular_frequency"] = json!(w);
        let report = run::unattended(&Spec::from_value(spec).unwrap()).unwrap();
        for row in report.result.readout().tables().moduli {
            out.serialize(row).unwrap();
        }
    }
    String::from_utf8(out.into_inner().unwrap()).unwrap()
}

#[test]
fn calibrate_recovers_the_modulus_and_viscosity_a_table_was_made_with() {
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("measured.csv");
    std::fs::write(&table, measured_csv()).unwrap();
    // Off by a factor 2 each way.
    let base = dir.path().join("base.json");
    std::fs::write(&base, cell(2.0 * MODULUS, 0.5 * MU).to_string()).unwrap();
    // 15 evaluations of 2 runs: 13 of the search, 2 of the Jacobian.
    let budget = 30;
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["calibrate", table.to_str().unwrap(), "--base", base.to_str().unwrap(), "--json"])
        .args(["--budget", &budget.to_string(), "--out", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let result: Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = result["runs"].as_u64().unwrap();
    assert!(runs <= budget && result["done"] == true, "{result}");
    let parameters = result["parameters"].as_array().unwrap();
    for (p, (path, truth)) in parameters.iter().zip([("fluid.modulus", MODULUS), ("fluid.viscosity.mu", MU)]) {
        assert_eq!(p["path"], path);
        let value = p["value"].as_f64().unwrap();
        // The bar: within 10 % of the parameters the table was made with.
        assert!((value / truth - 1.0).abs() < 0.10, "{p}\n{result:#}");
        assert!(p["standard_error"].as_f64().is_some_and(|s| s > 0.0), "{p}");
    }
    assert_eq!(result["overlay"].as_array().unwrap().len(), OMEGAS.len());
    // The start (the base scaled by a Kelvin–Voigt fit over the predicted moduli) is near the
    // answer already; the search must still improve on it: a tenth of its misfit, about a
    // third of its RMS log residual.
    let start = result["history"][0]["misfit"].as_f64().unwrap();
    assert!(result["misfit"].as_f64().unwrap() < 0.1 * start, "{result:#}");
    let svg = std::fs::read_to_string(dir.path().join("calibration.svg")).unwrap();
    assert!(svg.contains("(measured)"), "the figure draws the measured table");
    eprintln!("calibration: {runs} runs, {:.1} s in all", started.elapsed().as_secs_f64());
}

#[test]
fn calibrate_refuses_a_base_it_cannot_calibrate_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("m.csv");
    std::fs::write(&table, "omega (rad/s),G' (Pa),G'' (Pa)\n1,1,0.1\n2,1,0.2\n").unwrap();
    let base = dir.path().join("base.json");
    let mut viscous = cell(MODULUS, MU);
    viscous["fluid"].as_object_mut().unwrap().remove("modulus");
    for (spec, budget, says) in [
        (viscous, "45", "fluid.eps_cs"),
        (cell(MODULUS, MU), "3", "budget"),
        (json!({"scene": "channel"}), "45", "base."),
    ] {
        std::fs::write(&base, spec.to_string()).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args(["calibrate", table.to_str().unwrap(), "--base", base.to_str().unwrap(), "--budget", budget])
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains(says), "{}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn a_calibration_in_the_service_runs_as_named_sweeps_and_reuses_their_runs() {
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let server = crate::service::Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    let table = json!({"name": "made by rheolab", "csv": measured_csv()});
    let (status, dataset) = server.post_json("/datasets", &table);
    assert_eq!(status, 201, "{dataset}");
    let dataset = dataset["id"].as_i64().unwrap();
    // The least budget of two parameters: a first simplex of 3 evaluations and a Jacobian of 2.
    let request = json!({"name": "gel", "dataset": dataset, "base": cell(2.0 * MODULUS, 0.5 * MU), "budget": 10});
    let (status, created) = server.post_json("/calibrations", &request);
    assert_eq!(status, 201, "{created}");
    let path = format!("/calibrations/{}", created["id"]);
    let done = server.wait(&path, |v| v["state"] != "running");
    assert_eq!(done["state"], "completed", "{done:#}");
    let result = &done["result"];
    assert_eq!((result["evaluations"].as_u64(), result["runs"].as_u64()), (Some(5), Some(10)), "{result}");
    assert!(
        result["parameters"].as_array().unwrap().iter().all(|p| p["standard_error"].as_f64().is_some()),
        "{result}"
    );
    assert_eq!(done["progress"], 1.0);
    // Every evaluation is an ordinary sweep, named after the calibration.
    let sweeps = done["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 5);
    let first = server.json(&format!("/sweeps/{}", sweeps[0]));
    assert_eq!(first["name"], "gel: evaluation 1", "{first}");
    // The overlay figure: the best evaluation's moduli with the dataset over them.
    let figure = done["figure"].as_str().unwrap().strip_prefix("/api/v1").unwrap().to_string();
    let (status, _, svg) = server.get_with(&figure, "image/svg+xml");
    assert!(status == 200 && svg.contains("made by rheolab G′ (measured)"), "{status} {figure}");
    // The same request again is answered from the stored runs: the same search, no new simulation.
    let (_, again) = server.post_json("/calibrations", &request);
    let again = server.wait(&format!("/calibrations/{}", again["id"]), |v| v["state"] != "running");
    assert_eq!(again["result"]["parameters"], result["parameters"]);
    for sweep in again["sweeps"].as_array().unwrap() {
        let runs = server.json(&format!("/runs?sweep={sweep}"));
        assert!(runs["runs"].as_array().unwrap().iter().all(|r| r["cached_from"].is_i64()), "{runs}");
    }
    let listed = server.json("/calibrations");
    assert_eq!(listed["calibrations"].as_array().unwrap().len(), 2);
    // A bad request names its field.
    let (status, bad) =
        server.post_json("/calibrations", &json!({"dataset": dataset, "base": cell(1.0, 0.05), "budget": 2}));
    assert_eq!((status, bad["field"].as_str()), (422, Some("budget")), "{bad}");
    let (status, bad) = server.post_json("/calibrations", &json!({"dataset": 999, "base": cell(1.0, 0.05)}));
    assert_eq!((status, bad["field"].as_str()), (422, Some("dataset")), "{bad}");
    eprintln!("service calibration: {:.1} s in all", started.elapsed().as_secs_f64());
}
