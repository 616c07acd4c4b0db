//! Steady shear between plates: the Newtonian case's viscosity against μ and the exact
//! start-up, bad drives refused by name, and a small sweep over `drive.shear_rate` served as a
//! flow curve with its fits, as JSON, CSV and a figure, with Cox–Merz beside it.

use std::time::Instant;

use crate::experiments::execute;
use crate::service::Server;
use rheolab::report::Status;
use rheolab::scene;
use rheolab::spec::Spec;
use serde_json::{json, Value};

fn newtonian_case() -> Value {
    serde_json::from_str(include_str!("../../cases/steady_shear_newtonian.json")).unwrap()
}

#[test]
fn a_newtonian_steady_shear_shows_its_viscosity_within_3_percent() {
    let started = Instant::now();
    let report = execute(newtonian_case());
    eprintln!("newtonian steady shear: {:.2} s, {} steps", started.elapsed().as_secs_f64(), report.steps);
    assert_eq!(report.status, Status::Completed);
    let scene::Result::SteadyShear(r) = &report.result else { panic!("{:?}", report.result) };
    let mu = 1e-3;
    let eta = r.viscosity.expect("a steady part");
    // 3 %: the accuracy issue 18 asks of the virtual rheometer on a Newtonian sample, at 4
    // lattice cells across the gap (the oscillatory check reaches about 1 % there).
    assert!((eta / mu - 1.0).abs() < 0.03, "η = {eta} Pa s against μ = {mu}: {r:?}");
    assert_eq!(r.shear_rate, 0.5);
    assert!(r.steady_state.reached && r.clean, "{:?}", r.steady_state);
    // The exact start-up rises monotonically to μγ̇: no overshoot.
    assert!(r.overshoot.is_none(), "{:?}", r.overshoot);
    let reference = report.reference.as_ref().expect("the Newtonian start-up series");
    // The same 3 %, against the series averaged over the same samples.
    assert!(reference.error < 0.03, "{reference:?}");
    assert!(r.normal_stress.is_some_and(f64::is_finite));
    assert!(!r.series.t.is_empty() && r.series.t.len() == r.series.stress.len());
}

#[test]
fn a_steady_shear_without_a_positive_rate_is_refused_by_name() {
    let mut v = newtonian_case();
    v["drive"]["shear_rate"] = json!(-2.0);
    let e = Spec::from_value(v.clone()).unwrap_err().to_string();
    assert!(e.contains("drive.shear_rate = -2") && e.contains("> 0"), "{e}");
    v["drive"] = json!({"shear_rate": 1.0, "strain_amplitude": 0.1});
    let e = Spec::from_value(v).unwrap_err().to_string();
    assert!(e.contains("strain_amplitude"), "{e}");
}

#[test]
fn a_shear_rate_sweep_is_served_as_a_flow_curve_with_its_fits() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    let mut base = newtonian_case();
    // Two diffusion times H²/ν: the Newtonian start-up is over at 0.7 of it.
    base["run"] = json!({"t_end": 2.0});
    let sweep = json!({"base": base, "axes": {"drive.shear_rate": {"log_from": 0.1, "log_to": 0.8, "points": 4}}});
    let started = Instant::now();
    let (status, created) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_i64().unwrap();
    // Cox–Merz beside it: an oscillation of the same water (ω = 1 rad/s, |q| = 1, corrected),
    // and one of a water twice as viscous, another material.
    let oscillation = |mu: f64| {
        let mut v = newtonian_case();
        v["scene"] = json!("oscillatory_shear");
        v["fluid"]["viscosity"]["mu"] = json!(mu);
        v["drive"] = json!({"strain_amplitude": 0.05, "angular_frequency": 1.0, "periods": 3, "discard_periods": 1});
        let (status, run) = server.post_json("/experiments", &v);
        assert_eq!(status, 201, "{run}");
        run["id"].as_i64().unwrap()
    };
    let (same, other) = (oscillation(1e-3), oscillation(2e-3));
    for run in [same, other] {
        server.wait(&format!("/runs/{run}"), |v| v["state"] == "completed");
    }
    let done = server.wait(&format!("/sweeps/{id}"), |v| v["state"] == "completed");
    eprintln!("4-point flow curve end to end: {:.2} s", started.elapsed().as_secs_f64());
    assert_eq!(done["counts"]["completed"], 4, "{done}");

    let curve = server.json(&format!("/sweeps/{id}/flow-curve"));
    let points = curve["points"].as_array().unwrap();
    assert_eq!(points.len(), 4, "{curve}");
    let rates: Vec<f64> = points.iter().map(|p| p["shear_rate"].as_f64().unwrap()).collect();
    assert!(rates.windows(2).all(|w| w[0] < w[1]) && (rates[0] - 0.1).abs() < 1e-12, "{rates:?}");
    assert!(points.iter().all(|p| p["steady"] == true), "{curve}");
    let fits = curve["fits"]["fits"].as_array().unwrap();
    let models: Vec<&str> = fits.iter().map(|f| f["model"].as_str().unwrap()).collect();
    assert_eq!(models, ["newtonian", "bingham", "herschel_bulkley"], "{curve}");
    let mu = &fits[0]["parameters"][0];
    // Every point within the scene's 3 % of μ, so is the fitted μ.
    assert!((mu["value"].as_f64().unwrap() / 1e-3 - 1.0).abs() < 0.03, "{mu}");
    assert!(mu["se"].as_f64().unwrap() > 0.0 && mu["unit"] == "Pa s", "{mu}");
    let cox_merz = curve["same_material"]["cox_merz"].as_array().unwrap();
    assert_eq!(cox_merz.len(), 1, "only the same water's oscillation: {curve}");
    assert_eq!(cox_merz[0]["run_id"], same);
    // Cox–Merz is exact for a Newtonian fluid: |η*| = η = μ, within the 3 % of both tests.
    let eta_star = cox_merz[0]["eta_complex_abs"].as_f64().unwrap();
    assert!((eta_star / 1e-3 - 1.0).abs() < 0.03 && cox_merz[0]["corrected"] == true, "{cox_merz:?}");
    assert_eq!(curve["same_material"]["pipe_yield"], json!([]));
    let carreau = &curve["fits"]["unfitted"][0];
    assert_eq!(carreau["model"], "carreau");
    assert!(carreau["reason"].as_str().unwrap().contains("needs at least 5 points"), "{carreau}");

    let (status, kind, csv) = server.get(&format!("/sweeps/{id}/flow-curve?format=csv"));
    assert_eq!(status, 200);
    assert!(kind.starts_with("text/csv"), "{kind}");
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    for unit in ["shear_rate (1/s)", "stress (Pa)", "viscosity (Pa s)", "normal_stress (Pa)"] {
        assert!(header.contains(unit), "{header}");
    }
    assert_eq!(lines.count(), 4);
    let (status, _, _) = server.get(&format!("/sweeps/{id}/flow-curve?format=xml"));
    assert_eq!(status, 400);
    let (status, kind, svg) = server.get(&format!("/sweeps/{id}/plots/flow-curve"));
    assert!(status == 200 && kind.starts_with("image/svg+xml"), "{status} {kind}");
    assert!(svg.contains("newtonian fit σ") && svg.contains("viscosity η (Pa s)"), "{svg}");
    assert!(svg.contains("|η*|(ω), Cox–Merz") && svg.contains(&format!("/run.html?id={same}")), "{svg}");
    let (status, _, _) = server.get("/sweeps/999/flow-curve");
    assert_eq!(status, 404);
}
