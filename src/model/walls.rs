//! Motion of driven walls: prescribed paths (what LAMMPS does with `fix move` on a wall group)
//! and a rigid plate moved by a force.
//!
//! A driven particle sits at x_ref + d(t) with velocity d'(t); its `vest` is d'(t) at the same
//! time (LAMMPS's three driven-wall recipes lag or lead by one step, `docs/lammps.md` §7.5;
//! rheolab uses the exact current velocity, and for a steady drive all of them agree).
//!
//! A force-driven [`Plate`] has no path: [`System::step`](super::System::step) integrates its
//! x displacement and velocity from the applied force and the fluid's force on the driven
//! particles, by the same velocity Verlet as the fluid.

/// The path of the driven wall group.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Motion {
    /// No driven wall, or one that does not move.
    #[default]
    Still,
    /// Constant velocity (m/s) from t = 0.
    Steady { velocity: [f64; 3] },
    /// d(t) = amplitude · sin(ω t): amplitude (m), ω (rad/s).
    Sinusoid { amplitude: [f64; 3], omega: f64 },
    /// A smooth step to `displacement` (m) over `rise` (s), then held: the cosine ramp
    /// d(t) = displacement · (1 − cos(π t/rise))/2 for t < rise, whose velocity
    /// displacement · π/(2 rise) · sin(π t/rise) starts and ends at zero.
    Ramp { displacement: [f64; 3], rise: f64 },
    /// A rigid plate moved along x by a force; its state is the displacement and velocity.
    ForceDriven(Plate),
}

impl Motion {
    /// Displacement from the reference position at time `t` (s), in m; for a force-driven
    /// plate, its displacement now, whatever `t`.
    pub fn displacement(&self, t: f64) -> [f64; 3] {
        match *self {
            Motion::Still => [0.0; 3],
            Motion::Steady { velocity } => velocity.map(|u| u * t),
            Motion::Sinusoid { amplitude, omega } => amplitude.map(|a| a * (omega * t).sin()),
            Motion::Ramp { displacement, rise } => {
                let s = if t < rise { 0.5 * (1.0 - (std::f64::consts::PI * t / rise).cos()) } else { 1.0 };
                displacement.map(|d| d * s)
            }
            Motion::ForceDriven(plate) => [plate.x, 0.0, 0.0],
        }
    }

    /// Velocity at time `t` (s), in m/s; for a force-driven plate, the velocity the pair
    /// terms see in the force call under way (its predictor v + dt a, as the fluid's vest).
    pub fn velocity(&self, t: f64) -> [f64; 3] {
        match *self {
            Motion::Still => [0.0; 3],
            Motion::Steady { velocity } => velocity,
            Motion::Sinusoid { amplitude, omega } => amplitude.map(|a| a * omega * (omega * t).cos()),
            Motion::Ramp { displacement, rise } => {
                let pi = std::f64::consts::PI;
                let s = if t < rise { 0.5 * pi / rise * (pi * t / rise).sin() } else { 0.0 };
                displacement.map(|d| d * s)
            }
            Motion::ForceDriven(plate) => [plate.vest, 0.0, 0.0],
        }
    }

    /// Acceleration at time `t` (s), in m/s², of a prescribed path; a force-driven plate has
    /// none prescribed (0).
    pub fn acceleration(&self, t: f64) -> [f64; 3] {
        match *self {
            Motion::Still | Motion::Steady { .. } | Motion::ForceDriven(_) => [0.0; 3],
            Motion::Sinusoid { amplitude, omega } => amplitude.map(|a| -a * omega * omega * (omega * t).sin()),
            Motion::Ramp { displacement, rise } => {
                let pi = std::f64::consts::PI;
                let s = if t < rise { 0.5 * (pi / rise).powi(2) * (pi * t / rise).cos() } else { 0.0 };
                displacement.map(|d| d * s)
            }
        }
    }
}

/// A rigid plate of mass `mass` moved along x by an applied force, on while t < `release`,
/// and by the fluid's x force on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Mass (kg).
    pub mass: f64,
    /// Applied x force (N) before `release`.
    pub applied: f64,
    /// When the applied force is removed (s).
    pub release: f64,
    /// Displacement along x (m).
    pub x: f64,
    /// Velocity along x (m/s) at the last completed step.
    pub v: f64,
    /// The x force of the fluid on the plate at the last force call (N).
    pub fluid_force: f64,
    /// The velocity (m/s) the force call under way sees: v + dt a.
    vest: f64,
    /// Net x force (N), applied plus fluid, at the last force call.
    net: f64,
}

