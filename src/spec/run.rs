//! The `run` part of a spec: how long, at what step, with which walls and engine, and what it
//! writes.

use serde::{Deserialize, Serialize};

use super::Checker;
#[cfg(doc)]
use super::Spec;
use crate::model::WallModel;

/// The engine that steps a run: rheolab's own, or LAMMPS on the exported input
/// ([`crate::lammps`]), whose frames go through the same analysis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    #[default]
    Rheolab,
    Lammps,
}

impl Engine {
    /// The name specs and reports use: `rheolab` or `lammps`.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rheolab => "rheolab",
            Engine::Lammps => "lammps",
        }
    }
}

/// The format of a run's particle snapshots ([`crate::vtk`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotFormat {
    /// VTK XML unstructured grids (`.vtu`, binary appended data) and a `.pvd` series.
    #[default]
    Vtu,
    /// Legacy VTK POLYDATA in ASCII (`.vtk`).
    VtkLegacy,
}

/// How to run, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct RunSpec {
    /// Simulated time (s); default by scene (oscillatory shear: set by `drive.periods`).
    pub t_end: f64,
    /// Time step (s); default `None`: the smallest stability limit. Either way it is shrunk
    /// to divide `t_end` into whole steps.
    pub dt: Option<f64>,
    /// Use `dt` even above a stability limit; default false.
    pub force_dt: bool,
    /// Extend the run until the scene's steady-state criterion holds, up to `t_end` (the cap);
    /// default false. Oscillatory shear runs at least `drive.periods` and takes `t_end` (≥
    /// their duration) as its cap.
    pub until_steady: bool,
    /// Rayon threads for this run; default `None`: every core. Not part of the hash: results
    /// do not depend on it.
    pub threads: Option<usize>,
    /// Write a snapshot every this many steps (with `--out`); default `None`: none.
    pub snapshot_every: Option<u64>,
    /// The snapshots' format, `vtu` (VTK XML with a `.pvd` series; the default, `None`) or
    /// `vtk_legacy` (ASCII). Not part of the hash: output only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapshot_format: Option<SnapshotFormat>,
    /// The wall model, `no_slip` (Adami, Hu & Adams 2012: the no-slip plane is the nominal
    /// wall) or `lammps` (LAMMPS's `sph/stationary` walls, no slip about 0.4 dL outside it);
    /// default by scene: `no_slip`, except `lammps` for the collapse (the paper's box).
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// The engine asked for, `rheolab` (default) or `lammps` (only a worker started with
    /// `--engine lammps` claims it; LAMMPS has no no-slip walls, so it runs `walls = lammps`).
    /// Part of the hash when it is LAMMPS ([`Spec::canonical_hash`]).
    #[schema(value_type = String, example = "rheolab")]
    pub engine: Engine,
}

/// A run of no length yet (`t_end` NaN s: the scene gives it): the smallest stable step, no
/// extension to a steady state, every core, no snapshots, no-slip walls, rheolab's engine.
impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            t_end: f64::NAN,
            dt: None,
            force_dt: false,
            until_steady: false,
            threads: None,
            snapshot_every: None,
            snapshot_format: None,
            walls: WallModel::NoSlip,
            engine: Engine::Rheolab,
        }
    }
}

/// The run as submitted: absent or null is the default.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRun {
    t_end: Option<f64>,
    dt: Option<f64>,
    force_dt: Option<bool>,
    until_steady: Option<bool>,
    threads: Option<usize>,
    snapshot_every: Option<u64>,
    snapshot_format: Option<SnapshotFormat>,
    walls: Option<String>,
    engine: Option<String>,
}

impl RawRun {
    /// The simulated time (s) asked for, if any.
    pub(super) fn t_end(&self) -> Option<f64> {
        self.t_end
    }

    /// Whether the run is to be extended to a steady state.
    pub(super) fn until_steady(&self) -> bool {
        self.until_steady.unwrap_or(RunSpec::default().until_steady)
    }

    /// The run asked for, lasting `t_end` (s), its defaults from [`RunSpec::default`] and, for
    /// the walls, the scene's (`scene_walls`); errors go to `ck`.
    pub(super) fn parse(&self, t_end: f64, scene_walls: Option<WallModel>, ck: &mut Checker) -> RunSpec {
        let d = RunSpec::default();
        if let Some(dt) = self.dt {
            ck.range("run.dt", dt, 0.0, false, if t_end.is_finite() { t_end.max(0.0) } else { f64::INFINITY });
        }
        if let Some(n) = self.threads {
            ck.range("run.threads", n as f64, 1.0, true, 1024.0);
        }
        if let Some(n) = self.snapshot_every {
            ck.range("run.snapshot_every", n as f64, 1.0, true, f64::INFINITY);
        }
        let walls = [("no_slip", WallModel::NoSlip), ("lammps", WallModel::Lammps)];
        let walls = match self.walls.as_deref() {
            None => scene_walls.unwrap_or(d.walls),
            given => ck.choice("run.walls", given, d.walls, &walls),
        };
        let engines = [("rheolab", Engine::Rheolab), ("lammps", Engine::Lammps)];
        let engine = ck.choice("run.engine", self.engine.as_deref(), d.engine, &engines);
        RunSpec {
            t_end,
            dt: self.dt,
            force_dt: self.force_dt.unwrap_or(d.force_dt),
            until_steady: self.until_steady(),
            threads: self.threads,
            snapshot_every: self.snapshot_every,
            snapshot_format: self.snapshot_format,
            walls,
            engine,
        }
    }
}
