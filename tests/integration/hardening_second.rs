//! The second hardening pass (issue 41): each test is a request, or a few, that took the
//! service down, did work twice or answered wrongly before, answered now as documented.

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use crate::service::{ended, tiny, Server};

/// The resident memory (bytes) of process `pid`, from `/proc`.
pub(crate) fn resident_bytes(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let kb = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches(" kB").trim().parse().ok());
    kb.unwrap_or(0) * 1024
}

/// A figure (or any GET) the server must answer, whatever it is, within `FIGURE_BUDGET`
/// and without a 5xx: (status, body).
pub(crate) fn answered_in_budget(server: &Server, path: &str) -> (u16, String) {
    let asked = Instant::now();
    let (status, _, body) = server.get_with(path, "image/svg+xml, application/json");
    assert!(asked.elapsed() < FIGURE_BUDGET, "GET {path} took {:?}", asked.elapsed());
    assert!(status < 500, "GET {path}: {status} {body}");
    (status, body)
}

/// The time a figure may take: the largest figure the point cap allows renders in some tens
/// of milliseconds; 10 s leaves room for a loaded 2-core CI machine and is a third of the
/// request timeout the runaway answers ran past.
pub(crate) const FIGURE_BUDGET: Duration = Duration::from_secs(10);

/// The server's resident memory may grow this much over a test's requests: the figures are
/// capped near 10 MB each and the store's caches are small; the runaway answers grew by
/// 90 MB/s (and one asked for 32 GB at once).
pub(crate) const MEMORY_BUDGET: u64 = 400 << 20;

#[test]
fn figures_over_extreme_numbers_answer_within_their_budget_and_the_server_stays_up() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(&dir.path().join("r.db"), &["--workers", "1"]);
    let pid = server.child.as_ref().unwrap().id();
    // A lab holding an oscillatory run of the material, and a sweep of oscillatory points
    // of it (no steady-shear point): its flow curve has only the run beside it.
    let (status, run) = server.post_json("/experiments", &tiny(2, 0.01));
    assert_eq!(status, 201, "{run}");
    let (status, sweep) =
        server.post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.02]}}));
    assert_eq!(status, 201, "{sweep}");
    let sweep = sweep["id"].as_i64().unwrap();
    server.wait(&format!("/sweeps/{sweep}"), |v| v["state"] == "completed");
    let before = resident_bytes(pid);
    let (status, svg) = answered_in_budget(&server, &format!("/sweeps/{sweep}/plots/flow-curve"));
    assert_eq!(status, 200, "{svg}");
    assert!(svg.starts_with("<svg") && svg.contains("data-plot=\"flow-curve\""), "{svg}");

    // Datasets over f64's extremes and over no span at all, overlaid on the moduli figure.
    for csv in [
        "omega (rad/s),G' (Pa),G'' (Pa)\n1e-300,1,2\n1e300,3,4\n",
        "omega (rad/s),G' (Pa),G'' (Pa)\n5e-324,1e-300,1e300\n1.7976931348623157e308,1e-300,1e300\n",
        "omega (rad/s),G' (Pa),G'' (Pa)\n2,5,5\n2,5,5\n",
    ] {
        let (status, created) = server.post_json("/datasets", &json!({"name": "extreme", "csv": csv}));
        assert_eq!(status, 201, "{csv}: {created}");
        let id = created["id"].as_i64().unwrap();
        for against in ["omega", "gamma0"] {
            let (status, svg) =
                answered_in_budget(&server, &format!("/sweeps/{sweep}/plots/moduli?dataset={id}&against={against}"));
            assert_eq!(status, 200, "{svg}");
            let ticks = svg.matches("class=\"tick-x\"").count();
            assert!(ticks <= 12, "{ticks} ticks: {svg}");
        }
    }
    let (_, svg) = answered_in_budget(&server, &format!("/sweeps/{sweep}/plots/moduli?dataset=1&against=omega"));
    assert!(svg.contains("a tick every"), "600 decades are ticked sparsely, and the figure says so: {svg}");
    let grown = resident_bytes(pid).saturating_sub(before);
    assert!(grown < MEMORY_BUDGET, "the server grew by {} MB", grown >> 20);
    assert_eq!(server.get("/health").0, 200);
}

