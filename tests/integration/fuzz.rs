//! Bounded fuzzing in the test suite: proptest-generated requests to every route of a real
//! server (methods, paths, queries, bodies, content types), which must never answer 5xx nor
//! go down, and whose answers conform to the contract; proptest-generated sweeps for the sweep
//! parser, which must never panic; and schemathesis against the real binary's contract.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::{Config as Cases, TestRunner};
use serde_json::{json, Value};

use crate::service::{tiny, Server};

/// Every route, `{id}` and `{name}` to be filled in.
const ROUTES: [&str; 22] = [
    "/health",
    "/experiments",
    "/check",
    "/sweeps",
    "/sweeps/{id}",
    "/sweeps/{id}/cancel",
    "/sweeps/{id}/moduli",
    "/sweeps/{id}/phase-map",
    "/sweeps/{id}/plots/{name}",
    "/sweeps/{id}/fit",
    "/datasets",
    "/datasets/{id}",
    "/runs",
    "/runs/{id}",
    "/runs/{id}/cancel",
    "/runs/{id}/moduli",
    "/runs/{id}/profile",
    "/runs/{id}/energy",
    "/runs/{id}/plots",
    "/runs/{id}/plots/{name}",
    "/no/such/route",
    "/../../etc/passwd",
];

/// Any JSON value, a few levels deep.
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        any::<f64>().prop_map(|x| json!(x)),
        "[a-z_.]{0,12}".prop_map(Value::from),
    ];
    leaf.prop_recursive(4, 32, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map(
                prop_oneof!["[a-z_]{1,10}", Just("scene".to_string()), Just("fluid".into()), Just("axes".into())],
                inner,
                0..6
            )
            .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// A spec with one field replaced by any value: near enough to valid to reach deep code.
fn mutated_spec() -> impl Strategy<Value = Value> {
    let fields = ["fluid.c", "fluid.rho0", "lattice.dl", "geometry.gap", "drive.periods", "scene", "run.t_end"];
    (prop::sample::select(fields.to_vec()), json_value()).prop_map(|(field, value)| {
        let mut spec = tiny(2, 0.01);
        let (part, key) = field.split_once('.').unwrap_or((field, ""));
        if key.is_empty() {
            spec[part] = value;
        } else {
            spec[part][key] = value;
        }
        spec
    })
}

/// One request: (method, path and query, content type, body).
fn request() -> impl Strategy<Value = (&'static str, String, &'static str, String)> {
    // Mostly the methods the routes have, so that most requests get past the router.
    let method =
        prop_oneof![4 => Just("GET"), 4 => Just("POST"), 1 => Just("PUT"), 1 => Just("DELETE"), 1 => Just("PATCH")];
    let id = prop::sample::select(vec!["1", "2", "0", "-1", "99999999999999999999", "abc", "%00", "1e3"]);
    let name = prop::sample::select(vec!["stress", "moduli", "phase-map", "convergence", "profile", "x", "..%2f"]);
    let key = prop::sample::select(vec![
        "limit",
        "offset",
        "sweep",
        "scene",
        "state",
        "format",
        "x",
        "y",
        "color",
        "against",
        "rerun",
        "model",
        "fit",
        "dataset",
        "name",
        "min.pi1",
        "max.fluid.c",
        "min.",
        "max",
        "format",
    ]);
    let value = prop_oneof!["[-a-z0-9._]{0,10}", Just("%00".to_string()), Just("%ff%fe".into()), Just("1e309".into())];
    let query = prop::collection::vec((key, value), 0..5);
    // Mostly JSON, so that most writes get past the guard to their handlers.
    let kind = prop_oneof![
        6 => Just("application/json"),
        1 => Just("application/json; charset=utf-8"),
        1 => Just("text/plain"),
        1 => Just("text/csv"),
        1 => Just("application/x-www-form-urlencoded"),
        1 => Just(""),
    ];
    let body = prop_oneof![
        Just(String::new()),
        json_value().prop_map(|v| v.to_string()),
        mutated_spec().prop_map(|v| v.to_string()),
        mutated_spec().prop_map(|v| json!({"base": v, "axes": {"drive.strain_amplitude": [0.01, 0.02]}}).to_string()),
        "[ -~]{0,64}",
    ];
    (method, prop::sample::select(ROUTES.to_vec()), id, name, query, kind, body).prop_map(
        |(method, route, id, name, query, kind, body)| {
            let mut path = route.replace("{id}", id).replace("{name}", name);
            let pairs: Vec<String> = query.iter().map(|(k, v)| format!("{k}={v}")).collect();
            if !pairs.is_empty() {
                path = format!("{path}?{}", pairs.join("&"));
            }
            (method, path, kind, body)
        },
    )
}

#[test]
fn fuzzed_requests_to_every_route_never_get_a_5xx_and_the_server_stays_up() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    // Something to find: a sweep of two queued runs.
    let (status, _) =
        server.post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.1]}}));
    assert_eq!(status, 201);
    let seen = Mutex::new(BTreeMap::<u16, usize>::new());
    // 1,500 cases: a few seconds here, every route with dozens of variations each.
    let mut runner = TestRunner::new(Cases { cases: 1500, failure_persistence: None, ..Cases::default() });
    runner
        .run(&request(), |(method, path, kind, body)| {
            let url = format!("{}{path}", server.base);
            let mut builder = ureq::http::Request::builder().method(method).uri(&url);
            if !kind.is_empty() {
                builder = builder.header("Content-Type", kind);
            }
            // A GET or DELETE goes without a body, as clients send them.
            let body = if matches!(method, "GET" | "DELETE") { String::new() } else { body };
            let request = builder.body(body.clone()).unwrap();
            let response =
                server.agent.run(request).map_err(|e| TestCaseError::fail(format!("{method} {path}: {e}")))?;
            let (status, _, text) = crate::service::answer(method, &url, response);
            *seen.lock().unwrap().entry(status).or_default() += 1;
            prop_assert!(status < 500, "{method} {path} ({kind}) {body:?}: {status} {text}");
            Ok(())
        })
        .unwrap();
    eprintln!("fuzzed requests by status: {:?}", seen.lock().unwrap());
    assert_eq!(server.get("/health").0, 200);
}

