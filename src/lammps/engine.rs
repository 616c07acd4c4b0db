//! Runs a spec on LAMMPS: the spec's system is built as rheolab builds it, exported
//! ([`super::export`]), run by the LAMMPS executable (under an MPI launcher when given), and
//! its dump read back frame by frame into the system as LAMMPS writes it, through the scene's
//! own probe and the runner's monitors ([`run::run_on`]): the report has the native fields and
//! names the engine, and the run's progress follows LAMMPS's steps.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::dump::{self, Frames};
use super::export::{self, lammps_spec};
use crate::model::System;
use crate::report::Report;
use crate::scene::run::{self, Control, Stepper};
use crate::spec::{Engine, Spec, SpecErrors};

/// Styles every export may use, as `lmp -h` names them.
const REQUIRED_STYLES: [&str; 3] = ["sph/taitwater/morris", "cosine/squared", "sph/stationary"];

/// Where to find LAMMPS and how to launch it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lammps {
    /// The `lmp` executable.
    pub lmp: PathBuf,
    /// The MPI launcher and its arguments before `lmp` (`mpirun -np 4`, `srun`); empty: one
    /// process.
    pub launcher: Vec<String>,
}

impl Lammps {
    /// LAMMPS at `lmp`, launched by `launcher` (split at white space; empty for none).
    pub fn new(lmp: impl Into<PathBuf>, launcher: &str) -> Self {
        Lammps { lmp: lmp.into(), launcher: launcher.split_whitespace().map(String::from).collect() }
    }

    /// The LAMMPS of `RHEOLAB_LAMMPS`, else the one `tools/lammps-venv.sh` installs
    /// (`~/.cache/rheolab-lammps/lmp`), if it exists.
    pub fn installed() -> Option<PathBuf> {
        let lmp = std::env::var_os("RHEOLAB_LAMMPS")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/rheolab-lammps/lmp")))?;
        lmp.is_file().then_some(lmp)
    }

    /// Checks that this LAMMPS starts and has the styles an export uses (`lmp -h` lists the
    /// styles it was built with), so that a worker on a missing or wrong LAMMPS stops at its
    /// start, with the reason, instead of failing every run it claims. The launcher is not
    /// used: the help of one process says what every rank has.
    pub fn probe(&self) -> Result<(), String> {
        let out = Command::new(&self.lmp)
            .arg("-h")
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .output()
            .map_err(|e| format!("LAMMPS at {} does not start: {e}", self.lmp.display()))?;
        let help = String::from_utf8_lossy(&out.stdout);
        let missing: Vec<&str> = REQUIRED_STYLES.iter().copied().filter(|s| !help.contains(s)).collect();
        if !missing.is_empty() {
            return Err(format!(
                "LAMMPS at {} lacks the styles {} (its SPH and EXTRA-PAIR packages): install it with tools/lammps-venv.sh",
                self.lmp.display(),
                missing.join(", ")
            ));
        }
        Ok(())
    }

    /// Runs `spec` on LAMMPS (as [`lammps_spec`] converts it) and analyses its trajectory.
    pub fn run(&self, spec: &Spec, control: Control<'_>) -> Result<Report, SpecErrors> {
        let (spec, note) = lammps_spec(spec);
        let mut stepper = Stepping { lammps: self, steps: 0, frames: None, dir: None, note };
        run::run_on(&spec, control, &mut stepper)
    }
}

/// One run's LAMMPS: its dump as it is written, and its working directory (removed at the
/// end, after LAMMPS is stopped: the fields drop in this order).
struct Stepping<'a> {
    lammps: &'a Lammps,
    /// The run's step count: after the last frame, LAMMPS's end is awaited.
    steps: u64,
    frames: Option<Frames<BufReader<Follow>>>,
    dir: Option<tempfile::TempDir>,
    note: Option<&'static str>,
}

/// How often a running LAMMPS is checked for more output, its end or a cancellation.
const POLL: Duration = Duration::from_millis(50);

/// The dump of a running LAMMPS: a read at its end waits for more while LAMMPS runs, and
/// ends (0 bytes) once LAMMPS has exited and all it wrote was read. Dropped while LAMMPS runs
/// (a run stopped early), it stops LAMMPS.
struct Follow {
    file: File,
    child: Child,
    /// How LAMMPS ended, once it has.
    status: Option<ExitStatus>,
}

impl Read for Follow {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        loop {
            let n = self.file.read(buf)?;
            if n > 0 || self.status.is_some() {
                return Ok(n);
            }
            // On its end, read once more: what it wrote before it exited.
            match self.child.try_wait()? {
                Some(status) => self.status = Some(status),
                None => std::thread::sleep(POLL),
            }
        }
    }
}

