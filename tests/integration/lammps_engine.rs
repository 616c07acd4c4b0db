//! LAMMPS as a second engine: a small spec of every scene exported (`rheolab::lammps`), run
//! by LAMMPS and read back agrees with rheolab's engine, state and analysed numbers (creep's
//! force-driven plate included); every case of `cases/` exports to an input LAMMPS runs; a
//! worker with `--engine lammps` completes an oscillatory, a pipe and a creep run whose
//! reports carry the native fields, with progress while LAMMPS runs; runs are routed to the
//! engine their spec asks for.
//!
//! LAMMPS is found as `Lammps::installed` finds it (RHEOLAB_LAMMPS, else
//! ~/.cache/rheolab-lammps/lmp); `tools/test.sh` installs it there when missing.

use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

use rheolab::lammps::dump::{self, Frames};
use rheolab::lammps::engine::Lammps;
use rheolab::lammps::export::{self, lammps_spec};
use rheolab::model::{Motion, System};
use rheolab::report::{Report, Status};
use rheolab::scene::{self, run};
use rheolab::spec::{Engine, Spec};
use serde_json::{json, Value};

use crate::service::{ended, Server};

fn lmp() -> PathBuf {
    Lammps::installed().expect("LAMMPS: set RHEOLAB_LAMMPS or run tools/lammps-venv.sh (tools/test.sh does)")
}

/// Runs LAMMPS on the input in `dir`, failing with the end of its log.
fn run_lammps(dir: &std::path::Path) {
    let out = Command::new(lmp())
        .args(["-in", export::INPUT, "-log", export::LOG, "-screen", "none", "-nocite"])
        .current_dir(dir)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .unwrap();
    let log = std::fs::read_to_string(dir.join(export::LOG)).unwrap_or_default();
    assert!(out.status.success(), "LAMMPS failed in {}:\n{}", dir.display(), &log[log.len().saturating_sub(2000)..]);
}

fn spec(v: &Value) -> Spec {
    Spec::from_value(v.clone()).unwrap()
}

/// The small specs, one per scene, as `scenes.rs` has them, at LAMMPS's walls.
fn oscillatory() -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-2}, "eps_cs": 1e-15},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": 0.05, "angular_frequency": 80.0, "periods": 2, "discard_periods": 1},
        "run": {"walls": "lammps"}
    })
}

fn pipe() -> Value {
    json!({
        "scene": "pipe",
        "fluid": {"rho0": 1000.0, "c": 0.05, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"radius": 1e-3, "length": 7.5e-4},
        "drive": {"body_force": 0.01},
        "run": {"t_end": 0.05, "walls": "lammps"}
    })
}

pub(crate) fn collapse() -> Value {
    json!({
        "scene": "collapse",
        "fluid": {"rho0": 1000.0, "c": 2.0, "viscosity": {"model": "artificial", "alpha": 0.2}, "eps_cs": 1e-12},
        "lattice": {"kind": "fcc", "dl": 2.5e-4, "h": 5.25e-4},
        "geometry": {"shape": "prism", "width": 1e-3, "depth": 7.5e-4, "height": 1e-3, "box": [2e-3, 7.5e-4, 1.5e-3]},
        "drive": {"gravity": 9.81},
        "run": {"t_end": 1e-3}
    })
}

fn channel() -> Value {
    json!({
        "scene": "channel",
        "fluid": {"rho0": 1000.0, "c": 0.02, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": 1e-4},
        "geometry": {"gap": 1e-3, "length_x": 3e-4, "length_z": 3e-4},
        "drive": {"wall_velocity": 1e-3},
        "run": {"t_end": 0.02, "walls": "lammps"}
    })
}

/// A creep of the small slab with elastic pairs (on the walls too, creep's default), its
/// stress released at step 40 of 60: durations in steps of the plan's time step.
fn creep() -> Value {
    let mut v = json!({
        "scene": "creep",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-2}, "eps_cs": 1e-15},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"stress": 1e-2, "duration": 1.0, "recovery": 0.0},
        "run": {"walls": "lammps"}
    });
    let dt = run::check(&spec(&v)).unwrap().dt;
    // Half a step past the 40th: the release falls between steps whatever the plan's dt
    // shrinks to when it divides t_end into whole steps.
    v["drive"]["duration"] = json!(40.5 * dt);
    v["drive"]["recovery"] = json!(20.0 * dt);
    v
}

