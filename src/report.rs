//! The report of a run: status, the scene's typed result, the stability verdict, the error
//! against the exact answer, the groups, cost and provenance. It serialises to the stored and
//! served JSON and reads back from it.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::analysis::analytic::Reference;
use crate::analysis::groups::Groups;
use crate::analysis::numbers::number;
use crate::scene;
use crate::spec::Engine;
use crate::stability::Verdict;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Completed,
    Unstable,
    Failed,
    Cancelled,
}

/// A run's report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Report {
    pub status: Status,
    /// The scene's name (`scene`) and its measurements (`result`; what was measured up to
    /// the stop, for an unstable run).
    #[serde(flatten)]
    pub result: scene::Result,
    pub spec_hash: String,
    /// rheolab version that ran it.
    pub version: String,
    /// The engine that stepped it, `rheolab` or `lammps` (a report stored before engines
    /// were named reads back as `rheolab`, the only one there was).
    #[serde(default)]
    #[schema(value_type = String, example = "rheolab")]
    pub engine: Engine,
    /// The normalised spec, every default filled in.
    #[schema(value_type = Object)]
    pub spec: Value,
    pub particles: usize,
    pub steps: u64,
    /// Wall time of the run, its build included (s).
    #[serde(deserialize_with = "number")]
    pub wall_time_s: f64,
    #[serde(deserialize_with = "number")]
    pub particle_steps_per_s: f64,
    pub stability: Verdict,
    pub reference: Option<Reference>,
    pub groups: Groups,
    /// Why a failed or cancelled run ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The code version stamped on reports.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(test)]
mod tests {
    use super::*;
    use utoipa::PartialSchema;

    #[test]
    fn the_report_schema_holds_the_typed_result_of_every_scene() {
        let report = serde_json::to_string(&Report::schema()).unwrap();
        for name in ["SceneResult", "Verdict", "Groups", "Reference"] {
            assert!(report.contains(&format!("#/components/schemas/{name}")), "{name} missing from {report}");
        }
        let result = serde_json::to_string(&scene::Result::schema()).unwrap();
        for name in ["OscillatoryShearResult", "PipeResult", "CollapseResult", "ChannelResult", "\"scene\""] {
            assert!(result.contains(name), "{name} missing from {result}");
        }
    }
}
