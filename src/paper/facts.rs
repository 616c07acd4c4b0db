//! What the judges of [`super::claims`] read of a run: the numbers a claim is judged by,
//! taken once from the report, so that a judge can be fed a result for which its claim is
//! false without running anything.

use serde::Serialize;

use crate::analysis::pipe_startup::pipe_startup;
use crate::analysis::regime::Regime;
use crate::report::{Report, Status};
use crate::scene::{collapse, Result as SceneResult};

/// The numbers of one run the judges read; `None` where the run did not measure it.
#[derive(Clone, Debug, Default)]
pub struct Facts {
    /// Whether the run completed.
    pub completed: bool,
    /// How it ended when it did not complete: the status and the stop's reason and time.
    pub stop: Option<String>,
    /// When the stability monitor stopped it (s).
    pub unstable_at: Option<f64>,
    /// The pre-flight's expected Mach number (–).
    pub mach: f64,
    /// The rheometer table's (G′, G″) of a completed oscillatory run (Pa).
    pub moduli: Option<(f64, f64)>,
    /// The moving plate's (G′, G″) over the whole run, start-up included (Pa).
    pub moving_plate: Option<(f64, f64)>,
    /// The pipe's flow regime.
    pub regime: Option<Regime>,
    /// π1 (m⁴).
    pub pi1: f64,
    /// The Bingham fit's yield stress of the pipe profile, whatever the regime (Pa).
    pub yield_stress: Option<f64>,
    /// Relative L2 distance of the pipe's profile at the end from the Newtonian start-up series
    /// at that instant (–), for a completed Newtonian pipe.
    pub startup_error: Option<f64>,
    /// The flat core of the pipe's profile: the largest radius inside which every bin runs
    /// within [`CORE_TOLERANCE`] of the fastest, over the radius (–).
    pub core: Option<f64>,
    /// The same for the Newtonian start-up series averaged over the profile's window (–).
    pub startup_core: Option<f64>,
    /// ν t / R² at the end of a pipe run (–).
    pub fourier: Option<f64>,
    /// τ of a completed collapse (s).
    pub tau: Option<f64>,
    /// The potential energy a completed collapse released, over M g H/2 (–): 0 for a column
    /// that stands, 0.75 for one spread evenly over the floor of the 1 m box (0.225 m³ over
    /// 1 m²: its centre of mass falls from 0.45 m to 0.1125 m).
    pub released: Option<f64>,
    /// When the kinetic energy of a completed collapse peaks (s).
    pub kinetic_peak: Option<f64>,
    /// Maxima of the potential energy of a completed collapse (the collapse's own count).
    pub maxima: Option<usize>,
    /// The first bounce of a completed collapse: the first maximum of the potential energy
    /// standing 1 % of M g H/2 above the minimum before it (s).
    pub first_bounce: Option<f64>,
    /// The sideways shift of the fluid's centre of mass over the column's radius (–).
    pub centre_shift: Option<f64>,
}

/// A flat core runs within 5 % of the fastest bin: a steady Newtonian parabola has one out to
/// √0.05 R = 0.22 R, so a plug is a core well past that.
pub const CORE_TOLERANCE: f64 = 0.05;

/// The fraction of the run a pipe's profile is averaged over (its last fifth, as the scene
/// averages it).
const PIPE_WINDOW: f64 = 0.2;

/// Times in the window at which the start-up series is averaged: its profile changes slowly
/// across a fifth of the run, and 20 times resolve that change to well under a bin's scatter.
const WINDOW_SAMPLES: usize = 20;

impl Facts {
    /// What the judges read of `report`.
    pub fn of(report: &Report) -> Facts {
        let completed = report.status == Status::Completed;
        let mut facts = Facts {
            completed,
            stop: (!completed).then(|| stop(report)),
            unstable_at: report.stability.unstable.as_ref().map(|u| u.time_s),
            mach: report.stability.mach,
            pi1: report.groups.pi1.unwrap_or(f64::NAN),
            ..Facts::default()
        };
        match &report.result {
            SceneResult::OscillatoryShear(r) => {
                let finite = |(a, b): (f64, f64)| (a.is_finite() && b.is_finite()).then_some((a, b));
                facts.moduli =
                    r.table_moduli().map(|(m, _)| (m.g_storage, m.g_loss)).filter(|_| completed).and_then(finite);
                facts.moving_plate = r.moving_plate.as_ref().map(|m| (m.g_storage, m.g_loss)).and_then(finite);
            }
            SceneResult::Pipe(p) => {
                facts.regime = Some(p.regime);
                facts.yield_stress = p.bingham.as_ref().map(|b| b.yield_stress);
                facts.startup_error = report.reference.as_ref().map(|r| r.error);
                facts.fourier = Some(p.fourier_number);
                let bins: Vec<(f64, f64)> = p.profile.iter().map(|b| (b.r, b.u)).collect();
                facts.core = core(&bins, p.radius);
                let t_end = report.spec["run"]["t_end"].as_f64().unwrap_or(f64::NAN);
                let (rho0, body_force) =
                    (report.spec["fluid"]["rho0"].as_f64(), report.spec["drive"]["body_force"].as_f64());
                if let (Some(rho0), Some(f)) = (rho0, body_force) {
                    let nu = report.groups.mu / rho0;
                    let end = report.stability.unstable.as_ref().map_or(t_end, |u| u.time_s);
                    let series: Vec<(f64, f64)> =
                        bins.iter().map(|&(r, _)| (r, startup_mean(r, end, p.radius, f, nu))).collect();
                    facts.startup_core = core(&series, p.radius);
                }
            }
            SceneResult::Collapse(c) if completed => collapse_facts(&mut facts, c, report),
            _ => {}
        }
        facts
    }
}

