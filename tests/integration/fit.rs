//! Model fits and measured datasets: `rheolab fit` on a synthetic table, `GET
//! /sweeps/{id}/fit`, `POST /datasets` (a TRIOS-style export) and the moduli figure's overlays.

use std::process::Command;

use rand::{Rng, SeedableRng};
use serde_json::{json, Value};

use crate::service::{answer, tiny, Server};

/// A Zener table (G_e = 15 Pa, G_1 = 120 Pa, τ = 0.8 s) at 5 points a decade from 0.01 to
/// 100 rad/s with 1 % Gaussian noise (seeded), as a bare CSV with its columns out of order.
fn zener_csv() -> String {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    let mut noise = move || {
        let (u, v): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        1.0 + 0.01 * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let mut csv = String::from("G'' (Pa),omega (rad/s),note,G' (Pa)\n");
    for k in 0..=20 {
        let w = 10f64.powf(-2.0 + 0.2 * f64::from(k));
        let x = w * 0.8;
        let (g1, g2) = (15.0 + 120.0 * x * x / (1.0 + x * x), 120.0 * x / (1.0 + x * x));
        csv.push_str(&format!("{},{w},ignored,{}\n", g2 * noise(), g1 * noise()));
    }
    csv
}

#[test]
fn rheolab_fit_recovers_a_noisy_zener_table_within_3_percent() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("zener.csv");
    std::fs::write(&path, zener_csv()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["fit", path.to_str().unwrap(), "--model", "zener", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fit: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(fit["points"], 21);
    for (p, truth) in fit["parameters"].as_array().unwrap().iter().zip([15.0, 120.0, 0.8]) {
        let (value, se) = (p["value"].as_f64().unwrap(), p["standard_error"].as_f64().unwrap());
        // The bar, 3 %, and 4 standard errors (a 4σ miss has odds below 1e-4).
        assert!((value - truth).abs() < 0.03 * truth && (value - truth).abs() < 4.0 * se, "{p}");
    }
    let bad = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["fit", path.to_str().unwrap(), "--model", "voigt"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("allowed: maxwell"), "{bad:?}");
}

/// A TRIOS-style export (tab-separated, a preamble, the units in a row under the header, f in
/// Hz and strain in %).
const TRIOS: &str = "Filename\tgel_1\nInstrument name\t5333-0052\n[step]\nFrequency sweep - 1\n\
    Frequency\tOscillation strain\tStorage modulus\tLoss modulus\tTemperature\n\
    Hz\t%\tPa\tPa\t°C\n\
    0.1\t1\t0.02\t0.004\t25\n0.5\t1\t0.025\t0.01\t25\n2\t1\t0.03\t0.03\t25\n";

fn post_as(server: &Server, path: &str, content_type: &str, body: &str) -> (u16, Value) {
    let url = format!("{}{path}", server.base);
    let request = server.agent.post(&url).header("Content-Type", content_type);
    let (status, _, text) = answer("POST", &url, request.send(body).unwrap());
    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
}

#[test]
fn a_sweep_is_fitted_and_a_trios_dataset_appears_on_its_moduli_figure() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    let sweep = json!({"base": tiny(2, 0.05), "axes": {"drive.angular_frequency": [4.0, 8.0, 16.0]}});
    let (status, created) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_i64().unwrap();

    // Measured data in while the sweep runs: a TRIOS export as text/csv, a bare table as JSON.
    let (status, trios) = post_as(&server, "/datasets?name=gel%201", "text/csv", TRIOS);
    assert_eq!((status, trios["points"].as_u64()), (201, Some(3)), "{trios}");
    let bare = json!({"name": "bare", "csv": "omega (rad/s),G' (Pa),G'' (Pa)\n1,2,3\n"});
    assert_eq!(server.post_json("/datasets", &bare).0, 201);
    let list = server.json("/datasets");
    let names: Vec<&str> = list["datasets"].as_array().unwrap().iter().map(|d| d["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["bare", "gel 1"]);
    let gel = server.json(&format!("/datasets/{}", trios["id"]));
    let first = &gel["points"][0];
    // 0.1 Hz is 2π·0.1 rad/s and 1 % a strain of 0.01, to round-off.
    assert!((first["omega"].as_f64().unwrap() - 0.2 * std::f64::consts::PI).abs() < 1e-15, "{gel}");
    assert!((first["gamma0"].as_f64().unwrap() - 0.01).abs() < 1e-17, "{gel}");

    // Bad files and requests, each naming what is wrong.
    let (status, p) = post_as(&server, "/datasets?name=x", "text/csv", &TRIOS.replace("0.025", "0,0,25"));
    assert_eq!(status, 422, "{p}");
    assert_eq!(p["field"], "csv row 8, column Storage modulus", "{p}");
    let (status, p) = post_as(&server, "/datasets", "text/csv", TRIOS);
    assert_eq!((status, p["field"].as_str()), (422, Some("name")), "{p}");
    let (status, p) = post_as(&server, "/datasets?name=x", "text/plain", TRIOS);
    assert_eq!((status, p["allowed"].as_str()), (415, Some("application/json or text/csv")), "{p}");
    let (status, p) = server.post_json("/datasets", &json!({"name": " ", "csv": TRIOS}));
    assert_eq!((status, p["field"].as_str()), (422, Some("name")), "{p}");

    server.wait(&format!("/sweeps/{id}"), |v| v["state"] == "completed");
    let table = server.json(&format!("/sweeps/{id}/moduli"));
    let points: Vec<rheolab::analysis::fit::Point> = table["moduli"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["clean"] == true)
        .map(|r| rheolab::analysis::fit::Point {
            omega: r["omega"].as_f64().unwrap(),
            g_storage: r["g_storage"].as_f64().unwrap(),
            g_loss: r["g_loss"].as_f64().unwrap(),
        })
        .collect();
    assert_eq!(points.len(), 3, "{table}");
    let fit = server.json(&format!("/sweeps/{id}/fit?model=kelvin_voigt"));
    // The endpoint fits the clean rows of the table: the same answer as the library's fit.
    let expected = rheolab::analysis::fit::fit(rheolab::analysis::models::Model::KelvinVoigt, &points).unwrap();
    assert_eq!(fit, serde_json::to_value(&expected).unwrap());
    let (status, _, body) = server.get(&format!("/sweeps/{id}/fit?model=voigt"));
    let p: Value = serde_json::from_str(&body).unwrap();
    assert_eq!((status, p["field"].as_str(), p["value"].as_str()), (400, Some("model"), Some("voigt")), "{p}");
    assert!(p["allowed"].as_str().unwrap().contains("kelvin_voigt"), "{p}");

    let path = format!("/sweeps/{id}/plots/moduli?dataset={}&fit=kelvin_voigt", trios["id"]);
    let (status, kind, svg) = server.get_with(&path, "image/svg+xml");
    assert_eq!((status, kind.as_str()), (200, "image/svg+xml"), "{svg}");
    for series in ["gel 1 G′ (measured)", "gel 1 G″ (measured)", "kelvin_voigt fit G′", "kelvin_voigt fit G″"] {
        assert!(svg.contains(series), "{series} missing: {svg}");
    }
    assert_eq!(server.get(&format!("/sweeps/{id}/plots/moduli?dataset=999")).0, 404);
}