#[test]
fn specs_whose_numbers_underflow_the_physics_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let tiny_number = 5e-324;
    let cases: [(&str, &str, f64); 6] = [
        ("fluid", "viscosity", tiny_number),
        ("fluid", "viscosity", 1e-300),
        ("fluid", "eps_cs", tiny_number),
        ("fluid", "eps_cs", 1e-300),
        ("drive", "strain_amplitude", tiny_number),
        ("drive", "strain_amplitude", 1e-13),
    ];
    for (part, key, value) in cases {
        let mut spec = tiny(2, 0.01);
        let field = if key == "viscosity" {
            spec["fluid"]["viscosity"]["mu"] = json!(value);
            "fluid.viscosity.mu".to_string()
        } else {
            spec[part][key] = json!(value);
            format!("{part}.{key}")
        };
        let (status, problem) = server.post_json("/experiments", &spec);
        assert_eq!(status, 422, "{field} = {value:e}: {problem}");
        assert_eq!(problem["field"], field.as_str(), "{problem}");
        assert!(problem["allowed"].as_str().unwrap().contains('≥'), "the bound is stated: {problem}");
    }
    // 0 stays a value (inviscid, no elastic part), and the paper's smallest numbers pass.
    let mut inviscid = tiny(2, 0.01);
    inviscid["fluid"]["viscosity"]["mu"] = json!(0.0);
    inviscid["fluid"]["eps_cs"] = json!(0.0);
    assert_eq!(server.post_json("/check", &inviscid).0, 200);
    assert_eq!(server.post_json("/check", &tiny(2, 1e-9)).0, 200);
}

#[test]
fn ids_are_digits_and_a_huge_cell_is_echoed_in_a_bounded_body() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let (status, _) = server.post_json("/experiments", &tiny(2, 0.01));
    assert_eq!(status, 201);
    let (status, _) = server.post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.periods": [2, 3]}}));
    assert_eq!(status, 201);
    let (status, _) =
        server.post_json("/datasets", &json!({"name": "d", "csv": "omega (rad/s),G' (Pa),G'' (Pa)\n1,2,3\n"}));
    assert_eq!(status, 201);
    for resource in ["runs", "sweeps", "datasets"] {
        assert_eq!(server.get(&format!("/{resource}/1")).0, 200, "{resource}/1");
        for id in ["+1", "01x", "1.0", " 1"] {
            let (status, _, body) = server.get(&format!("/{resource}/{}", id.replace(' ', "%20")));
            assert_eq!(status, 404, "{resource}/{id}: {body}");
        }
    }
    // A cell of a million characters: with the rest of the body, just under the 1 MiB limit.
    let cell = "x".repeat(1_000_000);
    let (status, _, body) = server.post(
        "/datasets",
        &json!({"name": "big", "csv": format!("omega (rad/s),G' (Pa),G'' (Pa)\n1,{cell},3\n")}).to_string(),
        None,
    );
    assert_eq!(status, 422, "{}", &body[..200.min(body.len())]);
    // The value is echoed to 200 characters (MAX_ECHO) with its length; the rest of the
    // answer is a few hundred bytes of words.
    assert!(body.len() < 4096, "a {} byte answer", body.len());
}

