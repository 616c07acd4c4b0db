//! The repulsive soft potential, paper eq. 20 (LAMMPS `pair soft`, `docs/lammps.md` §9.2):
//!
//! U(r) = A (1 + cos(π r / rc)) for r < rc, with A = ε_Soft.

use std::f64::consts::PI;

use pulp::Simd;

use super::lanes::{on_one, Lanes};

/// Parameters of U_Soft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Soft {
    /// Prefactor ε_Soft = A (J).
    pub eps: f64,
    /// Cutoff rc_Soft (m).
    pub rc: f64,
    /// π/rc (1/m).
    phase: f64,
}

impl Soft {
    /// U_Soft with prefactor `eps` (J) and cutoff `rc` (m).
    pub fn new(eps: f64, rc: f64) -> Self {
        Self { eps, rc, phase: PI / rc }
    }

    /// −dU/dr (N) for r < rc (m): A (π/rc) sin(πr/rc).
    pub fn force(&self, r: f64) -> f64 {
        on_one(r, |r| self.force_lanes(r))
    }

    /// [`Soft::force`] lane by lane (the pair pass's form).
    #[inline(always)]
    pub fn force_lanes<S: Simd>(&self, r: Lanes<S>) -> Lanes<S> {
        self.eps * self.phase * (self.phase * r).sin_to_pi()
    }

    /// U(r) (J) for r < rc.
    pub fn energy(&self, r: f64) -> f64 {
        self.eps * (1.0 + (self.phase * r).cos())
    }

    /// d²U/dr² (J/m²) at `r` (m): −A (π/rc)² cos(πr/rc) below rc, 0 beyond.
    pub fn curvature(&self, r: f64) -> f64 {
        if r >= self.rc {
            return 0.0;
        }
        -self.eps * self.phase * self.phase * (self.phase * r).cos()
    }

    /// The largest |d²U/dr²| (J/m²): A π² / rc², at r = 0 and r = rc.
    pub fn max_curvature(&self) -> f64 {
        self.eps * PI * PI / (self.rc * self.rc)
    }
}