/// max |a − b| / scale.
fn rel(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>, scale: f64) -> f64 {
    a.zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// By id: unwrapped positions (m), velocities (m/s), densities (kg/m³).
fn state(s: &System) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let p = &s.particles;
    let by_id = p.index_by_id();
    let x = by_id.iter().flat_map(|&i| s.domain.unwrap(p.x[i], p.image[i])).collect();
    let v = by_id.iter().flat_map(|&i| p.v[i]).collect();
    let rho = by_id.iter().map(|&i| p.rho[i]).collect();
    (x, v, rho)
}

/// The spec's system after `steps` steps of rheolab and of LAMMPS (on the exported input,
/// its last frame read back): the worst relative differences of x (per dL), v (per the
/// largest speed) and ρ (per its largest change), and of a force-driven plate's x (per dL).
fn state_parity(v: Value, steps: u64) -> Vec<(&'static str, f64)> {
    let (spec, _) = lammps_spec(&spec(&v));
    let (mut native, _, verdict) = run::prepare(&spec).unwrap();
    assert!(verdict.cost.steps >= steps);
    let (mut replayed, _, _) = run::prepare(&spec).unwrap();
    let (_, _, rho0) = state(&native);
    let dir = tempfile::tempdir().unwrap();
    export::write(&replayed, steps, steps, &[], dir.path()).unwrap();
    run_lammps(dir.path());
    for _ in 0..steps {
        native.step();
    }
    let mut frames = Frames::new(std::io::BufReader::new(std::fs::File::open(dir.path().join(export::DUMP)).unwrap()));
    let mut last = None;
    while let Some(frame) = frames.next_frame().unwrap() {
        last = Some(frame);
    }
    let last = last.unwrap();
    assert_eq!(last.step, steps);
    dump::load(&last, &mut replayed).unwrap();
    let ((xa, va, ra), (xb, vb, rb)) = (state(&native), state(&replayed));
    // ρ is stored near ρ0, and a difference below a few of its ulps is the round-off of the
    // stored density itself, whatever the change it is compared with: where the largest
    // change over the steps is small (a plate just set moving), the change's scale is raised
    // so that 4 ulps of the largest density stay within the bound.
    let ulp = max_abs(ra.iter().copied()) * f64::EPSILON;
    let d_rho = max_abs(ra.iter().zip(&rho0).map(|(a, b)| a - b)).max(4.0 * ulp / PARITY);
    let mut parity = vec![
        ("x / dL", rel(xa.into_iter(), xb.into_iter(), spec.lattice.dl)),
        ("v", rel(va.into_iter(), vb.iter().copied(), max_abs(vb.iter().copied()))),
        ("rho - rho(0)", rel(ra.into_iter(), rb.into_iter(), d_rho)),
    ];
    if let (Motion::ForceDriven(a), Motion::ForceDriven(b)) = (native.motion, replayed.motion) {
        assert!(a.x != 0.0, "the plate has not moved");
        parity.push(("plate x / dL", (a.x - b.x).abs() / spec.lattice.dl));
    }
    parity
}

/// The bound of parity.rs (relative): round-off over tens of steps stays below it, a change of
/// one formula element by a relative 1e-6 exceeds it.
const PARITY: f64 = 1e-12;

fn assert_state_parity(name: &str, v: Value, steps: u64) {
    for (what, d) in state_parity(v, steps) {
        eprintln!("{name}: {what}: {d:.2e}");
        assert!(d < PARITY, "{name}: {what} differs from LAMMPS by {d:.3e} (relative)");
    }
}

/// The spec run on rheolab (at LAMMPS's walls) and on LAMMPS.
fn both(v: Value) -> (Report, Report) {
    let s = spec(&v);
    let native = run::unattended(&lammps_spec(&s).0).unwrap();
    let cancel = AtomicBool::new(false);
    let control = run::Control { progress: &|_, _| {}, cancel: &cancel, snapshot: None, admit: None };
    let on_lammps = Lammps::new(lmp(), "").run(&s, control).unwrap();
    assert_eq!(native.status, Status::Completed, "{:?}", native.error);
    assert_eq!(on_lammps.status, Status::Completed, "{:?}", on_lammps.error);
    assert_eq!((native.engine, on_lammps.engine), (Engine::Rheolab, Engine::Lammps));
    assert_eq!(native.steps, on_lammps.steps);
    (native, on_lammps)
}

