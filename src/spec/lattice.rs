//! The `lattice` part of a spec: the lattice kind and constant, the SPH support radius and the
//! kernel.

use serde::{Deserialize, Serialize};

use super::Checker;
use crate::model::kernel::Shape;
use crate::model::{paper, LatticeKind};

/// The lattice, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct LatticeSpec {
    /// The lattice kind, `fcc`, `bcc` or `sc`; default `fcc`.
    #[schema(value_type = String, example = "fcc")]
    pub kind: LatticeKind,
    /// Lattice constant dL (m); default 2.5e-4.
    pub dl: f64,
    /// SPH support radius h (m), LAMMPS's `h`; default 1.95 dL.
    pub h: f64,
    /// A stabiliser: the SPH kernel, `lucy` (default, LAMMPS's) or `wendland_c2` (the 3D
    /// Wendland C2 kernel, free of the pairing instability: Dehnen & Aly 2012).
    #[serde(skip_serializing_if = "is_lucy")]
    #[schema(value_type = String, example = "lucy")]
    pub kernel: Shape,
}

/// Whether the kernel is the default one, left out of the canonical form (see
/// [`super::fluid`]'s `is_zero`).
fn is_lucy(shape: &Shape) -> bool {
    *shape == Shape::Lucy
}

/// The paper's lattice: FCC, dL = 2.5e-4 m, h = 1.95 dL (m, [`LatticeSpec::h_for`]), Lucy's
/// kernel.
impl Default for LatticeSpec {
    fn default() -> Self {
        let dl = 2.5e-4;
        LatticeSpec { kind: LatticeKind::Fcc, dl, h: LatticeSpec::h_for(dl), kernel: Shape::Lucy }
    }
}

impl LatticeSpec {
    /// The default support radius h (m) at the lattice constant `dl` (m): 1.95 dL.
    pub fn h_for(dl: f64) -> f64 {
        paper::H_PER_DL * dl
    }
}

/// The lattice as submitted: absent or null is the default.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLattice {
    kind: Option<String>,
    dl: Option<f64>,
    h: Option<f64>,
    kernel: Option<String>,
}

impl RawLattice {
    /// The lattice asked for, its defaults from [`LatticeSpec::default`]; errors go to `ck`.
    pub(super) fn parse(&self, ck: &mut Checker) -> LatticeSpec {
        let defaults = LatticeSpec::default();
        let kinds = [("fcc", LatticeKind::Fcc), ("bcc", LatticeKind::Bcc), ("sc", LatticeKind::Sc)];
        let kind = ck.choice("lattice.kind", self.kind.as_deref(), defaults.kind, &kinds);
        let dl = ck.positive("lattice.dl", self.dl.unwrap_or(defaults.dl));
        let h = self.h.unwrap_or(LatticeSpec::h_for(dl));
        ck.range("lattice.h", h, dl, true, 4.0 * dl);
        let kernels = [("lucy", Shape::Lucy), ("wendland_c2", Shape::WendlandC2)];
        let kernel = ck.choice("lattice.kernel", self.kernel.as_deref(), defaults.kernel, &kernels);
        LatticeSpec { kind, dl, h, kernel }
    }
}
