//! The stabilised column of `rheolab paper`: a paper case run with what the linear stability
//! analysis of its pre-flight recommends ([`docs/stability.md`](../../docs/stability.md)).

use crate::analysis::linear_stability::Mode;
use crate::scene::run;
use crate::spec::Spec;

/// What the stability analysis recommends for a spec.
pub enum Stabiliser {
    /// The analysis predicts the run whole to its end (at the time step the pre-flight sets,
    /// which is already the largest stable one where the step's own mode would break it).
    NotNeeded,
    /// It predicts a break that no stabiliser of rheolab removes, for this reason.
    Unavailable(String),
    /// The spec with the stabiliser on, and what was set.
    Applied(Box<Spec>, String),
}

/// The margin on the smallest density diffusion the analysis finds stable (–): the analysis
/// leaves out the walls, the drive and the flow, and the stabilised runs of `docs/stability.md`
/// needed up to 1.35 times the smallest δ (0.037 advised, 0.05 measured).
const DELTA_MARGIN: f64 = 1.5;

/// The stabiliser the pre-flight's linear analysis recommends for `spec`.
pub fn stabilise(spec: &Spec) -> Stabiliser {
    let verdict = match run::check(spec) {
        Ok(v) => v,
        Err(e) => return Stabiliser::Unavailable(format!("the pre-flight refused the spec: {e}")),
    };
    let Some(s) = verdict.predicted.stability else {
        return Stabiliser::Unavailable("the pre-flight made no stability analysis".into());
    };
    let t_end = spec.run.t_end;
    let Some(t_break) = s.time_to_break.filter(|&t| t < t_end) else { return Stabiliser::NotNeeded };
    let Some(delta) = s.smallest_density_diffusion.filter(|_| s.mode != Mode::Elastic) else {
        return Stabiliser::Unavailable(format!(
            "the analysis has a {:?} mode breaking the lattice at about {t_break:.3} s, which no density diffusion up to 1 and no time step removes",
            s.mode
        ));
    };
    let delta = round_up(DELTA_MARGIN * delta).min(1.0);
    let mut stabilised = spec.clone();
    stabilised.fluid.density_diffusion = delta;
    let what = format!(
        "fluid.density_diffusion = {delta} ({DELTA_MARGIN} times the analysis's smallest stable δ, {:.3}, against its {:?} mode breaking the lattice at about {t_break:.3} s)",
        s.smallest_density_diffusion.unwrap_or(f64::NAN),
        s.mode
    );
    Stabiliser::Applied(Box::new(stabilised), what)
}

/// `x` > 0 rounded up to two significant digits.
fn round_up(x: f64) -> f64 {
    let scale = 10f64.powf(x.log10().floor() - 1.0);
    (x / scale).ceil() * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delta_rounds_up_to_two_digits() {
        assert_eq!(round_up(0.0555), 0.056);
        assert_eq!(round_up(0.12), 0.12);
        assert!((round_up(0.0371) - 0.038).abs() < 1e-15);
    }
}
