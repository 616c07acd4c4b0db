//! Time integration of LAMMPS `fix sph` and `fix sph/stationary` (`docs/lammps.md` §7):
//! velocity Verlet for x and v, with the extrapolated velocity vest = v + dt·a that every
//! velocity-dependent SPH term uses, and half steps of ρ and E on each side of the force call
//! (so the pressure at step n+1 sees ρⁿ + ½dt ρ̇ⁿ).

use super::parallel::{par_shares, Scatter};
use super::particles::{Kind, Particles};
use super::walls::Motion;

/// First half of a step, before the force call: half-step ρ and E for everyone; for fluid the
/// predictor vest, the half kick and the drift; driven walls jump to their path at `t_next` (s).
/// `box_len` (m) undoes the periodic wrapping of driven walls.
pub fn initial_integrate(p: &mut Particles, dt: f64, motion: &Motion, t_next: f64, box_len: [f64; 3]) {
    let dtf = 0.5 * dt;
    let (disp, vel) = (motion.displacement(t_next), motion.velocity(t_next));
    let (kind, mass, f, drho, de, x_ref, image) = (&p.kind, &p.mass, &p.f, &p.drho, &p.de, &p.x_ref, &p.image);
    let (x, v, vest) = (Scatter::new(&mut p.x), Scatter::new(&mut p.v), Scatter::new(&mut p.vest));
    let (rho, e) = (Scatter::new(&mut p.rho), Scatter::new(&mut p.e));
    par_shares(kind.len(), |share| {
        for i in share {
            // SAFETY: the shares of par_shares are disjoint.
            let (x, v, vest, rho, e) = unsafe { (x.at(i), v.at(i), vest.at(i), rho.at(i), e.at(i)) };
            *e += dtf * de[i];
            *rho += dtf * drho[i];
            match kind[i] {
                Kind::Fluid => {
                    let dtfm = dtf / mass[i];
                    for a in 0..3 {
                        vest[a] = v[a] + 2.0 * dtfm * f[i][a];
                        v[a] += dtfm * f[i][a];
                        x[a] += dt * v[a];
                    }
                }
                Kind::Driven => {
                    for a in 0..3 {
                        x[a] = x_ref[i][a] + disp[a] - image[i][a] as f64 * box_len[a];
                    }
                    *v = vel;
                    *vest = vel;
                }
                Kind::Wall => {}
            }
        }
    });
}

/// Second half of a step, after the force call: the second half kick of the fluid and the
/// second half step of ρ and E for everyone.
pub fn final_integrate(p: &mut Particles, dt: f64) {
    let dtf = 0.5 * dt;
    let (kind, mass, f, drho, de) = (&p.kind, &p.mass, &p.f, &p.drho, &p.de);
    let (v, rho, e) = (Scatter::new(&mut p.v), Scatter::new(&mut p.rho), Scatter::new(&mut p.e));
    par_shares(kind.len(), |share| {
        for i in share {
            // SAFETY: the shares of par_shares are disjoint.
            let (v, rho, e) = unsafe { (v.at(i), rho.at(i), e.at(i)) };
            if kind[i] == Kind::Fluid {
                let dtfm = dtf / mass[i];
                for a in 0..3 {
                    v[a] += dtfm * f[i][a];
                }
            }
            *e += dtf * de[i];
            *rho += dtf * drho[i];
        }
    });
}