#[test]
fn the_engine_is_part_of_a_runs_identity() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 1);
    let mut lammps = tiny(2, 0.01);
    lammps["run"] = json!({"engine": "lammps"});
    let (status, queued) = server.post_json("/experiments", &lammps);
    assert_eq!(status, 201, "{queued}");
    // The same spec on rheolab's engine is other work: a run of its own, which this server's
    // worker runs while the LAMMPS run waits for a LAMMPS worker.
    let (status, native) = server.post_json("/experiments", &tiny(2, 0.01));
    assert_eq!(status, 201, "{native}");
    assert_ne!(native["id"], queued["id"]);
    assert_ne!(native["spec_hash"], queued["spec_hash"]);
    let done = server.wait(&format!("/runs/{}", native["id"]), ended);
    assert_eq!(done["state"], "completed", "{done}");
    // A LAMMPS run of a spec that rheolab has run is not served rheolab's result, and the
    // native spec is served its own.
    let (status, again) = server.post_json("/experiments", &lammps);
    assert_eq!((status, &again["id"], &again["cached"]), (200, &queued["id"], &json!(false)), "{again}");
    let (status, cached) = server.post_json("/experiments", &tiny(2, 0.01));
    assert_eq!((status, &cached["id"], &cached["cached"]), (200, &native["id"], &json!(true)), "{cached}");
    assert_eq!(server.json(&format!("/runs/{}", queued["id"]))["state"], "queued");
}

#[test]
fn thirty_concurrent_large_csv_uploads_leave_health_answering() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(&dir.path().join("r.db"), &["--workers", "0"]);
    // 500,000 one-character lines (1 MB): a file over the line limit.
    let csv = format!("omega (rad/s),G' (Pa),G'' (Pa)\n{}", "1\n".repeat(499_999));
    let url = format!("{}/datasets?name=lines", server.base);
    let upload = || server.agent.post(&url).header("Content-Type", "text/csv").send(&csv).unwrap().status().as_u16();
    let slowest = std::thread::scope(|s| {
        let uploads: Vec<_> = (0..30).map(|_| s.spawn(upload)).collect();
        let mut slowest = Duration::ZERO;
        while !uploads.iter().all(|u| u.is_finished()) {
            let asked = Instant::now();
            assert_eq!(server.get("/health").0, 200);
            slowest = slowest.max(asked.elapsed());
            std::thread::sleep(Duration::from_millis(20));
        }
        for u in uploads {
            assert_eq!(u.join().unwrap(), 422);
        }
        slowest
    });
    // The uploads were held 3 s before; /health does no work, so half a second is a loaded
    // machine's scheduling, not a parse.
    assert!(slowest < Duration::from_millis(500), "/health took {slowest:?} during the uploads");
}

#[test]
fn an_export_refuses_to_write_through_a_symlink_and_applies_the_step_limit() {
    let dir = tempfile::tempdir().unwrap();
    let spec_path = dir.path().join("spec.json");
    let mut spec = tiny(2, 0.01);
    spec["run"] = json!({"walls": "lammps"});
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let target = dir.path().join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    std::os::unix::fs::symlink(&target, out.join("system.data")).unwrap();
    let export = |spec: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args(["export", "lammps"])
            .arg(spec)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let refused = export(&spec_path);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("symbolic link"), "{refused:?}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    std::fs::remove_file(out.join("system.data")).unwrap();
    assert!(export(&spec_path).status.success());

    // Oscillatory shear takes its duration from the periods: ω = 1e-290 rad/s makes it 1e291 s.
    spec["drive"]["angular_frequency"] = json!(1e-290);
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let long = export(&spec_path);
    let said = String::from_utf8_lossy(&long.stderr);
    assert!(!long.status.success() && said.contains("at most 10000000"), "{said}");
    let input = std::fs::read_to_string(out.join("in.lammps")).unwrap();
    assert!(!input.contains("18446744073709551615"), "the refused export wrote nothing");
}