/// How closely the analysed numbers must agree (relative): the states agree to 1e-12; fits
/// and averages over hundreds of samples add rounding of their own, far below 1e-9.
const ANALYSIS: f64 = 1e-9;

#[test]
fn oscillatory_shear_on_lammps_agrees_with_rheolab() {
    assert_state_parity("oscillatory_shear", oscillatory(), 20);
    let (a, b) = both(oscillatory());
    let (scene::Result::OscillatoryShear(a), scene::Result::OscillatoryShear(b)) = (a.result, b.result) else {
        panic!("not oscillatory")
    };
    let (ma, mb) = (a.apparent.unwrap(), b.apparent.unwrap());
    let scale = ma.g_storage.hypot(ma.g_loss);
    for (what, x, y) in [("G'", ma.g_storage, mb.g_storage), ("G''", ma.g_loss, mb.g_loss)] {
        let d = (x - y).abs() / scale;
        eprintln!("oscillatory_shear: {what}: {x:e} and {y:e}, {d:.2e} of |G*|");
        assert!(d < ANALYSIS, "{what}: rheolab {x:e}, LAMMPS {y:e}");
    }
}

#[test]
fn pipe_on_lammps_agrees_with_rheolab() {
    assert_state_parity("pipe", pipe(), 20);
    let (a, b) = both(pipe());
    let (scene::Result::Pipe(a), scene::Result::Pipe(b)) = (a.result, b.result) else { panic!("not a pipe") };
    assert_eq!(a.profile.len(), b.profile.len());
    let d = rel(a.profile.iter().map(|x| x.u), b.profile.iter().map(|x| x.u), a.u_max);
    let q = ((a.flow_rate - b.flow_rate) / a.flow_rate).abs();
    eprintln!("pipe: profile {d:.2e} of u_max, flow rate {q:.2e}");
    assert!(d < ANALYSIS && q < ANALYSIS, "profile {d:e}, flow rate {q:e}");
}

#[test]
fn collapse_on_lammps_agrees_with_rheolab() {
    assert_state_parity("collapse", collapse(), 20);
    let (a, b) = both(collapse());
    let (scene::Result::Collapse(a), scene::Result::Collapse(b)) = (a.result, b.result) else {
        panic!("not a collapse")
    };
    assert_eq!(a.energy.len(), b.energy.len());
    let scale = a.energy_scale;
    let d = a.energy.iter().zip(&b.energy).fold(0.0_f64, |m, (x, y)| {
        m.max((x.kinetic - y.kinetic).abs()).max((x.internal - y.internal).abs()).max((x.total - y.total).abs())
    }) / scale;
    eprintln!("collapse: energy budget {d:.2e} of the energy scale");
    assert!(d < ANALYSIS, "energies differ by {d:e} of the energy scale");
}

#[test]
fn channel_on_lammps_agrees_with_rheolab() {
    assert_state_parity("channel", channel(), 20);
    let (a, b) = both(channel());
    let (scene::Result::Channel(a), scene::Result::Channel(b)) = (a.result, b.result) else { panic!("not a channel") };
    let scale = max_abs(a.profile.iter().map(|x| x.u));
    let d = rel(a.profile.iter().map(|x| x.u), b.profile.iter().map(|x| x.u), scale);
    eprintln!("channel: profile {d:.2e} of its largest velocity");
    assert!(d < ANALYSIS, "profile differs by {d:e}");
}