/// An axis: a list of any values, or a spaced range with any ends and counts.
fn axis() -> impl Strategy<Value = Value> {
    prop_oneof![
        prop::collection::vec(json_value(), 0..5).prop_map(Value::Array),
        (any::<f64>(), any::<f64>(), 0usize..2000).prop_map(|(a, b, n)| json!({"from": a, "to": b, "points": n})),
        (any::<f64>(), any::<f64>(), 0usize..2000)
            .prop_map(|(a, b, n)| json!({"log_from": a, "log_to": b, "points": n})),
        json_value(),
    ]
}

/// An axis path: spec paths, their prefixes, and junk, up to 12 segments.
fn axis_path() -> impl Strategy<Value = String> {
    let segment = prop_oneof![
        prop::sample::select(vec!["drive", "strain_amplitude", "fluid", "c", "viscosity", "mu", "scene", "geometry"])
            .prop_map(String::from),
        "[a-z]{0,4}",
    ];
    prop::collection::vec(segment, 1..12).prop_map(|s| s.join("."))
}

proptest! {
    #![proptest_config(Cases { cases: 2000, failure_persistence: None, ..Cases::default() })]

    #[test]
    fn the_sweep_parser_never_panics_and_expands_to_the_product_of_its_axes(
        base in prop_oneof![Just(tiny(2, 0.01)), mutated_spec(), json_value()],
        axes in prop::collection::btree_map(axis_path(), axis(), 0..4),
    ) {
        let lists: Vec<usize> = axes.values().map(|a| a.as_array().map_or(0, Vec::len)).collect();
        let all_lists = axes.values().all(Value::is_array);
        let sweep = json!({"base": base, "axes": axes});
        if let Ok(points) = rheolab::sweep::expand(sweep) {
            prop_assert!(points.len() <= rheolab::sweep::MAX_POINTS);
            if all_lists {
                prop_assert_eq!(points.len(), lists.iter().product::<usize>());
            }
        }
    }
}

