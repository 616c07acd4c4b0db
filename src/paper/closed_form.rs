//! Figs 3–5 in closed form: the Kelvin–Voigt and Maxwell models under an oscillating strain
//! γ0 sin ωt, at the paper's three dashpot constants η = k/ω, 0.5 k/ω and 2 k/ω. Their
//! stress is integrated from the models' own differential equations, from rest, and its
//! phase fitted as a run's is ([`oscillation::fit_moduli`]); the closed forms are
//! tan δ = ωη/k (Kelvin–Voigt, eq. 3) and tan δ = k/(ωη) (Maxwell, eq. 4; the paper labels the
//! two the other way round, `docs/model.md`).

use crate::analysis::oscillation;

/// The spring constant k (Pa), the frequency ω (rad/s) and the amplitude γ0 (–): δ depends
/// only on ωη/k, so any will do.
const K: f64 = 1.0;
const OMEGA: f64 = 1.0;
const GAMMA0: f64 = 0.01;

/// The dashpot constants of Figs 3, 4 and 5, in units of k/ω.
pub const ETAS: [f64; 3] = [1.0, 0.5, 2.0];

/// Periods integrated before the fitted one: the Maxwell start-up decays as e^(−kt/η), e^−40
/// after 20 periods at the slowest (η = 2 k/ω).
const SETTLE_PERIODS: usize = 20;
/// Integration steps per period: RK4's error, (ω dt)⁴, is then 1e-10.
const STEPS_PER_PERIOD: usize = 2000;

/// One model at one η: its phase angle fitted from the integrated stress and in closed form
/// (degrees).
pub struct Phase {
    pub model: &'static str,
    /// η in units of k/ω (–).
    pub eta: f64,
    pub fitted_deg: f64,
    pub exact_deg: f64,
}

/// The six phases of Figs 3–5.
pub fn phases() -> Vec<Phase> {
    let mut out = Vec::new();
    for eta in ETAS {
        let eta_si = eta * K / OMEGA;
        let kelvin = |t: f64, _tau: f64| K * GAMMA0 * (OMEGA * t).sin() + eta_si * GAMMA0 * OMEGA * (OMEGA * t).cos();
        out.push(Phase {
            model: "Kelvin–Voigt",
            eta,
            fitted_deg: fitted(kelvin, false),
            exact_deg: (OMEGA * eta_si / K).atan().to_degrees(),
        });
        // Maxwell: dτ/dt = k dγ/dt − (k/η) τ.
        let maxwell = |t: f64, tau: f64| K * GAMMA0 * OMEGA * (OMEGA * t).cos() - K / eta_si * tau;
        out.push(Phase {
            model: "Maxwell",
            eta,
            fitted_deg: fitted(maxwell, true),
            exact_deg: (K / (OMEGA * eta_si)).atan().to_degrees(),
        });
    }
    out
}

/// The fitted phase (degrees) of the stress over the period after [`SETTLE_PERIODS`]: `law`
/// gives τ itself (`integrate` false) or dτ/dt (`integrate` true) at (t, τ).
fn fitted(law: impl Fn(f64, f64) -> f64, integrate: bool) -> f64 {
    let period = 2.0 * std::f64::consts::PI / OMEGA;
    let dt = period / STEPS_PER_PERIOD as f64;
    let (mut t, mut tau) = (0.0, 0.0);
    let (mut ts, mut taus) = (Vec::new(), Vec::new());
    for step in 0..(SETTLE_PERIODS + 1) * STEPS_PER_PERIOD {
        if integrate {
            let k1 = law(t, tau);
            let k2 = law(t + dt / 2.0, tau + dt / 2.0 * k1);
            let k3 = law(t + dt / 2.0, tau + dt / 2.0 * k2);
            let k4 = law(t + dt, tau + dt * k3);
            tau += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        } else {
            tau = law(t + dt, tau);
        }
        t += dt;
        if step >= SETTLE_PERIODS * STEPS_PER_PERIOD {
            ts.push(t);
            taus.push(tau);
        }
    }
    let m = oscillation::fit_moduli(&ts, &taus, GAMMA0, OMEGA);
    m.g_loss.atan2(m.g_storage).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_integrated_models_have_the_closed_form_phases() {
        for p in phases() {
            // RK4 at 2,000 steps a period and a settled start-up: the phase to 1e-6 degrees.
            assert!(
                (p.fitted_deg - p.exact_deg).abs() < 1e-6,
                "{} at η = {}: {} against {}",
                p.model,
                p.eta,
                p.fitted_deg,
                p.exact_deg
            );
        }
        let at =
            |model: &str, eta: f64| phases().into_iter().find(|p| p.model == model && p.eta == eta).unwrap().exact_deg;
        assert!((at("Kelvin–Voigt", 1.0) - 45.0).abs() < 1e-12);
        assert!((at("Maxwell", 2.0) - 26.565_051_177_077_99).abs() < 1e-9);
    }
}