#[test]
fn creep_on_lammps_agrees_with_rheolab() {
    // 50 steps: the plate driven for 40, then released.
    assert_state_parity("creep", creep(), 50);
    let (a, b) = both(creep());
    let (scene::Result::Creep(a), scene::Result::Creep(b)) = (a.result, b.result) else { panic!("not a creep") };
    let dl = 2.5e-4;
    // The strain series is the plate's x over the gap: its parity per dL, as the state's.
    let d = rel(a.series.strain.iter().copied(), b.series.strain.iter().copied(), dl / a.gap);
    eprintln!("creep: plate x over the run {d:.2e} of dL");
    assert!(a.series.strain.len() > 50 && d < PARITY, "the plate's x differs by {d:e} dL");
    let (ra, rb) = (a.creep_rate.expect("a creep rate"), b.creep_rate.expect("a creep rate"));
    let (sa, sb) = (a.strain_at_release.unwrap(), b.strain_at_release.unwrap());
    let (qa, qb) = (a.recovered_strain.unwrap(), b.recovered_strain.unwrap());
    for (what, x, y, scale) in
        [("creep rate", ra, rb, ra), ("strain at release", sa, sb, sa), ("recovered strain", qa, qb, sa)]
    {
        let d = (x - y).abs() / scale.abs();
        eprintln!("creep: {what}: {x:e} and {y:e}, {d:.2e}");
        assert!(d < ANALYSIS, "{what}: rheolab {x:e}, LAMMPS {y:e}");
    }
}

#[test]
fn every_case_exports_to_an_input_lammps_runs() {
    let cases = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut scenes = std::collections::BTreeSet::new();
    for entry in std::fs::read_dir(&cases).unwrap() {
        let path = entry.unwrap().path();
        let Ok(v) = serde_json::from_str::<Value>(&std::fs::read_to_string(&path).unwrap_or_default()) else {
            continue;
        };
        let Some(name) = v["scene"].as_str() else { continue }; // a sweep
        scenes.insert(name.to_string());
        let dir = tempfile::tempdir().unwrap();
        let spec_file = dir.path().join("spec.json");
        std::fs::write(&spec_file, v.to_string()).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args(["export", "lammps", spec_file.to_str().unwrap(), "--out", dir.path().to_str().unwrap()])
            .args(["--steps", "3"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stdout).contains("3 steps"), "{}", String::from_utf8_lossy(&out.stdout));
        run_lammps(dir.path());
        let mut frames =
            Frames::new(std::io::BufReader::new(std::fs::File::open(dir.path().join(export::DUMP)).unwrap()));
        let mut last = 0;
        while let Some(frame) = frames.next_frame().unwrap() {
            last = frame.step;
        }
        assert_eq!(last, 3, "{}", path.display());
    }
    for name in ["oscillatory_shear", "pipe", "collapse", "creep"] {
        assert!(scenes.contains(name), "no case of {name} in cases/");
    }
}

#[test]
fn a_no_slip_spec_is_exported_with_lammps_walls_and_says_so() {
    let mut v = oscillatory();
    v["run"] = json!({});
    let (s, note) = lammps_spec(&spec(&v));
    assert_eq!(s.run.walls.name(), "lammps");
    assert!(note.unwrap().contains("run.walls = \"lammps\""));
    let dir = tempfile::tempdir().unwrap();
    let e = export::export(&spec(&v), dir.path(), 1, Some(2), u64::MAX).unwrap();
    assert_eq!(e.notes.len(), 1);
    let input = std::fs::read_to_string(dir.path().join(export::INPUT)).unwrap();
    assert!(input.contains("no equivalent of rheolab's no-slip walls"), "{input}");
    let (_, note) = lammps_spec(&spec(&oscillatory()));
    assert_eq!(note, None, "a spec at LAMMPS's walls is exported unchanged");
}

/// The names of an object's fields.
fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn a_worker_with_the_lammps_engine_completes_an_oscillatory_a_pipe_and_a_creep_run() {
    let dir = tempfile::tempdir().unwrap();
    let lmp = lmp();
    let server = Server::spawn(&dir.path().join("r.db"), |config| {
        config.jobs.engine = Engine::Lammps;
        config.jobs.lammps = Some(Lammps::new(&lmp, ""));
    });
    for v in [oscillatory(), pipe(), creep()] {
        let (status, created) = server.post_json("/experiments", &v);
        assert_eq!(status, 201, "{created}");
        let ran = server.wait(&format!("/runs/{}", created["id"]), ended);
        assert_eq!(ran["state"], "completed", "{}", ran["error"]);
        let report = &ran["report"];
        assert_eq!(report["engine"], "lammps");
        let native = serde_json::to_value(run::unattended(&spec(&v)).unwrap()).unwrap();
        assert_eq!(native["engine"], "rheolab");
        assert_eq!(keys(report), keys(&native));
        assert_eq!(keys(&report["result"]), keys(&native["result"]));
        assert_eq!(report["spec"]["run"]["engine"], "lammps");
    }
}