/// Numbers a spec or a dataset may carry that stress a figure's axes: f64's extremes, a
/// subnormal, and ordinary values to mix them with.
const EXTREMES: [f64; 9] = [5e-324, 1e-300, 1e-10, 1.0, 2.0, 1e10, 1e300, 1.7976931348623157e308, 3.0];

/// A measured dataset of 1 to 4 rows of extreme numbers (repeated rows give zero spans).
fn extreme_dataset() -> impl Strategy<Value = String> {
    let number = prop::sample::select(EXTREMES.to_vec());
    prop::collection::vec((number.clone(), number.clone(), number.clone(), number), 1..5).prop_map(|rows| {
        let mut csv = "omega (rad/s),strain (-),G' (Pa),G'' (Pa)\n".to_string();
        for (w, g, s, l) in rows {
            csv += &format!("{w:e},{:e},{s:e},{l:e}\n", g.min(10.0));
        }
        csv
    })
}

/// A figure request of a sweep: its name and query, a `{dataset}` to fill in.
fn sweep_figure() -> impl Strategy<Value = String> {
    let axis = prop::sample::select(vec![
        "drive.strain_amplitude",
        "fluid.viscosity.mu",
        "fluid.eps_cs",
        "pi1",
        "ga",
        "mu",
        "result.g_storage",
        "result.i3_i1",
        "drive.periods",
    ]);
    let colour = prop::sample::select(vec!["status", "regime", "fluid.viscosity.mu", "result.tan_delta"]);
    prop_oneof![
        (prop::sample::select(vec!["omega", "gamma0"]), any::<bool>()).prop_map(|(against, fit)| {
            let fit = if fit { "&fit=maxwell" } else { "" };
            format!("moduli?against={against}&dataset={{dataset}}{fit}")
        }),
        (axis.clone(), axis, colour).prop_map(|(x, y, c)| format!("phase-map?x={x}&y={y}&color={c}")),
        prop::sample::select(vec!["convergence", "flow-curve", "laos", "moduli"]).prop_map(String::from),
    ]
}

/// Figures of every kind, of runs and sweeps whose specs carry the extreme numbers a spec may
/// (the least strain and viscosity, a strain of 10, a viscosity of 1e3 Pa s) and overlaid
/// with datasets of f64's extremes and zero spans, each answered without a 5xx within
/// [`crate::hardening_second::FIGURE_BUDGET`], while a watchdog holds the server's resident
/// memory within [`crate::hardening_second::MEMORY_BUDGET`] of where it started. The figure
/// code it would have found: ticks over a
/// log axis of 600 decades (a 32 GB allocation), over a subnormal span (an endless loop) and
/// over an empty right-hand axis (a flow curve that never answered).
#[test]
fn figures_of_every_kind_over_extreme_numbers_answer_in_budget_under_a_memory_watchdog() {
    use crate::hardening_second::{answered_in_budget, resident_bytes, MEMORY_BUDGET};
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(&dir.path().join("r.db"), &["--workers", "1"]);
    let pid = server.child.as_ref().unwrap().id();
    let mut least = tiny(2, 1e-10);
    least["fluid"]["viscosity"]["mu"] = json!(5e-15);
    let sweeps: Vec<i64> = [
        json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [1e-10, 10.0]}}),
        json!({"base": least, "axes": {"fluid.viscosity.mu": [5e-15, 1e-3]}}),
    ]
    .iter()
    .map(|sweep| {
        let (status, created) = server.post_json("/sweeps", sweep);
        assert_eq!(status, 201, "{created}");
        created["id"].as_i64().unwrap()
    })
    .collect();
    let (status, lone) = server.post_json("/experiments", &tiny(2, 0.02));
    assert_eq!(status, 201, "{lone}");
    for sweep in &sweeps {
        server.wait(&format!("/sweeps/{sweep}"), |v| v["state"] == "completed");
    }
    let runs: Vec<i64> = server.json("/runs?limit=50")["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["state"] != "queued" && r["state"] != "running")
        .map(|r| r["id"].as_i64().unwrap())
        .collect();
    let before = resident_bytes(pid);
    let peak = AtomicU64::new(before);
    let done = AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                peak.fetch_max(resident_bytes(pid), Ordering::Relaxed);
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
        });
        // Every figure of every ended run.
        for run in &runs {
            let names = server.json(&format!("/runs/{run}/plots"));
            for name in names["plots"].as_array().unwrap() {
                let (status, svg) =
                    answered_in_budget(&server, &format!("/runs/{run}/plots/{}", name.as_str().unwrap()));
                assert_eq!(status, 200, "run {run} {name}: {svg}");
            }
        }
        // 60 cases: a dataset upload and a figure each, some seconds in all.
        let mut runner = TestRunner::new(Cases { cases: 60, failure_persistence: None, ..Cases::default() });
        let result = runner.run(
            &(extreme_dataset(), sweep_figure(), prop::sample::select(sweeps.clone())),
            |(csv, figure, sweep)| {
                let (status, created) = server.post_json("/datasets", &json!({"name": "extreme", "csv": csv}));
                let dataset = if status == 201 { created["id"].to_string() } else { "1".into() };
                let path = format!("/sweeps/{sweep}/plots/{}", figure.replace("{dataset}", &dataset));
                let (status, body) = answered_in_budget(&server, &path);
                prop_assert!(status < 500, "{path}: {status} {body}");
                let grown = peak.load(Ordering::Relaxed).saturating_sub(before);
                prop_assert!(grown < MEMORY_BUDGET, "{path}: the server grew by {} MB", grown >> 20);
                Ok(())
            },
        );
        done.store(true, Ordering::Relaxed);
        result.unwrap();
    });
    eprintln!("figure fuzz: peak resident growth {} MB", peak.load(Ordering::Relaxed).saturating_sub(before) >> 20);
    assert_eq!(server.get("/health").0, 200);
}