/// Runs of the lab that were simulated (not copies of another run's results), by spec hash:
/// (simulated runs, distinct hashes among them).
fn simulated(server: &Server) -> (usize, usize) {
    let runs = server.json("/runs?limit=500");
    let mut hashes: Vec<&str> = runs["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["cached_from"].is_null() && r["state"] != "cancelled")
        .map(|r| r["spec_hash"].as_str().unwrap())
        .collect();
    let n = hashes.len();
    hashes.sort();
    hashes.dedup();
    (n, hashes.len())
}

#[test]
fn ten_concurrent_identical_sweeps_make_one_and_a_repeated_point_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 1);
    let sweep = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.02]}});
    let answers: Vec<(u16, Value)> = std::thread::scope(|s| {
        let posts: Vec<_> = (0..10).map(|_| s.spawn(|| server.post_json("/sweeps", &sweep))).collect();
        posts.into_iter().map(|p| p.join().unwrap()).collect()
    });
    let ids: std::collections::BTreeSet<i64> = answers.iter().map(|(_, v)| v["id"].as_i64().unwrap()).collect();
    assert_eq!(ids.len(), 1, "{answers:?}");
    assert_eq!(answers.iter().filter(|(status, _)| *status == 201).count(), 1, "{answers:?}");
    let id = ids.first().unwrap();
    server.wait(&format!("/sweeps/{id}"), |v| v["state"] == "completed");
    assert_eq!(simulated(&server), (2, 2));
    // Once it has ended, the same sweep is a new one served from its runs: nothing simulated.
    let (status, again) = server.post_json("/sweeps", &sweep);
    assert_eq!((status, again["cached"].as_u64()), (201, Some(2)), "{again}");
    assert_eq!(simulated(&server), (2, 2));

    let repeated = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.03, 0.01]}});
    let (status, problem) = server.post_json("/sweeps", &repeated);
    assert_eq!((status, problem["field"].as_str()), (422, Some("axes")), "{problem}");
    assert_eq!(problem["value"], "points 0 and 2", "{problem}");
}

/// A calibration request of the calibration tests' cell against their table, in `server`.
fn calibration_request(server: &Server, name: &str) -> Value {
    let table = json!({"name": name, "csv": crate::calibrate::measured_csv()});
    let (status, dataset) = server.post_json("/datasets", &table);
    assert_eq!(status, 201, "{dataset}");
    json!({"name": name, "dataset": dataset["id"], "base": crate::calibrate::cell(2.0, 0.025), "budget": 10})
}

#[test]
fn two_identical_calibrations_at_once_make_one_and_a_cancelled_one_ends_cancelled() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    let request = calibration_request(&server, "gel");
    let answers: Vec<(u16, Value)> = std::thread::scope(|s| {
        let posts: Vec<_> = (0..2).map(|_| s.spawn(|| server.post_json("/calibrations", &request))).collect();
        posts.into_iter().map(|p| p.join().unwrap()).collect()
    });
    assert_eq!(answers[0].1["id"], answers[1].1["id"], "{answers:?}");
    let mut statuses: Vec<u16> = answers.iter().map(|a| a.0).collect();
    statuses.sort();
    assert_eq!(statuses, [200, 201]);
    let path = format!("/calibrations/{}", answers[0].1["id"]);
    let done = server.wait(&path, |v| v["state"] != "running");
    assert_eq!(done["state"], "completed", "{done}");
    let (n, distinct) = simulated(&server);
    assert_eq!(n, distinct, "a spec simulated twice");
    assert_eq!(
        (status_of(&server, &format!("{path}/cancel")), n),
        (409, 10),
        "an ended calibration has nothing to cancel"
    );

    // With no worker, a calibration waits on its first evaluation for as long as the test
    // needs: cancelled there, by its own route or by its evaluation sweep's.
    drop(server);
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let request = calibration_request(&server, "gel");
    let mut other = request.clone();
    other["budget"] = json!(12);
    other["base"] = crate::calibrate::cell(3.0, 0.02);
    let (status, created) = server.post_json("/calibrations", &other);
    assert_eq!(status, 201, "{created}");
    let path = format!("/calibrations/{}", created["id"]);
    server.wait(&path, |v| !v["sweeps"].as_array().unwrap().is_empty());
    let (status, asked) = server.post_json(&format!("{path}/cancel"), &json!({}));
    assert_eq!(status, 200, "{asked}");
    let ended = server.wait(&path, |v| v["state"] != "running");
    assert_eq!((ended["state"].as_str(), ended["error"].as_str()), (Some("cancelled"), Some("cancelled by request")));
    let sweep = &ended["sweeps"][0];
    let sweep = server.wait(&format!("/sweeps/{sweep}"), |v| v["state"] == "completed");
    assert!(sweep["counts"]["cancelled"].as_i64().unwrap_or(0) > 0, "its evaluation was cancelled: {sweep}");

    // Cancelling a calibration's evaluation sweep stops it as cancelled, not as a success.
    other["base"] = crate::calibrate::cell(4.0, 0.02);
    let (_, created) = server.post_json("/calibrations", &other);
    let path = format!("/calibrations/{}", created["id"]);
    let first = server.wait(&path, |v| !v["sweeps"].as_array().unwrap().is_empty())["sweeps"][0].clone();
    assert_eq!(server.post_json(&format!("/sweeps/{first}/cancel"), &json!({})).0, 200);
    let ended = server.wait(&path, |v| v["state"] != "running");
    assert_eq!(ended["state"], "cancelled", "{ended}");
    assert!(ended["error"].as_str().unwrap().contains("were cancelled"), "{ended}");
}