/// The collapse's numbers, for a completed run.
fn collapse_facts(facts: &mut Facts, c: &collapse::Result, report: &Report) {
    facts.tau = c.tau_s;
    facts.released = c.energy.last().map(|e| -e.gravitational / c.energy_scale);
    facts.kinetic_peak = c.energy.iter().max_by(|a, b| a.kinetic.total_cmp(&b.kinetic)).map(|e| e.t);
    facts.maxima = Some(c.potential_energy_maxima);
    facts.first_bounce =
        first_bounce(&c.energy.iter().map(|e| (e.t, e.gravitational)).collect::<Vec<_>>(), c.energy_scale);
    let radius = 0.5 * report.spec["geometry"]["width"].as_f64().unwrap_or(f64::NAN);
    facts.centre_shift = c.centre_shift.map(|[dx, dy]| dx.hypot(dy) / radius);
}

/// The first maximum of `potential` (t in s, J) standing [`BOUNCE`] × `scale` (J) above the
/// lowest value before it and above the values after it: the instant the column first
/// bounces back up.
fn first_bounce(potential: &[(f64, f64)], scale: f64) -> Option<f64> {
    let mut lowest = f64::INFINITY;
    let mut candidate: Option<(f64, f64)> = None;
    for &(t, e) in potential {
        match candidate {
            Some((_, top)) if e > top => candidate = Some((t, e)),
            Some((tc, top)) if top - e >= BOUNCE * scale => return Some(tc),
            Some(_) => {}
            None if e - lowest >= BOUNCE * scale => candidate = Some((t, e)),
            None => lowest = lowest.min(e),
        }
    }
    None
}

/// How far a bounce must raise the potential energy, and fall after, to count (–, of M g H/2):
/// the 1 % the collapse's own maxima count stands by.
const BOUNCE: f64 = 0.01;

/// The flat core of a profile `(r, u)` (m, m/s) over `radius` (m), or `None` without a
/// positive fastest bin.
pub fn core(bins: &[(f64, f64)], radius: f64) -> Option<f64> {
    let fastest = bins.iter().map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
    if fastest.is_nan() || fastest <= 0.0 {
        return None;
    }
    let mut sorted = bins.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let edge = sorted.iter().take_while(|b| b.1 >= (1.0 - CORE_TOLERANCE) * fastest).last().map_or(0.0, |b| b.0);
    Some(edge / radius)
}

/// The Newtonian start-up series at radius `r` (m) averaged over the last fifth of a run
/// ending at `end` (s), in a pipe of `radius` (m) under the body force `f` (m/s²) with the
/// kinematic viscosity `nu` (m²/s): the exact counterpart of the scene's averaged profile.
fn startup_mean(r: f64, end: f64, radius: f64, f: f64, nu: f64) -> f64 {
    let times = (0..WINDOW_SAMPLES).map(|k| end * (1.0 - PIPE_WINDOW * k as f64 / (WINDOW_SAMPLES - 1) as f64));
    times.map(|t| pipe_startup(r, t, radius, f, nu)).sum::<f64>() / WINDOW_SAMPLES as f64
}

/// "unstable at t = 0.041 s (reason)", or the status and error of a run that did not complete.
fn stop(report: &Report) -> String {
    let status = name(&report.status);
    match &report.stability.unstable {
        Some(u) => format!("{status} at t = {:.3} s ({})", u.time_s, u.reason),
        None => format!("{status}: {}", report.error.as_deref().unwrap_or("")),
    }
}

/// The serialised name of a status or regime (`unstable`, `bingham`).
pub fn name(value: &impl Serialize) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parabola_has_its_flat_core_at_the_root_of_the_tolerance() {
        let radius = 1.0;
        let bins: Vec<(f64, f64)> = (0..200).map(|k| (k as f64 / 200.0, 1.0 - (k as f64 / 200.0).powi(2))).collect();
        let c = core(&bins, radius).unwrap();
        // The bins are 1/200 of R apart: the core is found to a bin.
        assert!((c - CORE_TOLERANCE.sqrt()).abs() < 0.01, "{c}");
        assert_eq!(core(&[(0.5, 0.0)], radius), None);
    }

    #[test]
    fn a_bounce_is_the_first_maximum_standing_above_the_minimum_before_it() {
        // Falls to −1, bounces up to −0.5 at t = 3, falls again.
        let e = [(0.0, 0.0), (1.0, -0.6), (2.0, -1.0), (3.0, -0.5), (4.0, -0.9), (5.0, -0.95)];
        assert_eq!(first_bounce(&e, 1.0), Some(3.0));
        // A monotone fall has none; a ripple under 1 % of the scale is not a bounce.
        assert_eq!(first_bounce(&[(0.0, 0.0), (1.0, -1.0), (2.0, -1.2)], 1.0), None);
        assert_eq!(first_bounce(&[(0.0, 0.0), (1.0, -1.0), (2.0, -0.995), (3.0, -1.1)], 1.0), None);
    }
}