impl Plate {
    /// A plate at rest at its reference position.
    pub fn at_rest(mass: f64, applied: f64, release: f64) -> Plate {
        Plate { mass, applied, release, x: 0.0, v: 0.0, fluid_force: 0.0, vest: 0.0, net: 0.0 }
    }

    /// The applied x force (N) at step time `t` (s) of a run stepping `dt` (s): on at the
    /// steps before `release`, a step time within half a step of it counting as after.
    pub fn applied_at(&self, t: f64, dt: f64) -> f64 {
        if self.applied_on(t, dt) {
            self.applied
        } else {
            0.0
        }
    }

    /// Whether the applied force acts at step time `t` (s) of a run stepping `dt` (s).
    pub fn applied_on(&self, t: f64, dt: f64) -> bool {
        t < self.release - 0.5 * dt
    }

    /// Takes the state another engine left at step time `t` (s) after a completed step:
    /// displacement `x` (m), velocity `v` (m/s) and the fluid's x force `fluid_force` (N).
    pub(crate) fn restore(&mut self, x: f64, v: f64, fluid_force: f64, t: f64, dt: f64) {
        self.x = x;
        self.v = v;
        self.start(fluid_force, t, dt);
    }

    /// Records the fluid's x force `fluid_force` (N) of the force call at time `t` (s) without
    /// a kick: the state at t = 0.
    pub(crate) fn start(&mut self, fluid_force: f64, t: f64, dt: f64) {
        self.fluid_force = fluid_force;
        self.net = self.applied_at(t, dt) + fluid_force;
        self.vest = self.v;
    }

    /// The first half of a velocity-Verlet step of `dt` (s): the drift x += dt (v + dt a/2)
    /// and the predictor v + dt a of the force call that follows.
    pub(crate) fn drift(&mut self, dt: f64) {
        let a = self.net / self.mass;
        self.x += dt * (self.v + 0.5 * dt * a);
        self.vest = self.v + dt * a;
    }

    /// The second half: the fluid force `fluid_force` (N) at the new time `t` (s) and the
    /// kick v += dt (a_old + a_new)/2.
    pub(crate) fn kick(&mut self, fluid_force: f64, t: f64, dt: f64) {
        let net = self.applied_at(t, dt) + fluid_force;
        self.v += 0.5 * dt * (self.net + net) / self.mass;
        self.fluid_force = fluid_force;
        self.net = net;
        self.vest = self.v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_velocity_is_the_derivative_of_its_displacement_and_it_holds() {
        let m = Motion::Ramp { displacement: [2e-3, 0.0, 0.0], rise: 0.5 };
        let dt = 1e-6;
        for t in [0.0, 0.1, 0.25, 0.4, 0.7] {
            let numeric = (m.displacement(t + dt)[0] - m.displacement(t - dt)[0]) / (2.0 * dt);
            // Central difference error ~ d'''dt²/6 ≈ 2e-3 · (π/0.5)³ · 1e-12 / 6, far below 1e-9 m/s.
            assert!((numeric - m.velocity(t)[0]).abs() < 1e-9, "t = {t}: {numeric} against {:?}", m.velocity(t));
        }
        assert_eq!(m.displacement(0.0), [0.0; 3]);
        assert_eq!(m.displacement(0.6), [2e-3, 0.0, 0.0]);
        assert_eq!(m.velocity(0.6), [0.0; 3]);
    }

    #[test]
    fn a_free_plate_under_a_constant_force_moves_as_a_free_body() {
        // No fluid force: velocity Verlet is exact for a constant acceleration.
        let (mass, force, dt) = (2.0, 3.0, 0.01);
        let mut p = Plate::at_rest(mass, force, 1.0);
        p.start(0.0, 0.0, dt);
        for n in 1..=50 {
            p.drift(dt);
            p.kick(0.0, n as f64 * dt, dt);
        }
        let t = 0.5;
        let a = force / mass;
        // Round-off of 50 additions of numbers of order 1.
        assert!((p.v - a * t).abs() < 1e-13 && (p.x - 0.5 * a * t * t).abs() < 1e-13, "{p:?}");
        // Released at t = 1: the force is off from the step at t = 1 on.
        assert_eq!((p.applied_at(1.0 - dt, dt), p.applied_at(1.0, dt)), (force, 0.0));
    }
}
