//! Scenes: the experiments built on the engine. Each scene is one file that owns its geometry
//! and drive (parsed, validated, defaulted), its particle estimate and default duration, its
//! build from the run plan the runner hands it, what it samples, its typed result with the
//! figures and table rows drawn from it, and its dimensionless groups. [`run`] knows only the
//! [`Scene`] and [`Probe`] traits; [`setup`] holds what the scenes share.
//!
//! Adding a scene: its file, and one line in the `scenes!` list below.

pub mod bulk;
pub mod channel;
pub mod collapse;
pub mod creep;
pub mod hydrostatic;
pub mod oscillatory_shear;
pub mod pipe;
pub mod run;
pub mod setup;
pub mod slab;
pub mod steady_shear;
pub mod stress_relaxation;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::openapi::{schema::Schema, Ref, RefOr};
use utoipa::ToSchema;

use crate::analysis::analytic::Reference;
use crate::analysis::groups::Groups;
use crate::analysis::predicted::Predicted;
use crate::model::{System, WallModel};
use crate::plot::svg::Figure;
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};
use crate::table::Tables;

/// A scene with its geometry and drive, as a validated spec holds it.
pub trait Scene: std::fmt::Debug + Send + Sync {
    /// The scene's name in specs and reports (`oscillatory_shear`, `pipe` …).
    fn name(&self) -> &'static str;
    /// The geometry as the normalised spec shows it, every default filled in.
    fn geometry(&self) -> Value;
    /// The drive as the normalised spec shows it, every default filled in.
    fn drive(&self) -> Value;
    /// Particles the scene will hold on `lattice`, fluid and walls, estimated from its
    /// volumes before anything is built (so that an oversized spec is refused first).
    fn estimated_particles(&self, lattice: &LatticeSpec) -> f64;
    /// The simulated time (s) when the spec gives none, for a fluid of kinematic viscosity
    /// `nu` (m²/s).
    fn default_t_end(&self, nu: f64) -> f64;
    /// Checks a `run.t_end` (s) the spec gives; `default` (s) is [`Scene::default_t_end`],
    /// `until_steady` whether `t_end` is the cap of a run extended until steady.
    fn check_t_end(&self, t_end: f64, _default: f64, _until_steady: bool, ck: &mut Checker) {
        ck.positive("run.t_end", t_end);
    }
    /// The periodic lengths as built on `lattice` (m), by the spec field that sets them: the
    /// spec checks them against an elastic cutoff beyond h.
    fn periodic_lengths(&self, _lattice: &LatticeSpec) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    /// Whether the elastic pairs act on the walls when `fluid.elastic_walls` is not given.
    fn elastic_walls(&self) -> bool {
        true
    }
    /// The wall model when `run.walls` is not given.
    fn walls(&self) -> WallModel {
        WallModel::NoSlip
    }
    /// The body acceleration (m/s²) on the fluid.
    fn body_force(&self) -> [f64; 3] {
        [0.0; 3]
    }
    /// Builds the scene at t = 0 for the run `plan` (its dt and step count, decided once by
    /// the runner), with what it will measure.
    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>);
    /// Adds the scene's own predictions to `p`, whose modulus, viscosity and yield point are
    /// set.
    fn predict(&self, _spec: &Spec, _p: &mut Predicted) {}
    /// Adds the dimensionless groups that apply to the scene.
    fn groups(&self, _spec: &Spec, _groups: &mut Groups) {}
}

/// The wall model a stored report written before reports named one ran with: LAMMPS's, the
/// only one there was.
fn walls_of_older_reports() -> WallModel {
    WallModel::Lammps
}

/// What a built scene measures while it runs.
pub trait Probe {
    /// Velocity scale and gap loading for the pre-flight.
    fn scales(&self) -> Scales;
    /// The scene's own pre-flight warnings.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
    /// Energy scale (J) of the drift monitor; `None` for scenes that put energy in.
    fn energy_scale(&self, _system: &System) -> Option<f64> {
        None
    }
    /// Whether the lattice-disruption monitor applies.
    fn watch_voids(&self) -> bool {
        true
    }
    /// Called at step 0 and after every step; samples what the scene needs.
    fn sample(&mut self, system: &System);
    /// Whether the run has reached the state the scene's analysis assumes, from what was
    /// sampled so far; `None` for a scene that assumes none (`run.until_steady` then runs to
    /// `run.t_end`).
    fn steady(&mut self, _system: &System) -> Option<bool> {
        None
    }
    /// The scene's result and its error against an exact solution, from what was sampled;
    /// `complete` is false when the run stopped early.
    fn finish(&mut self, system: &System, complete: bool) -> (Result, Option<Reference>);
}

/// What the readers of a result take from it: its figures, its table rows, its summary.
pub trait Readout {
    /// The names of its figures.
    fn figure_names(&self) -> Vec<String>;
    /// One figure by name, `None` for a name it has not.
    fn figure(&self, name: &str) -> Option<Figure>;
    /// One figure by name, knowing the run's error against its exact solution (`reference`),
    /// which bounds what a figure may claim of a measure near zero; [`Readout::figure`] for a
    /// scene whose figures need no such bound.
    fn figure_knowing(&self, name: &str, _reference: Option<&Reference>) -> Option<Figure> {
        self.figure(name)
    }
    /// Its rows of the result tables.
    fn tables(&self) -> Tables {
        Tables::default()
    }
    /// The numbers a summary prints, each with its unit.
    fn summary(&self) -> Vec<Fact>;
}

