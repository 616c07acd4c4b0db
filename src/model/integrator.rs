//! Time integration of LAMMPS `fix sph` and `fix sph/stationary` (`lammps-formulas.md` §7):
//! velocity Verlet for x and v, with the extrapolated velocity vest = v + dt·a that every
//! velocity-dependent SPH term uses, and half steps of ρ and E on each side of the force call
//! (so the pressure at step n+1 sees ρⁿ + ½dt ρ̇ⁿ).

use rayon::prelude::*;

use super::particles::{Kind, Particles};
use super::walls::Motion;

/// First half of a step, before the force call: half-step ρ and E for everyone; for fluid the
/// predictor vest, the half kick and the drift; driven walls jump to their path at `t_next` (s).
/// `box_len` (m) undoes the periodic wrapping of driven walls.
pub fn initial_integrate(
    p: &mut Particles,
    dt: f64,
    motion: &Motion,
    t_next: f64,
    box_len: [f64; 3],
) {
    let dtf = 0.5 * dt;
    let (disp, vel) = (motion.displacement(t_next), motion.velocity(t_next));
    (
        p.kind.par_iter(),
        p.mass.par_iter(),
        p.f.par_iter(),
        p.x.par_iter_mut(),
        p.v.par_iter_mut(),
        p.vest.par_iter_mut(),
        p.rho.par_iter_mut(),
        p.drho.par_iter(),
        p.e.par_iter_mut(),
        p.de.par_iter(),
        p.x_ref.par_iter(),
        p.image.par_iter(),
    )
        .into_par_iter()
        .with_min_len(1024)
        .for_each(|(kind, m, f, x, v, vest, rho, drho, e, de, x_ref, image)| {
            *e += dtf * de;
            *rho += dtf * drho;
            match kind {
                Kind::Fluid => {
                    let dtfm = dtf / m;
                    for a in 0..3 {
                        vest[a] = v[a] + 2.0 * dtfm * f[a];
                        v[a] += dtfm * f[a];
                        x[a] += dt * v[a];
                    }
                }
                Kind::Driven => {
                    for a in 0..3 {
                        x[a] = x_ref[a] + disp[a] - image[a] as f64 * box_len[a];
                    }
                    *v = vel;
                    *vest = vel;
                }
                Kind::Wall => {}
            }
        });
}

/// Second half of a step, after the force call: the second half kick of the fluid and the
/// second half step of ρ and E for everyone.
pub fn final_integrate(p: &mut Particles, dt: f64) {
    let dtf = 0.5 * dt;
    (
        p.kind.par_iter(),
        p.mass.par_iter(),
        p.f.par_iter(),
        p.v.par_iter_mut(),
        p.rho.par_iter_mut(),
        p.drho.par_iter(),
        p.e.par_iter_mut(),
        p.de.par_iter(),
    )
        .into_par_iter()
        .with_min_len(1024)
        .for_each(|(kind, m, f, v, rho, drho, e, de)| {
            if *kind == Kind::Fluid {
                let dtfm = dtf / m;
                for a in 0..3 {
                    v[a] += dtfm * f[a];
                }
            }
            *e += dtf * de;
            *rho += dtf * drho;
        });
}
