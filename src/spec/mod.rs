//! Experiment specs: the JSON a user submits (`scene`, `fluid`, `lattice`, `geometry`,
//! `drive`, `run`), validated, with the paper's defaults filled in, and a canonical hash of the
//! normalised form. The common parts (fluid, lattice, run) are parsed here; the scene parts
//! (geometry, drive) by the scene the spec names ([`crate::scene::SCENES`]).
//!
//! Unknown fields are an error; null or absent means the default. Every numeric field is
//! checked, and an error names the dotted field, the value and the allowed range.

mod errors;
mod fluid;
mod lattice;
mod run;

use std::sync::Arc;

use serde::Deserialize;
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

pub use errors::{Checker, SpecError, SpecErrors};
pub use fluid::{Fluid, MAX_CUTOFF_PER_DL};
pub use lattice::LatticeSpec;
pub use run::{Engine, RunSpec, SnapshotFormat};

use crate::analysis::effective_viscosity;
use crate::model::{paper, ViscosityModel};
use crate::scene::{self, Scene};

/// A validated spec with every default filled in.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The scene with its geometry and drive.
    pub scene: Arc<dyn Scene>,
    pub fluid: Fluid,
    pub lattice: LatticeSpec,
    pub run: RunSpec,
}

/// The spec as submitted: the scene parts stay JSON until the scene is known.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    scene: String,
    #[serde(default)]
    fluid: fluid::RawFluid,
    #[serde(default)]
    lattice: lattice::RawLattice,
    #[serde(default)]
    geometry: Value,
    #[serde(default)]
    drive: Value,
    #[serde(default)]
    run: run::RawRun,
}

/// SHA-256 of `bytes` as lower-case hex: the form of every identity hash the store keeps.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The largest number of particles a spec may ask for (about 1 kB each with neighbour lists).
pub const MAX_PARTICLES: usize = 5_000_000;

impl Spec {
    /// Validates a spec given as JSON, part by part: the lattice, the fluid on it, the scene's
    /// geometry and drive, what of the fluid waits for the scene, then the run. Every error is
    /// collected, in that order.
    pub fn from_value(value: Value) -> Result<Spec, SpecErrors> {
        let mut ck = Checker::default();
        let raw: RawSpec = ck.part("", &value).ok_or_else(|| SpecErrors(std::mem::take(&mut ck.0)))?;
        let lattice = raw.lattice.parse(&mut ck);
        let mut fluid = raw.fluid.parse(&lattice, &mut ck);
        let scene = raw.scene(&lattice, &mut ck);
        raw.fluid.finish(&mut fluid, scene.as_ref().map(|s| s.elastic_walls()), &mut ck);
        let mut t_end = RunSpec::default().t_end;
        if let Some(scene) = scene.as_deref() {
            t_end = raw.t_end(scene, &fluid, &lattice, &mut ck);
            check_size(scene, &fluid, &lattice, &mut ck);
        }
        let run = raw.run.parse(t_end, scene.as_ref().map(|s| s.walls()), &mut ck);
        match scene {
            Some(scene) if ck.0.is_empty() => Ok(Spec { scene: Arc::from(scene), fluid, lattice, run }),
            _ => Err(SpecErrors(ck.0)),
        }
    }

    /// The normalised spec as JSON: every default filled in, in the contract's layout.
    pub fn to_value(&self) -> Value {
        json!({
            "scene": self.scene.name(),
            "fluid": self.fluid,
            "lattice": self.lattice,
            "geometry": self.scene.geometry(),
            "drive": self.scene.drive(),
            "run": self.run,
        })
    }

    /// SHA-256 (hex) of the normalised spec without `run.threads` (results do not depend on
    /// the thread count), `run.snapshot_every` and `run.snapshot_format` (output only). `run.engine` is part of it
    /// when it is not rheolab's own (left out then, so that the hashes of every spec stored
    /// before it counted stay as they were): a LAMMPS run is other work, routed to other
    /// workers, and never stands in for a native one nor takes a native one's result. Keys are
    /// sorted, numbers printed shortest-round-trip, so equal specs hash equally however they
    /// were written.
    pub fn canonical_hash(&self) -> String {
        let mut v = self.to_value();
        if let Some(run) = v.get_mut("run").and_then(Value::as_object_mut) {
            run.remove("threads");
            run.remove("snapshot_every");
            run.remove("snapshot_format");
            if self.run.engine == Engine::Rheolab {
                run.remove("engine");
            }
        }
        sha256_hex(v.to_string().as_bytes())
    }