#[test]
fn progress_is_reported_while_lammps_runs() {
    // LAMMPS under a launcher that marks its end: the progress calls made before the mark
    // were made while LAMMPS ran.
    let dir = tempfile::tempdir().unwrap();
    let mark = dir.path().join("lammps-ended");
    let launcher = dir.path().join("run-then-mark");
    std::fs::write(&launcher, format!("#!/bin/sh\n\"$@\"\nstatus=$?\ntouch '{}'\nexit $status\n", mark.display()))
        .unwrap();
    Command::new("chmod").arg("+x").arg(&launcher).status().unwrap();
    let calls = Mutex::new(Vec::new());
    let progress = |step: u64, steps: u64| calls.lock().unwrap().push((step, steps, mark.exists()));
    let cancel = AtomicBool::new(false);
    let control = run::Control { progress: &progress, cancel: &cancel, snapshot: None, admit: None };
    let report = Lammps::new(lmp(), launcher.to_str().unwrap()).run(&spec(&oscillatory()), control).unwrap();
    assert_eq!(report.status, Status::Completed, "{:?}", report.error);
    assert!(mark.exists(), "the launcher ran LAMMPS");
    let calls = calls.into_inner().unwrap();
    let during = calls.iter().filter(|&&(step, steps, ended)| !ended && step < steps).count();
    eprintln!("{} progress calls over {} steps, {during} while LAMMPS ran", calls.len(), report.steps);
    assert!(during > 0, "no progress while LAMMPS ran: {calls:?}");
    assert!(calls.windows(2).all(|w| w[0].0 < w[1].0), "progress went back: {calls:?}");
    assert_eq!(calls.last().map(|c| (c.0, c.1)), Some((report.steps, report.steps)));
}

/// `rheolab worker --until-empty` on `db` with `extra` arguments, to its end; the ids of the
/// runs it claimed (its log's `claimed run=N` lines), in the order it claimed them: one
/// simulation at a time, since two claimers of one worker log their claims in either order
/// (and on PostgreSQL the second skips the row the first holds).
fn drain(db: &str, extra: &[&str]) -> Vec<i64> {
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["worker", "--db", db, "--threads", "1", "--workers", "1", "--until-empty"])
        .args(extra)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "worker {extra:?}: {log}");
    log.lines()
        .filter(|l| l.contains("claimed"))
        .filter_map(|l| l.split(" run=").nth(1)?.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok())
        .collect()
}

/// Routing by `run.engine` on the database `db` of `server` (a front end without workers): a
/// worker on rheolab's engine takes the native run and leaves the one asking for LAMMPS
/// queued, and its `--until-empty` ends with that run still queued; a LAMMPS worker then takes
/// the LAMMPS run before a native one queued earlier.
pub(crate) fn routing(server: &Server, db: &str) {
    let post = |v: &Value| {
        let (status, created) = server.post_json("/experiments", v);
        assert_eq!(status, 201, "{created}");
        created["id"].as_i64().unwrap()
    };
    // Distinct strains: the engine is not part of a spec's hash, and a live spec is queued once.
    let with = |strain: f64, engine: &str| {
        let mut v = oscillatory();
        v["drive"]["strain_amplitude"] = json!(strain);
        v["run"]["engine"] = json!(engine);
        v
    };
    let native = post(&with(0.05, "rheolab"));
    let on_lammps = post(&with(0.06, "lammps"));
    assert_eq!(drain(db, &[]), vec![native], "the native worker's claims");
    let run = |id: i64| server.json(&format!("/runs/{id}"));
    assert_eq!(run(native)["state"], "completed", "{}", run(native));
    assert_eq!(run(native)["report"]["engine"], "rheolab");
    assert_eq!(run(on_lammps)["state"], "queued", "{}", run(on_lammps));
    let later_native = post(&with(0.07, "rheolab"));
    let lmp = lmp();
    let claimed = drain(db, &["--engine", "lammps", "--lammps", lmp.to_str().unwrap()]);
    assert_eq!(claimed, vec![on_lammps, later_native], "the LAMMPS worker's claims, in order");
    for id in [on_lammps, later_native] {
        let r = run(id);
        assert_eq!((r["state"].as_str(), r["report"]["engine"].as_str()), (Some("completed"), Some("lammps")), "{r}");
    }
}

