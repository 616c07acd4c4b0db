//! The second hardening pass (issue 41): each test is a request, or a few, that took the
//! service down, did work twice or answered wrongly before, answered now as documented.

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::json;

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