    /// Particles the scene will hold, fluid and walls, estimated from its volumes without
    /// building it.
    pub fn estimated_particles(&self) -> f64 {
        self.scene.estimated_particles(&self.lattice)
    }

    /// Kinematic viscosity ν (m²/s): μ/ρ0, with the effective μ ([`Spec::dynamic_viscosity`]).
    pub fn kinematic_viscosity(&self) -> f64 {
        self.dynamic_viscosity() / self.fluid.rho0
    }

    /// Dynamic viscosity μ (Pa s) the fluid shows: the Morris μ, or for the artificial
    /// viscosity eq. 17's μ times the calibrated μ_eff/μ_eq17 of the lattice and h/dL
    /// ([`crate::analysis::effective_viscosity`]; eq. 17 unchanged where none is calibrated).
    pub fn dynamic_viscosity(&self) -> f64 {
        match self.fluid.viscosity {
            ViscosityModel::Morris { mu } => mu,
            ViscosityModel::Artificial { alpha } => {
                self.eq17_viscosity().unwrap_or(f64::NAN) * artificial_ratio(&self.lattice, alpha).unwrap_or(1.0)
            }
        }
    }

    /// Eq. 17's μ = α c h ρ0 / 10 (Pa s) of an artificial viscosity; `None` for Morris.
    pub fn eq17_viscosity(&self) -> Option<f64> {
        match self.fluid.viscosity {
            ViscosityModel::Morris { .. } => None,
            ViscosityModel::Artificial { alpha } => {
                Some(paper::artificial_mu(alpha, self.fluid.c, self.lattice.h, self.fluid.rho0))
            }
        }
    }

    /// Whether the viscosity is an artificial one without a calibration on this lattice
    /// (simple cubic): its μ is then eq. 17's, unchanged.
    pub fn uncalibrated_viscosity(&self) -> bool {
        matches!(self.fluid.viscosity, ViscosityModel::Artificial { alpha } if artificial_ratio(&self.lattice, alpha).is_none())
    }
}

/// μ_eff/μ_eq17 (–) of the artificial viscosity `alpha` (–) on `lattice`.
fn artificial_ratio(lattice: &LatticeSpec, alpha: f64) -> Option<f64> {
    effective_viscosity::ratio(lattice.kind, lattice.h / lattice.dl, alpha)
}

impl RawSpec {
    /// The simulated time (s) asked for, checked by `scene`, or the scene's default for the
    /// fluid's viscosity ([`default_nu`]).
    fn t_end(&self, scene: &dyn Scene, fluid: &Fluid, lattice: &LatticeSpec, ck: &mut Checker) -> f64 {
        let t_default = scene.default_t_end(default_nu(fluid, lattice));
        match self.run.t_end() {
            Some(t) => {
                scene.check_t_end(t, t_default, self.run.until_steady(), ck);
                t
            }
            None => t_default,
        }
    }

    /// The scene the spec names, its geometry and drive parsed by it ([`scene::SCENES`]).
    fn scene(&self, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
        match scene::SCENES.iter().find(|s| s.name == self.scene) {
            Some(entry) => (entry.parse)(&self.geometry, &self.drive, lattice, ck),
            None => {
                let names: Vec<String> = scene::SCENES.iter().map(|s| format!("{:?}", s.name)).collect();
                ck.fail("scene", format!("{:?}", self.scene), format!("one of {}", names.join(", ")));
                None
            }
        }
    }
}

/// The kinematic viscosity ν (m²/s) a scene's default `t_end` is set by: μ/ρ0, or eq. 17's
/// α c h / 10 without ρ (which μ/ρ0 rounds differently) times the calibrated ratio.
fn default_nu(fluid: &Fluid, lattice: &LatticeSpec) -> f64 {
    match fluid.viscosity {
        ViscosityModel::Morris { mu } => mu / fluid.rho0,
        ViscosityModel::Artificial { alpha } => {
            paper::artificial_mu(alpha, fluid.c, lattice.h, 1.0) * artificial_ratio(lattice, alpha).unwrap_or(1.0)
        }
    }
}

