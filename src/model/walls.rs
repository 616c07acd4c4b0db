//! Prescribed motion of driven walls (what LAMMPS does with `fix move` on a wall group).
//!
//! A driven particle sits at x_ref + d(t) with velocity d'(t); its `vest` is d'(t) at the same
//! time (LAMMPS's three driven-wall recipes lag or lead by one step, `docs/lammps.md` §7.5;
//! rheolab uses the exact current velocity, and for a steady drive all of them agree).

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
}

impl Motion {
    /// Displacement from the reference position at time `t` (s), in m.
    pub fn displacement(&self, t: f64) -> [f64; 3] {
        match *self {
            Motion::Still => [0.0; 3],
            Motion::Steady { velocity } => velocity.map(|u| u * t),
            Motion::Sinusoid { amplitude, omega } => amplitude.map(|a| a * (omega * t).sin()),
        }
    }

    /// Velocity at time `t` (s), in m/s.
    pub fn velocity(&self, t: f64) -> [f64; 3] {
        match *self {
            Motion::Still => [0.0; 3],
            Motion::Steady { velocity } => velocity,
            Motion::Sinusoid { amplitude, omega } => amplitude.map(|a| a * omega * (omega * t).cos()),
        }
    }
}
