//! The elastic part of the model: U_CS (paper eq. 19, [`CosineSquared`]) plus U_Soft
//! (eq. 20, [`Soft`]), added over the short elastic neighbour lists (LAMMPS
//! `hybrid/overlay ... cosine/squared ... soft`). Fluid–fluid pairs always; fluid–wall pairs
//! when the scene anchors the sample to its walls.

use rayon::prelude::*;

use super::cosine_squared::CosineSquared;
use super::neighbours::NeighbourList;
use super::parallel::Scatter;
use super::soft::Soft;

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
        Self {
            cs: CosineSquared::new(eps_cs, std::f64::consts::SQRT_2 * dl / 2.0, dl),
            soft: Soft { eps: 0.4 * eps_cs, rc: 0.955 * dl },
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

    /// Adds the elastic pair forces (N) to `f`.
    pub fn add_forces(&self, x: &[[f64; 3]], list: &NeighbourList, f: &mut [[f64; 3]]) {
        let (cs_sq, soft_sq) = (self.cs.rc * self.cs.rc, self.soft.rc * self.soft.rc);
        let f = Scatter::new(f);
        list.par_blocks(|block| {
            for i in block {
                let xi = x[i];
                let mut acc = [0.0; 3];
                for &entry in list.elastic_neighbours(i) {
                    let (j, shift) = list.decode(entry);
                    let dx = [xi[0] - x[j][0] - shift[0], xi[1] - x[j][1] - shift[1], xi[2] - x[j][2] - shift[2]];
                    let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                    if rsq >= cs_sq && rsq >= soft_sq {
                        continue;
                    }
                    let r = rsq.sqrt();
                    let mut fpair = 0.0;
                    if rsq < cs_sq {
                        fpair += self.cs.fpair(r);
                    }
                    if rsq < soft_sq {
                        fpair += self.soft.fpair(r);
                    }
                    let force = [fpair * dx[0], fpair * dx[1], fpair * dx[2]];
                    acc[0] += force[0];
                    acc[1] += force[1];
                    acc[2] += force[2];
                    // SAFETY: j is a listed neighbour of i, inside this block's write set.
                    let fj = unsafe { f.at(j) };
                    fj[0] -= force[0];
                    fj[1] -= force[1];
                    fj[2] -= force[2];
                }
                // SAFETY: i belongs to this block.
                let fi = unsafe { f.at(i) };
                fi[0] += acc[0];
                fi[1] += acc[1];
                fi[2] += acc[2];
            }
        });
    }

    /// Total elastic energy Σ_pairs (U_CS + U_Soft) (J).
    pub fn energy(&self, x: &[[f64; 3]], list: &NeighbourList) -> f64 {
        let (cs_sq, soft_sq) = (self.cs.rc * self.cs.rc, self.soft.rc * self.soft.rc);
        let per_particle: Vec<f64> = (0..x.len())
            .into_par_iter()
            .map(|i| {
                let mut u = 0.0;
                for &entry in list.elastic_neighbours(i) {
                    let (j, shift) = list.decode(entry);
                    let dx: [f64; 3] = std::array::from_fn(|a| x[i][a] - x[j][a] - shift[a]);
                    let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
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