impl Follow {
    /// Waits for LAMMPS's end, once its last frame is read; an error when it failed (with
    /// the end of its log in `dir`).
    fn wait(&mut self, dir: &Path) -> Result<(), String> {
        let status = match self.status {
            Some(status) => status,
            None => self.child.wait().map_err(|e| format!("waiting for LAMMPS: {e}"))?,
        };
        self.status = Some(status);
        if status.success() {
            Ok(())
        } else {
            Err(failure(status, dir))
        }
    }
}

impl Drop for Follow {
    fn drop(&mut self) {
        if self.status.is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Why LAMMPS failed: its exit status and the end of its log in `dir`.
fn failure(status: ExitStatus, dir: &Path) -> String {
    let log = std::fs::read_to_string(dir.join(export::LOG)).unwrap_or_default();
    let tail: Vec<&str> = log.lines().rev().take(8).collect();
    let tail: Vec<&str> = tail.into_iter().rev().collect();
    format!("LAMMPS ended with {status}; the end of its log:\n{}", tail.join("\n"))
}

impl Stepper for Stepping<'_> {
    fn engine(&self) -> Engine {
        Engine::Lammps
    }

    fn start(&mut self, _spec: &Spec, system: &System, steps: u64, cancel: &AtomicBool) -> Result<(), String> {
        let dir = tempfile::Builder::new()
            .prefix("rheolab-lammps-")
            .tempdir()
            .map_err(|e| format!("a working directory: {e}"))?;
        let header = vec!["run by a rheolab worker (--engine lammps)".to_string()];
        export::write(system, steps, 1, &header, dir.path()).map_err(|e| format!("exporting: {e:#}"))?;
        let (program, args) = match self.lammps.launcher.split_first() {
            Some((launcher, rest)) => (PathBuf::from(launcher), rest.to_vec()),
            None => (self.lammps.lmp.clone(), Vec::new()),
        };
        let mut command = Command::new(&program);
        command.args(&args);
        if !self.lammps.launcher.is_empty() {
            command.arg(&self.lammps.lmp);
        }
        let mut child = command
            .args(["-in", export::INPUT, "-log", export::LOG, "-screen", "none", "-nocite"])
            .current_dir(dir.path())
            .env("OMP_NUM_THREADS", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("starting {}: {e}", program.display()))?;
        // LAMMPS creates the dump at the setup of `run 0`; the frames are read as they come.
        let file = loop {
            let stop = |child: &mut Child| {
                let _ = child.kill();
                let _ = child.wait();
            };
            if cancel.load(Ordering::Relaxed) {
                stop(&mut child);
                return Err("cancelled while LAMMPS started".into());
            }
            if let Ok(file) = File::open(dir.path().join(export::DUMP)) {
                break file;
            }
            match child.try_wait() {
                Ok(Some(status)) if status.success() => return Err("LAMMPS ended without writing its dump".into()),
                Ok(Some(status)) => return Err(failure(status, dir.path())),
                Ok(None) => std::thread::sleep(POLL),
                Err(e) => {
                    stop(&mut child);
                    return Err(format!("waiting for LAMMPS: {e}"));
                }
            }
        };
        self.steps = steps;
        self.frames = Some(Frames::new(BufReader::new(Follow { file, child, status: None })));
        self.dir = Some(dir);
        Ok(())
    }

    fn advance(&mut self, system: &mut System) -> Result<(), String> {
        let frames = self.frames.as_mut().ok_or("LAMMPS was not started")?;
        let next = system.steps() + 1;
        // The setups of `run 0` and `run N` both write step 0.
        loop {
            match frames.next_frame()? {
                Some(frame) if frame.step < next => continue,
                Some(frame) if frame.step == next => {
                    dump::load(&frame, system)?;
                    // The last frame: LAMMPS ends (its log and output complete) before the run does.
                    return match &self.dir {
                        Some(dir) if next == self.steps => frames.reader_mut().get_mut().wait(dir.path()),
                        _ => Ok(()),
                    };
                }
                Some(frame) => return Err(format!("the dump jumps from step {} to {}", next - 1, frame.step)),
                None => {
                    return Err(match (frames.reader_mut().get_ref().status, &self.dir) {
                        (Some(status), Some(dir)) if !status.success() => failure(status, dir.path()),
                        _ => format!("the LAMMPS dump ends before step {next}"),
                    })
                }
            }
        }
    }

    fn warnings(&self) -> Vec<String> {
        self.note.iter().map(|n| n.to_string()).collect()
    }
}
