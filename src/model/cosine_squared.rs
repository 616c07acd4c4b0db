//! The attractive cosine-squared potential, paper eq. 19 (LAMMPS `pair cosine/squared` without
//! `wca`, `docs/lammps.md` §9.1):
//!
//! U(r) = −ε for r ≤ σ;  −ε cos²(π(r − σ) / (2(rc − σ))) for σ < r < rc;  0 for r ≥ rc.

use std::f64::consts::PI;

use pulp::Simd;

use super::lanes::{on_one, Lanes};

/// Parameters of U_CS with the derived constants LAMMPS precomputes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CosineSquared {
    /// Well depth ε_CS (J).
    pub eps: f64,
    /// Activation distance σ (m): below it the potential is flat.
    pub sigma: f64,
    /// Cutoff rc_CS (m), > σ.
    pub rc: f64,
    /// rc − σ (m).
    w: f64,
    /// πε/(2w) (N): the largest force.
    force_scale: f64,
    /// π/w (1/m).
    phase: f64,
}

impl CosineSquared {
    /// U_CS with depth `eps` (J), flat core up to `sigma` (m) and cutoff `rc` (m) > `sigma`.
    pub fn new(eps: f64, sigma: f64, rc: f64) -> Self {
        assert!(rc > sigma, "cosine/squared needs rc > sigma (rc = {rc}, sigma = {sigma})");
        let w = rc - sigma;
        Self { eps, sigma, rc, w, force_scale: PI * eps / (2.0 * w), phase: PI / w }
    }

    /// −dU/dr (N) at distance `r` < rc (m): −πε/(2w) sin(π(r − σ)/w) beyond σ, 0 within.
    pub fn force(&self, r: f64) -> f64 {
        on_one(r, |r| self.force_lanes(r))
    }

    /// [`CosineSquared::force`] lane by lane (the pair pass's form).
    #[inline(always)]
    pub fn force_lanes<S: Simd>(&self, r: Lanes<S>) -> Lanes<S> {
        (-self.force_scale * (self.phase * (r - self.sigma)).sin_to_pi()).where_above(r, self.sigma)
    }

    /// U(r) (J) for r < rc.
    pub fn energy(&self, r: f64) -> f64 {
        if r <= self.sigma {
            return -self.eps;
        }
        let c = (PI * (r - self.sigma) / (2.0 * self.w)).cos();
        -self.eps * c * c
    }

    /// d²U/dr² (J/m²) at `r` (m): π²ε/(2w²) cos(π(r − σ)/w) between σ and rc, 0 in the flat
    /// core up to and at σ and beyond rc. At σ, where the FCC and BCC lattices put their
    /// nearest neighbours, U'' jumps from 0 (compressed) to π²ε/(2w²) (stretched): a bond there
    /// is stiff in tension only, and this gives it its compressed side, on which a mode that
    /// compresses bonds grows.
    pub fn curvature(&self, r: f64) -> f64 {
        if r <= self.sigma || r >= self.rc {
            return 0.0;
        }
        PI * PI * self.eps / (2.0 * self.w * self.w) * (self.phase * (r - self.sigma)).cos()
    }

    /// The largest |d²U/dr²| (J/m²): π²ε / (2w²), reached where the force vanishes (r = σ⁺, rc).
    pub fn max_curvature(&self) -> f64 {
        PI * PI * self.eps / (2.0 * self.w * self.w)
    }
}
