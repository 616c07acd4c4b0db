//! The dashboard in a real browser: Debian's chromium driven by npm `playwright-core`
//! (`tests/dashboard/dashboard.mjs`) against the real server holding a finished sweep,
//! finished pipe and collapse runs and water's oscillatory run. Screenshots go to
//! `target/dashboard-screenshots/`.

use std::path::Path;
use std::process::Command;

use serde_json::{json, Value};

use crate::service::{ended, tiny, Server};

#[test]
fn dashboard_pages_render_their_plots_in_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join("tests/dashboard/dashboard.mjs");
    assert!(
        root.join("tests/dashboard/node_modules/playwright-core").is_dir(),
        "playwright-core is missing: run `npm ci --prefix tests/dashboard` (.ci/run does), and install Debian's chromium"
    );
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    // μ = 10 mPa s keeps the gap loading below 1, so the moduli come out positive.
    let mut base = tiny(2, 0.01);
    base["fluid"]["viscosity"]["mu"] = json!(1e-2);
    let sweep = json!({"base": base, "axes": {"drive.strain_amplitude": [0.01, 0.1, 1.0]}});
    let (status, created) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 201, "{created}");
    let sweep_id = created["id"].as_i64().unwrap();
    let osc = created["runs"][0].as_i64().unwrap();
    // A pipe run stopped by its monitor within seconds, and a short collapse.
    let (_, pipe) = server.post_json("/experiments", &crate::experiments::quickly_unstable_pipe());
    let mut collapse: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("cases/fluid_collapse.json")).unwrap()).unwrap();
    collapse["run"]["t_end"] = json!(0.01);
    let (_, collapse) = server.post_json("/experiments", &collapse);
    // Water's oscillatory run: its G′ (e1) is within its error of zero, so no e3/e1 is shown.
    let water: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("cases/newtonian_oscillatory.json")).unwrap()).unwrap();
    let (_, water) = server.post_json("/experiments", &water);
    // Water in a Lees–Edwards box at ω = 40 rad/s (the bulk tests' Newtonian box): its run
    // page shows the tensor figure and the box's facts.
    let bulk = json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3}, "eps_cs": 0.0},
        "lattice": {"kind": "fcc", "dl": 5e-5},
        "geometry": {"kind": "lees_edwards", "length_x": 3e-4, "length_y": 6e-4, "length_z": 2e-4},
        "drive": {"strain_amplitude": 0.01, "angular_frequency": 40.0, "periods": 2, "discard_periods": 1}
    });
    let (status, bulk) = server.post_json("/experiments", &bulk);
    assert_eq!(status, 201, "{bulk}");
    let (pipe, collapse) = (pipe["id"].as_i64().unwrap(), collapse["id"].as_i64().unwrap());
    let (water, bulk) = (water["id"].as_i64().unwrap(), bulk["id"].as_i64().unwrap());
    server.wait(&format!("/sweeps/{sweep_id}"), |v| v["state"] == "completed");
    for run in [pipe, collapse, water, bulk] {
        server.wait(&format!("/runs/{run}"), ended);
    }
    // A measured table for the calibration page: two points near the small cell's moduli.
    let table = json!({"name": "two points", "csv": "omega (rad/s),G' (Pa),G'' (Pa)\n8,1.0,0.6\n16,1.1,0.9\n"});
    let (status, dataset) = server.post_json("/datasets", &table);
    assert_eq!(status, 201, "{dataset}");
    let site = server.base.trim_end_matches("/api/v1").to_string();
    let out = root.join("target/dashboard-screenshots");
    let output = Command::new("node")
        .arg(&script)
        .args([&site, out.to_str().unwrap()])
        .args([sweep_id, osc, pipe, collapse, water, bulk].map(|n| n.to_string()))
        .output()
        .expect("node runs (Node.js is on the rust machine image)");
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "the browser checks failed:\n{stdout}\n{stderr}");
    let seen: Value = serde_json::from_str(stdout.lines().last().unwrap_or("")).unwrap();
    eprintln!("dashboard: {seen}\nscreenshots in {}", out.display());
    assert_eq!(seen["foreign"], json!([]), "no request left localhost");
    assert_eq!(seen["pages"]["sweep"]["rows"], 3);
    // The form shows the linear stability analysis of the base point before submission.
    let stability = seen["pages"]["form"]["stability"].as_str().unwrap_or("");
    assert!(stability == "stable" || stability.contains(" mode, λ = "), "{stability}");
    for page in [
        "list",
        "sweep",
        "run-oscillatory",
        "run-pipe",
        "run-collapse",
        "run-water",
        "run-bulk",
        "form",
        "calibration",
        "paper",
        "doc",
    ] {
        assert!(out.join(format!("{page}.png")).is_file(), "screenshot {page}");
    }
}