fn status_of(server: &Server, path: &str) -> u16 {
    server.post_json(path, &json!({})).0
}

#[test]
fn a_calibration_killed_with_its_server_is_resumed_and_simulates_nothing_twice() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("r.db");
    let server = Server::start(&db, &["--workers", "1"]);
    let request = calibration_request(&server, "gel");
    let (status, created) = server.post_json("/calibrations", &request);
    assert_eq!(status, 201, "{created}");
    let path = format!("/calibrations/{}", created["id"]);
    // Killed while its second evaluation runs: one evaluation behind it, one in flight.
    server.wait(&path, |v| v["sweeps"].as_array().unwrap().len() >= 2);
    let mut server = server;
    let child = server.child.as_mut().unwrap();
    assert!(Command::new("kill").args(["-KILL", &child.id().to_string()]).status().unwrap().success());
    child.wait().unwrap();
    drop(server);
    let server = Server::start(&db, &["--workers", "1"]);
    let done = server.wait(&path, |v| v["state"] != "running");
    assert_eq!(done["state"], "completed", "{done}");
    assert_eq!(done["result"]["evaluations"], 5, "{done}");
    let (n, distinct) = simulated(&server);
    assert_eq!((n, distinct), (10, 10), "every point simulated once");
    // Every sweep it names ended; none runs unlinked.
    for sweep in done["sweeps"].as_array().unwrap() {
        assert_eq!(server.json(&format!("/sweeps/{sweep}"))["state"], "completed");
    }
    assert_eq!(server.json("/runs?state=queued")["runs"].as_array().unwrap().len(), 0);
}

#[test]
fn a_worker_that_cannot_start_its_engine_fails_itself_and_leaves_the_queue_alone() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("r.db");
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let ids: Vec<Value> = (1..=5)
        .map(|k| {
            let (status, run) = server.post_json("/experiments", &tiny(2, 0.01 * k as f64));
            assert_eq!(status, 201, "{run}");
            run["id"].clone()
        })
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        // --until-empty: a worker that took the runs would drain them and exit, not wait on.
        .args(["worker", "--engine", "lammps", "--lammps", "/nonexistent/lmp", "--until-empty", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/lmp"), "{out:?}");
    for id in ids {
        assert_eq!(server.json(&format!("/runs/{id}"))["state"], "queued", "run {id}");
    }
}
