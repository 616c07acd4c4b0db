//! The elastic part of the model: U_CS (paper eq. 19, [`CosineSquared`]) plus U_Soft
//! (eq. 20, [`Soft`]), added pair by pair (LAMMPS `hybrid/overlay ... cosine/squared ...
//! soft`). Fluid–fluid pairs always; fluid–wall pairs when the scene anchors the sample to its
//! walls. The forces are summed inside the SPH pair loop ([`PairPotential`]), over the same
//! neighbour list, so the elastic part costs no pass of its own.

use pulp::Simd;
use rayon::prelude::*;

use super::cosine_squared::CosineSquared;
use super::lanes::Lanes;
use super::neighbours::NeighbourList;
use super::particles::Kind;
use super::soft::Soft;
use super::{paper, LatticeKind};

/// A conservative pair force that the SPH pair loop adds to each pair, composed at compile
/// time: [`Elastic`], or [`NoPotential`], which compiles to nothing.
pub trait PairPotential: Copy + Sync + Send {
    /// Whether there is a potential at all; `false` removes it from the pair loop.
    const ACTIVE: bool;
    /// Square of the cutoff (m²): pairs at or beyond it feel nothing.
    fn cutoff_sq(&self) -> f64;
    /// Whether it acts between fluid and wall particles too (else between fluid ones only;
    /// never between two walls).
    fn acts_on_walls(&self) -> bool;
    /// −(1/r) dU/dr (N/m) at distance `r` (m), with `rsq` = r² (m²), lane by lane: the factor
    /// that multiplies x_ij in the force on i. Only lanes with r² < [`PairPotential::cutoff_sq`]
    /// are read.
    fn fpair<S: Simd>(&self, rsq: Lanes<S>, r: Lanes<S>) -> Lanes<S>;
}

/// No pair potential (ε_CS = 0).
#[derive(Clone, Copy, Debug)]
pub struct NoPotential;

impl PairPotential for NoPotential {
    const ACTIVE: bool = false;

    fn cutoff_sq(&self) -> f64 {
        0.0
    }

    fn acts_on_walls(&self) -> bool {
        false
    }

    fn fpair<S: Simd>(&self, rsq: Lanes<S>, _: Lanes<S>) -> Lanes<S> {
        rsq * 0.0
    }
}

/// The combined elastic pair potential.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    pub cs: CosineSquared,
    pub soft: Soft,
    /// Whether fluid–wall pairs feel the potential (anchoring the sample to its walls).
    pub walls: bool,
}

impl Elastic {
    /// The paper's Table 1 defaults on an FCC lattice of constant `dl` (m): σ = √2 dL/2,
    /// rc_CS = dL, rc_Soft = 0.955 rc_CS, ε_Soft = 0.4 ε_CS, for depth `eps_cs` (J).
    pub fn paper_fcc(eps_cs: f64, dl: f64, walls: bool) -> Self {
        let l = paper::elastic_lengths(LatticeKind::Fcc);
        Self {
            cs: CosineSquared::new(eps_cs, l.sigma * dl, l.rc_cs * dl),
            soft: Soft::new(paper::EPS_SOFT_PER_EPS_CS * eps_cs, l.rc_soft_per_rc_cs * l.rc_cs * dl),
            walls,
        }
    }

    /// The larger of the two cutoffs (m).
    pub fn cutoff(&self) -> f64 {
        self.cs.rc.max(self.soft.rc)
    }

    /// The largest curvature |U''| of the two terms summed (J/m²): an upper bound for the
    /// stiffness of one elastic bond.
    pub fn max_curvature(&self) -> f64 {
        self.cs.max_curvature() + self.soft.max_curvature()
    }

    /// Total elastic energy Σ_pairs (U_CS + U_Soft) (J) at positions `x` (m) of particles of
    /// kinds `kind`.
    pub fn energy(&self, x: &[[f64; 3]], kind: &[Kind], list: &NeighbourList) -> f64 {
        let (cs_sq, soft_sq) = (self.cs.rc * self.cs.rc, self.soft.rc * self.soft.rc);
        let per_particle: Vec<f64> = (0..x.len())
            .into_par_iter()
            .map(|i| {
                let mut u = 0.0;
                for &entry in list.neighbours(i) {
                    let (j, shift) = list.decode(entry);
                    let dx: [f64; 3] = std::array::from_fn(|a| x[i][a] - x[j][a] - shift[a]);
                    let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                    if rsq >= self.cutoff_sq() || !(self.walls || kind[i] == Kind::Fluid && kind[j] == Kind::Fluid) {
                        continue;
                    }
                    let r = rsq.sqrt();
                    if rsq < cs_sq {
                        u += self.cs.energy(r);
                    }
                    if rsq < soft_sq {
                        u += self.soft.energy(r);
                    }
                }
                u
            })
            .collect();
        per_particle.iter().sum::<f64>()
    }
}

impl PairPotential for Elastic {
    const ACTIVE: bool = true;

    #[inline(always)]
    fn cutoff_sq(&self) -> f64 {
        self.cutoff() * self.cutoff()
    }

    #[inline(always)]
    fn acts_on_walls(&self) -> bool {
        self.walls
    }

    #[inline(always)]
    fn fpair<S: Simd>(&self, rsq: Lanes<S>, r: Lanes<S>) -> Lanes<S> {
        let force = self.cs.force_lanes(r).where_below(rsq, self.cs.rc * self.cs.rc)
            + self.soft.force_lanes(r).where_below(rsq, self.soft.rc * self.soft.rc);
        // One division for both terms; r = 0 (coincident particles) feels nothing, as in LAMMPS.
        (force / r).where_above(r, 0.0)
    }
}
