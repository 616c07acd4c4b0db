//! Energy accounting any scene can read. With no viscosity-free dissipation path outside the
//! SPH internal energy, kinetic + gravitational + internal + elastic is conserved up to the
//! integrator error (`docs/lammps.md` §5).

use super::particles::Kind;
use super::system::System;

/// The energy budget of a system (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Energies {
    /// Σ ½ m v² over fluid particles (J).
    pub kinetic: f64,
    /// −Σ m g·x over fluid particles, unwrapped positions, origin at x = 0 (J).
    pub gravitational: f64,
    /// Σ E over all particles, walls included (J).
    pub internal: f64,
    /// Σ over pairs of U_CS + U_Soft (J).
    pub elastic: f64,
    /// The sum of the four (J).
    pub total: f64,
}

impl System {
    /// The current energy budget.
    pub fn energies(&self) -> Energies {
        let p = &self.particles;
        let g = self.model.body_force;
        let (mut kinetic, mut gravitational, mut internal) = (0.0, 0.0, 0.0);
        for i in 0..p.len() {
            internal += p.e[i];
            if p.kind[i] == Kind::Fluid {
                let v = p.v[i];
                kinetic += 0.5 * p.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                let x = self.domain.unwrap(p.x[i], p.image[i]);
                gravitational -= p.mass[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
            }
        }
        let elastic = self.elastic_energy();
        Energies { kinetic, gravitational, internal, elastic, total: kinetic + gravitational + internal + elastic }
    }
}