/// Examples schemathesis generates per operation and phase: the test takes about 80 s on two
/// 2 GHz cores.
const SCHEMATHESIS_EXAMPLES: &str = "40";

/// schemathesis (PyPI, the version `tools/test.sh` pins and installs in
/// `target/schemathesis-venv`) with every check against the real `rheolab serve` on a fresh
/// SQLite file, generating requests from the contract it serves. It runs no simulation
/// (`--workers 0`: runs only queue) and pre-flights at most 20,000 particles within a
/// request, so that random valid specs stay cheap; sweeps are capped at 50 points.
///
/// `api/schemathesis.toml` lets positive_data_acceptance take a 422 (it says why). One
/// operation is left out: `GET /runs/{id}/events`, a server-sent event stream that lasts
/// until its run ends, which with no workers is never; schemathesis reads whole bodies.
#[test]
fn schemathesis_with_every_check_finds_no_failure_in_the_real_servers_contract() {
    let st = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/schemathesis-venv/bin/st");
    assert!(st.is_file(), "{} is missing: run tools/test.sh, which installs schemathesis there", st.display());
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(
        &dir.path().join("r.db"),
        &["--workers", "0", "--max-preflight-particles", "20000", "--max-sweep", "50"],
    );
    let origin = server.base.trim_end_matches("/api/v1").to_string();
    let started = Instant::now();
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("api/schemathesis.toml");
    let output = Command::new(&st)
        .arg("--config-file")
        .arg(&config)
        .args(["run", &format!("{}/openapi.json", server.base), "--url", &origin])
        // One worker thread: with two, a CI run crashed inside schemathesis with CPython 3.11's
        // "SystemError: AST constructor recursion depth mismatch" (hypothesis calls ast.parse
        // from both threads; CPython's check of that depth is not thread-safe before 3.12): a
        // crash of the tool, not a finding against the server.
        .args(["--checks", "all", "--max-examples", SCHEMATHESIS_EXAMPLES, "--seed", "1", "--workers", "1"])
        .args(["--exclude-path", "/api/v1/runs/{id}/events", "--request-timeout", "30"])
        .env("NO_COLOR", "1")
        .current_dir(dir.path())
        .output()
        .expect("schemathesis starts");
    let report = String::from_utf8_lossy(&output.stdout);
    eprintln!(
        "schemathesis, {:.0} s:\n{report}{}",
        started.elapsed().as_secs_f64(),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "schemathesis found failures (above)");
    assert_eq!(server.get("/health").0, 200);
}
