//! The report of a run (`docs/architecture.md` "Contracts"): status, the scene's result, the stability
//! verdict, the error against the exact answer, the groups, cost and provenance.

use serde::Serialize;
use serde_json::Value;

use crate::stability::Verdict;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Completed,
    Unstable,
    Failed,
    Cancelled,
}

/// The error of a run against an exact solution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// Which exact solution.
    pub name: String,
    /// Relative error (L2 for profiles, |ΔG*|/|G*| for moduli).
    pub error: f64,
}

/// The paper's dimensionless groups and the viscosity they use.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Groups {
    /// π1 = g ρ² h⁷ / μ² as the paper defines it (pipe): m⁴ with μ in Pa s, see `pi1_units`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pi1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pi1_units: Option<&'static str>,
    /// Galileo number g h³ / ν² (–): the dimensionless form of π1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ga: Option<f64>,
    /// π2 = μ h c³ / (g ε_CS) (–) (collapse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pi2: Option<f64>,
    /// Dynamic viscosity used (Pa s): the Morris μ, or μ from α by paper eq. 17.
    pub mu: f64,
    /// The artificial-viscosity α, when that is the model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
}

/// A run's report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub status: Status,
    pub scene: String,
    pub spec_hash: String,
    /// rheolab version that ran it.
    pub version: String,
    /// The normalised spec, every default filled in.
    pub spec: Value,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
    pub particle_steps_per_s: f64,
    pub stability: Verdict,
    pub reference: Option<Reference>,
    pub groups: Groups,
    /// The scene's measurements (what was measured up to the stop, for an unstable run).
    pub result: Value,
    /// Why a failed or cancelled run ended.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Report {
    /// The G′ and G″ (Pa) a rheometer table shows for an oscillatory run: corrected for
    /// fluid inertia where the correction exists, else the apparent ones; and whether they are
    /// the corrected ones.
    pub fn table_moduli(&self) -> (Option<f64>, Option<f64>, bool) {
        let num = |v: &Value, key: &str| v.get(key).and_then(Value::as_f64);
        match self.result.get("corrected").filter(|c| !c.is_null()) {
            Some(c) => (num(c, "g_storage"), num(c, "g_loss"), true),
            None => (num(&self.result, "g_storage"), num(&self.result, "g_loss"), false),
        }
    }
}

/// The code version stamped on reports.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