#[test]
fn a_native_worker_leaves_a_lammps_run_to_a_lammps_worker() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("r.db");
    let server = Server::spawn(&db, |config| config.jobs.workers = 0);
    routing(&server, db.to_str().unwrap());
}

/// The bytes a file tree holds.
fn bytes_under(dir: &std::path::Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    entries
        .flatten()
        .map(|e| match e.metadata() {
            Ok(m) if m.is_dir() => bytes_under(&e.path()),
            Ok(m) if m.is_file() => m.len(),
            _ => 0,
        })
        .sum()
}

/// A LAMMPS-engine run's disk: the data file, input and log (about 150 bytes an atom in all,
/// whatever the steps) and a line of wall force and energies a step; the frames stream
/// through a pipe. At most 1 byte an atom a step over this run's 1,289 steps, where a file
/// of every frame took 235.
const DISK_PER_ATOM_STEP: f64 = 1.0;

#[test]
fn a_lammps_engine_run_writes_at_most_a_byte_per_atom_per_step() {
    let tmp = tempfile::tempdir().unwrap();
    // The run's working directory goes under TMPDIR (each test is a process of its own).
    std::env::set_var("TMPDIR", tmp.path());
    let mut v = oscillatory();
    v["drive"]["periods"] = json!(8);
    let s = spec(&v);
    let cancel = AtomicBool::new(false);
    let done = AtomicBool::new(false);
    let (report, most) = std::thread::scope(|scope| {
        let watch = scope.spawn(|| {
            let mut most = 0;
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                most = most.max(bytes_under(tmp.path()));
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            most
        });
        let control = run::Control { progress: &|_, _| {}, cancel: &cancel, snapshot: None, admit: None };
        let report = Lammps::new(lmp(), "").run(&s, control).unwrap();
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        (report, watch.join().unwrap())
    });
    assert_eq!(report.status, Status::Completed, "{:?}", report.error);
    let per = most as f64 / (report.particles as f64 * report.steps as f64);
    eprintln!(
        "LAMMPS engine: at most {most} bytes on disk for {} atoms × {} steps: {per:.3} B per atom per step",
        report.particles, report.steps
    );
    assert!(report.steps >= 1000, "a run long enough for the frames to dominate: {} steps", report.steps);
    assert!(per <= DISK_PER_ATOM_STEP, "{per} bytes per atom per step");
}

#[test]
fn a_hung_lammps_is_stopped_by_a_cancel_while_its_frames_are_awaited() {
    let dir = tempfile::tempdir().unwrap();
    // A LAMMPS that opens its dump and then writes no frame for 30 s (a run that waited for
    // it would end failed when it exits, far past the 2 s allowed below).
    let fake = dir.path().join("lmp");
    std::fs::write(&fake, "#!/bin/sh\nexec 3>frames.dump\nexec sleep 30\n").unwrap();
    std::fs::set_permissions(&fake, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let s = spec(&oscillatory());
    let cancel = AtomicBool::new(false);
    let asked = std::thread::scope(|scope| {
        let run = scope.spawn(|| {
            let control = run::Control { progress: &|_, _| {}, cancel: &cancel, snapshot: None, admit: None };
            Lammps::new(&fake, "").run(&s, control).unwrap()
        });
        std::thread::sleep(std::time::Duration::from_millis(500));
        cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        let asked = std::time::Instant::now();
        let report = run.join().unwrap();
        assert_eq!(report.status, Status::Cancelled, "{:?}", report.error);
        asked.elapsed()
    });
    // The wait looks at the cancel every 50 ms (POLL_MS); 2 s allows a loaded machine.
    assert!(asked < std::time::Duration::from_secs(2), "stopped {asked:?} after the cancel");
}