/// One line of a summary: a name and a value with its unit. It serialises as `{name, value,
/// unit}` or `{name, text}`, the run page's rows.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Fact {
    /// What it is (`G′ corrected`, `τ`).
    pub name: &'static str,
    #[serde(flatten)]
    pub value: Quantity,
}

/// A value in a summary.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Quantity {
    /// A number (null where not finite) and its unit (`Pa`, `m/s`; "" for a pure number).
    Number { value: f64, unit: &'static str },
    /// A word (a regime, yes or no).
    Text { text: String },
}

impl Fact {
    pub fn number(name: &'static str, value: f64, unit: &'static str) -> Fact {
        Fact { name, value: Quantity::Number { value, unit } }
    }
    pub fn text(name: &'static str, value: impl Into<String>) -> Fact {
        Fact { name, value: Quantity::Text { text: value.into() } }
    }
}

/// The [`Scene`] methods a shear cell (plates, or a bulk box) takes from its `geometry` and
/// `drive` fields: its name, both parts as the normalised spec shows them, and the geometry's
/// periodic lengths and particle estimate.
macro_rules! plate_parts {
    ($name:literal) => {
        fn name(&self) -> &'static str {
            $name
        }

        fn geometry(&self) -> serde_json::Value {
            serde_json::json!(self.geometry)
        }

        fn drive(&self) -> serde_json::Value {
            serde_json::json!(self.drive)
        }

        fn periodic_lengths(&self, lattice: &crate::spec::LatticeSpec) -> Vec<(&'static str, f64)> {
            self.geometry.periodic_lengths(lattice)
        }

        fn estimated_particles(&self, lattice: &crate::spec::LatticeSpec) -> f64 {
            self.geometry.estimated_particles(lattice)
        }
    };
}
use plate_parts;

/// A scene's parser of the spec's `geometry` and `drive` on a lattice: errors go to the
/// checker, `None` when the parts are invalid.
pub type Parse = fn(&Value, &Value, &LatticeSpec, &mut Checker) -> Option<Box<dyn Scene>>;

/// The contract's schema of a spec part: collects the part's schema and those it names into
/// the list and gives a reference to it.
pub type PartSchema = fn(&mut Vec<(String, RefOr<Schema>)>) -> Ref;

/// [`PartSchema`] of `T`.
pub fn part_schema<T: ToSchema>(schemas: &mut Vec<(String, RefOr<Schema>)>) -> Ref {
    schemas.push((T::name().into(), T::schema()));
    T::schemas(schemas);
    Ref::from_schema_name(T::name())
}

/// A registry entry: a scene's name, its parser, and the schemas of its geometry and drive.
pub struct Entry {
    pub name: &'static str,
    pub parse: Parse,
    pub geometry: PartSchema,
    pub drive: PartSchema,
}

macro_rules! scenes {
    ($($name:literal => $module:ident :: $variant:ident { geometry: $geometry:ty, drive: $drive:ty }),* $(,)?) => {
        /// Every scene, by name.
        pub const SCENES: &[Entry] = &[$(Entry {
            name: $name,
            parse: $module::parse,
            geometry: part_schema::<$geometry>,
            drive: part_schema::<$drive>,
        }),*];

        /// A run's result, typed by scene. It serialises as the report's `scene` (the name)
        /// and `result` (the scene's result) and reads back from them.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
        #[schema(as = SceneResult)]
        #[serde(tag = "scene", content = "result")]
        pub enum Result {
            $(#[serde(rename = $name)] $variant($module::Result)),*
        }

        impl Result {
            /// The scene's name.
            pub fn scene(&self) -> &'static str {
                match self {
                    $(Result::$variant(_) => $name),*
                }
            }

            /// The result's figures, table rows and summary.
            pub fn readout(&self) -> &dyn Readout {
                match self {
                    $(Result::$variant(r) => r),*
                }
            }
        }
    };
}

scenes! {
    "oscillatory_shear" => oscillatory_shear::OscillatoryShear { geometry: bulk::ShearGeometry, drive: oscillatory_shear::Drive },
    "pipe" => pipe::Pipe { geometry: pipe::Geometry, drive: pipe::Drive },
    "collapse" => collapse::Collapse { geometry: collapse::Geometry, drive: collapse::Drive },
    "channel" => channel::Channel { geometry: slab::Plates, drive: channel::Drive },
    "steady_shear" => steady_shear::SteadyShear { geometry: bulk::ShearGeometry, drive: steady_shear::Drive },
    "stress_relaxation" => stress_relaxation::StressRelaxation { geometry: bulk::ShearGeometry, drive: stress_relaxation::Drive },
    "creep" => creep::Creep { geometry: slab::Plates, drive: creep::Drive },
}