/// Checks that `scene` as built holds the longest elastic cutoff and the lists' skin in each
/// periodic length, and at most [`MAX_PARTICLES`] particles.
fn check_size(scene: &dyn Scene, fluid: &Fluid, lattice: &LatticeSpec, ck: &mut Checker) {
    let (h, reach) = (lattice.h, fluid.rc_cs.max(fluid.rc_soft));
    if fluid.eps_cs > 0.0 && reach > h {
        let needed = reach + paper::SKIN_PER_H * h;
        for (field, length) in scene.periodic_lengths(lattice) {
            if length < needed {
                ck.fail(
                    field,
                    length,
                    format!(
                        "as built, below the {needed:e} m the elastic cutoff and the skin need: must be at least that"
                    ),
                );
            }
        }
    }
    let n = scene.estimated_particles(lattice);
    if n > MAX_PARTICLES as f64 {
        ck.fail(
            "geometry",
            format!("about {n:.3e} particles"),
            format!(
                "at most {MAX_PARTICLES} particles (about 1 kB each): use a larger lattice.dl or a smaller geometry"
            ),
        );
    }
}

/// The material of a normalised spec (JSON): its `fluid` and `lattice`, without the choices
/// that belong to the test rather than the sample (`fluid.elastic_walls`, whether the network
/// holds on to the plates; `fluid.density_sum_every`, a numerical option). Runs of different
/// scenes share it when they test the same sample, as a lab's steady-shear, oscillatory and pipe
/// tests of one gel do.
pub fn material(spec: &Value) -> Value {
    let mut fluid = spec.get("fluid").cloned().unwrap_or(Value::Null);
    if let Some(f) = fluid.as_object_mut() {
        f.remove("elastic_walls");
        f.remove("density_sum_every");
    }
    json!({"fluid": fluid, "lattice": spec.get("lattice").cloned().unwrap_or(Value::Null)})
}

#[cfg(test)]
mod tests {
    use super::*;
    use utoipa::PartialSchema;

    #[test]
    fn the_fluid_schema_describes_each_field_with_its_unit_and_default() {
        let schema = serde_json::to_value(Fluid::schema()).unwrap();
        let properties = &schema["properties"];
        for (field, words) in
            [("rho0", "(kg/m³); default 1000"), ("c", "(m/s)"), ("eps_cs", "(J)"), ("sigma", "Table 1")]
        {
            let description = properties[field]["description"].as_str().unwrap_or_default();
            assert!(description.contains(words), "{field}: {description:?} in {schema}");
        }
        assert!(properties.get("viscosity").is_some(), "{schema}");
        let lattice = serde_json::to_value(LatticeSpec::schema()).unwrap();
        assert_eq!(lattice["properties"]["kind"]["type"], "string", "{lattice}");
    }

    /// Found by schemathesis: a modulus beside a negative cutoff reached the Born sum, which
    /// asserts rc > σ, and the server answered 500.
    #[test]
    fn a_modulus_beside_bad_elastic_lengths_is_refused_by_field_not_converted() {
        let e = Spec::from_value(serde_json::json!({
            "scene": "channel",
            "fluid": {"modulus": 1.0, "rc_cs": -1.0},
            "geometry": {"gap": 5e-3, "length_x": 1e-3, "length_z": 1e-3},
            "drive": {"body_force": 1e-3}
        }))
        .expect_err("a negative cutoff")
        .to_string();
        assert!(e.contains("fluid.rc_cs"), "{e}");
    }

    #[test]
    fn runs_of_one_sample_in_different_tests_share_a_material_and_a_new_viscosity_is_another() {
        let of = |scene: &str, mu: f64, elastic_walls: bool| {
            material(&serde_json::json!({
                "scene": scene,
                "fluid": {"rho0": 1000.0, "eps_cs": 1e-14, "elastic_walls": elastic_walls, "density_sum_every": 0,
                          "viscosity": {"model": "morris", "mu": mu}},
                "lattice": {"kind": "fcc", "dl": 2.5e-4},
                "geometry": {"gap": 1e-3}
            }))
        };
        assert_eq!(of("steady_shear", 3e-3, true), of("pipe", 3e-3, false));
        assert_ne!(of("steady_shear", 3e-3, true), of("steady_shear", 1e-3, true));
    }
}
