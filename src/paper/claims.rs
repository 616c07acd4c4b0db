//! The paper's claims and their judges: per claim, how the figure reads (`as_shown`) and what
//! it means as physics (`as_physics`); the stabilised and twin columns apply the physics
//! judge to other runs ([`super::Claim::row`]). Every tolerance says why it is that.

use std::collections::BTreeMap;

use super::closed_form;
use super::facts::{name, Facts, CORE_TOLERANCE};
use super::{Claim, Column, Outcome, Runs, Twin};
use crate::analysis::regime::Regime;

/// "; k of n runs stopped, first: the first stop" for the outcomes that did not complete, or "".
fn stops(outcomes: &[&Outcome]) -> String {
    let stopped: Vec<String> = outcomes.iter().filter_map(|o| o.stop()).collect();
    match stopped.first() {
        None => String::new(),
        Some(first) => format!("; {} of {} runs stopped, first: {first}", stopped.len(), outcomes.len()),
    }
}

/// The values, or `none` for no value (a claim's point that no run reached).
fn fmt_list(values: impl IntoIterator<Item = f64>) -> String {
    let text = values.into_iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(", ");
    if text.is_empty() {
        "none".into()
    } else {
        text
    }
}

fn show(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.3}"))
}

/// δ (degrees) of a pair (G′, G″).
fn phase((g1, g2): (f64, f64)) -> f64 {
    g2.atan2(g1).to_degrees()
}

// ---- §5.1: oscillatory shear -------------------------------------------------------------

const ELASTIC: &str = "fig11_elastic";
const VISCOUS: &str = "fig16_viscous";
const VISCOELASTIC: &str = "fig19_viscoelastic";

/// Fig 11: every (ε_CS, ω) series has a γ0 at which the moduli `of` a run have G′ > G″.
fn elastic_window(runs: &Runs, of: fn(&Facts) -> Option<(f64, f64)>) -> (String, bool) {
    let all = runs.of(ELASTIC);
    let mut series: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for o in all {
        let key = format!("ε_CS = {:.0e} J, ω = {} rad/s", o.axis("fluid.eps_cs"), o.axis("drive.angular_frequency"));
        let entry = series.entry(key).or_default();
        if o.facts().and_then(of).is_some_and(|(g1, g2)| g1 > g2) {
            entry.push(o.axis("drive.strain_amplitude"));
        }
    }
    let holds = !series.is_empty() && series.values().all(|v| !v.is_empty());
    let text =
        series
            .iter()
            .map(|(k, v)| {
                if v.is_empty() {
                    format!("{k}: no γ0")
                } else {
                    format!("{k}: γ0 = {}", fmt_list(v.iter().copied()))
                }
            })
            .collect::<Vec<_>>()
            .join("; ");
    (format!("G′ > G″ at {text}{}", stops(all)), holds)
}

/// The phases δ (degrees) the moduli `of` the runs of `case` show, and whether every run has
/// one inside `range`.
fn phases_within(
    runs: &Runs,
    case: &str,
    of: fn(&Facts) -> Option<(f64, f64)>,
    range: std::ops::RangeInclusive<f64>,
) -> (String, bool) {
    let all = runs.of(case);
    let phases: Vec<f64> = all.iter().filter_map(|o| o.facts().and_then(of)).map(phase).collect();
    let inside = phases.iter().filter(|d| range.contains(d)).count();
    let holds = !all.is_empty() && inside == all.len();
    (format!("δ = {}° ({inside} of {} runs inside){}", fmt_list(phases.iter().copied()), all.len(), stops(all)), holds)
}

fn moving_plate(f: &Facts) -> Option<(f64, f64)> {
    f.moving_plate
}

fn table_moduli(f: &Facts) -> Option<(f64, f64)> {
    f.moduli
}

/// "δ ≈ 90°" read off a τ–γ plot: within 10° of it, a ninth of the way to elastic (degrees).
/// A moving plate over a deep Stokes layer shows up to 135° (the layer's impedance √(iωρμ)
/// puts the stress 45° ahead of the plate's velocity): that is not ≈ 90° either.
const VISCOUS_PHASE_DEG: std::ops::RangeInclusive<f64> = 80.0..=100.0;

/// Fig 19: δ strictly between the limits at every point, and varying with ω (or γ0).
fn viscoelastic(runs: &Runs, of: fn(&Facts) -> Option<(f64, f64)>) -> (String, bool) {
    let (text, inside) = phases_within(runs, VISCOELASTIC, of, PHASE_MARGIN_DEG..=90.0 - PHASE_MARGIN_DEG);
    let phases: Vec<f64> = runs.of(VISCOELASTIC).iter().filter_map(|o| o.facts().and_then(of)).map(phase).collect();
    let spread =
        phases.iter().copied().fold(f64::NEG_INFINITY, f64::max) - phases.iter().copied().fold(f64::INFINITY, f64::min);
    (format!("{text}, spread {spread:.1}°"), inside && spread > PHASE_MARGIN_DEG)
}

/// How far from 0° and 90° a phase must be to count as neither elastic nor viscous, and how much
/// it must change over the points to count as depending on them (degrees): a judgement, well
/// above the phase scatter of a fit over two periods (a fraction of a degree in the Newtonian
/// validation case).
const PHASE_MARGIN_DEG: f64 = 5.0;

/// Figs 12–13: a threshold in ε_Soft: every run below it breaks, every run at or above it
/// completes whole.
fn soft_threshold(runs: &Runs) -> (String, bool) {
    let mut all = runs.of(SOFT_THRESHOLD).to_vec();
    all.sort_by(|a, b| a.axis("fluid.eps_soft").total_cmp(&b.axis("fluid.eps_soft")));
    let fate: Vec<bool> = all.iter().map(|o| o.completed()).collect();
    let text = all
        .iter()
        .map(|o| {
            let ratio = o.axis("fluid.eps_soft") / o.axis("fluid.eps_cs");
            let end = match o.facts().and_then(|f| f.unstable_at) {
                Some(t) => format!("broke at {t:.3} s"),
                None if o.completed() => "whole".into(),
                None => o.stop().unwrap_or_default(),
            };
            format!("ε_Soft = {ratio:.2} ε_CS: {end}")
        })
        .collect::<Vec<_>>()
        .join("; ");
    let first_whole = fate.iter().position(|&whole| whole);
    let holds = first_whole.is_some_and(|k| k > 0 && fate[k..].iter().all(|&w| w));
    (text, holds)
}

const SOFT_THRESHOLD: &str = "fig12_13_soft_threshold";

// ---- §5.2: pipe flow ---------------------------------------------------------------------

/// A pipe case that must end in `regime`.
fn regime(case: &'static str, regime: Regime, runs: &Runs) -> (String, bool) {
    let all = runs.of(case);
    let Some(f) = all.first().and_then(|o| o.facts()) else { return ("not run".into(), false) };
    let text = format!(
        "regime {}, νt/R² = {}, expected Mach {:.2}{}",
        f.regime.as_ref().map_or("–".into(), name),
        f.fourier.map_or("–".into(), |v| format!("{v:.2e}")),
        f.mach,
        stops(all)
    );
    (text, f.completed && f.regime == Some(regime))
}

/// Fig 23 as shown: the profile at its instant against the Newtonian start-up series then.
fn startup_profile(runs: &Runs) -> (String, bool) {
    let all = runs.of("fig23_newtonian_pipe");
    let Some(f) = all.first().and_then(|o| o.facts()) else { return ("not run".into(), false) };
    let text = format!("L2 distance from the start-up series at the end: {}{}", show(f.startup_error), stops(all));
    (text, f.startup_error.is_some_and(|e| e <= STARTUP_TOLERANCE))
}

/// The profile of Fig 23 as shown is judged within 10 % L2 of the start-up series at 0.4032 s:
/// the series is itself 19 % from the steady parabola then, so 10 % tells the two apart, and
/// the Newtonian validation pipes meet it ten times over.
const STARTUP_TOLERANCE: f64 = 0.1;

/// A plug the figure shows: a flat core past half the radius, more than twice the 0.22 R of a
/// steady parabola's (at the 5 % of [`CORE_TOLERANCE`]).
const PLUG_CORE: f64 = 0.5;

/// "core 0.62 R (the start-up series: 0.78 R)".
fn core_text(f: &Facts) -> String {
    format!(
        "flat core (within {:.0} % of the fastest bin) out to {} R; the Newtonian start-up series over the same window: {} R",
        100.0 * CORE_TOLERANCE,
        show(f.core),
        show(f.startup_core)
    )
}

/// Figs 24–25 as shown: the profile at its instant has a plug's flat core.
fn plug_shown(case: &'static str, runs: &Runs) -> (String, bool) {
    let all = runs.of(case);
    let Some(f) = all.first().and_then(|o| o.facts()) else { return ("not run".into(), false) };
    // A run that stopped before the figure's instant shows nothing at it.
    (format!("{}{}", core_text(f), stops(all)), f.completed && f.core.is_some_and(|c| c >= PLUG_CORE))
}

/// Fig 26 as shown: the disruption starts about 0.16 s (rings then, voids by 0.4 s).
fn break_up_shown(runs: &Runs) -> (String, bool) {
    let all = runs.of("fig26_unstable_plug");
    let Some(o) = all.first() else { return ("not run".into(), false) };
    let at = o.facts().and_then(|f| f.unstable_at);
    let text = o.stop().unwrap_or_else(|| "completed to 0.4 s with its lattice whole".into());
    (text, at.is_some_and(|t| BREAK_WINDOW_S.contains(&t)))
}

/// The break of Fig 26 as shown (s): the figure has rings beginning at 0.16 s and voids by
/// 0.4 s; a break read from those snapshots lies between a quarter before the first (0.12 s)
/// and the second.
const BREAK_WINDOW_S: std::ops::RangeInclusive<f64> = 0.12..=0.4;

/// Fig 26 as physics: the lattice breaks up within the run.
fn break_up(runs: &Runs) -> (String, bool) {
    let all = runs.of("fig26_unstable_plug");
    let Some(o) = all.first() else { return ("not run".into(), false) };
    let broke = o.facts().and_then(|f| f.unstable_at).is_some_and(|t| t <= 0.4 + 1e-9);
    (o.stop().unwrap_or_else(|| "completed to 0.4 s with its lattice whole".into()), broke)
}

/// Figs 27–28: the plug points (by `plug`) lie at higher π1 than the other completed points.
fn pi1_map(case: &'static str, runs: &Runs, plug: fn(&Facts) -> bool) -> (String, bool) {
    let all = runs.of(case);
    let done: Vec<&Facts> = all.iter().filter_map(|o| o.facts()).filter(|f| f.completed).collect();
    let plugs: Vec<f64> = done.iter().filter(|f| plug(f)).map(|f| f.pi1).collect();
    let other: Vec<f64> = done.iter().filter(|f| !plug(f)).map(|f| f.pi1).collect();
    let lowest_plug = plugs.iter().copied().fold(f64::INFINITY, f64::min);
    let highest_other = other.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let holds = !plugs.is_empty() && !other.is_empty() && lowest_plug > highest_other;
    let text = format!(
        "plug at π1 = {} m⁴; no plug at π1 = {} m⁴{}",
        fmt_list(plugs.iter().copied()),
        fmt_list(other.iter().copied()),
        stops(all)
    );
    (text, holds)
}

fn steady_plug(f: &Facts) -> bool {
    f.regime == Some(Regime::Bingham)
}

fn flat_core(f: &Facts) -> bool {
    f.core.is_some_and(|c| c >= PLUG_CORE)
}

/// Fig 29: a yield stress (by `yielded`) at low π1 only when ε_CS is high enough: the highest
/// ε_CS has one at some π1, and the lowest ε_CS, run at that π1 or below, has none there.
fn yield_map(runs: &Runs, yielded: fn(&Facts) -> bool) -> (String, bool) {
    let all = runs.of("fig29_yield_stress_against_pi1");
    let mut by_eps: BTreeMap<u64, Vec<(f64, bool)>> = BTreeMap::new();
    for o in all.iter().filter(|o| o.completed()) {
        let f = o.facts().expect("a completed run has facts");
        by_eps.entry(o.axis("fluid.eps_cs").to_bits()).or_default().push((f.pi1, yielded(f)));
    }
    let lowest_yield =
        |points: &[(f64, bool)]| points.iter().filter(|p| p.1).map(|p| p.0).fold(f64::INFINITY, f64::min);
    let text = by_eps
        .iter()
        .map(|(e, p)| {
            let low = lowest_yield(p);
            let from = if low.is_finite() { format!("from π1 = {low:.3e} m⁴") } else { "none".into() };
            format!("ε_CS = {:.0e} J: yield stress {from} ({} runs)", f64::from_bits(*e), p.len())
        })
        .collect::<Vec<_>>()
        .join("; ");
    let holds = match (by_eps.values().next(), by_eps.values().next_back()) {
        (Some(lo), Some(hi)) if by_eps.len() >= 2 => {
            let p_hi = lowest_yield(hi);
            p_hi.is_finite() && lo.iter().any(|&(p, y)| p <= p_hi && !y) && lowest_yield(lo) > p_hi
        }
        _ => false,
    };
    (format!("{}{}", if text.is_empty() { "no completed run".into() } else { text }, stops(all)), holds)
}

fn steady_yield(f: &Facts) -> bool {
    steady_plug(f) && f.yield_stress.is_some_and(|t| t > 0.0)
}

fn fitted_yield(f: &Facts) -> bool {
    f.yield_stress.is_some_and(|t| t > 0.0)
}

// ---- §5.3: column collapse ---------------------------------------------------------------

const SOFT_RATIO: &str = "fig31_32_soft_ratio";
const ELASTIC_FACTOR: &str = "fig33_36_elastic_factor";

/// The elastic-factor run of stiffness rank `rank` (0: the gel, 2: the fluid; the paper's
/// 1e-2, 1e-3, 1e-4 J, scaled in the reduced cases to keep G_el at their ΔL).
fn ranked<'a>(runs: &Runs<'a>, rank: usize) -> Option<&'a Outcome> {
    let mut all = runs.of(ELASTIC_FACTOR).to_vec();
    all.sort_by(|a, b| b.axis("fluid.eps_cs").total_cmp(&a.axis("fluid.eps_cs")));
    all.get(rank).copied()
}

const GEL: usize = 0;
const MIDDLE: usize = 1;
const FLUID: usize = 2;

fn ranked_facts<'a>(runs: &Runs<'a>, rank: usize) -> Option<&'a Facts> {
    ranked(runs, rank).and_then(|o| o.facts())
}

/// The soft-ratio runs from the smallest ε_Soft to the largest, with their τ (s).
fn soft_ratio_taus(runs: &Runs) -> (Vec<Option<f64>>, String) {
    let mut all = runs.of(SOFT_RATIO).to_vec();
    all.sort_by(|a, b| a.axis("fluid.eps_soft").total_cmp(&b.axis("fluid.eps_soft")));
    let taus: Vec<Option<f64>> = all.iter().map(|o| o.facts().and_then(|f| f.tau)).collect();
    let text = format!(
        "τ = {} s at ε_Soft = {} J{}",
        taus.iter().map(|t| show(*t)).collect::<Vec<_>>().join(", "),
        fmt_list(all.iter().map(|o| o.axis("fluid.eps_soft"))),
        stops(&all)
    );
    (taus, text)
}

/// Fig 31 as physics: τ at the two soft ratios within [`SOFT_RATIO_TAU_TOLERANCE`] of each other.
fn soft_ratio_tau(runs: &Runs) -> (String, bool) {
    let (taus, text) = soft_ratio_taus(runs);
    let holds = match taus.as_slice() {
        [Some(a), Some(b)] => (a - b).abs() <= SOFT_RATIO_TAU_TOLERANCE * a.min(*b),
        _ => false,
    };
    (text, holds)
}

/// The paper's two τ (1.50 and 1.57 s) differ by 4.7 %; "minimal impact" is judged at twice that.
const SOFT_RATIO_TAU_TOLERANCE: f64 = 0.1;

/// Fig 31 as shown: τ = 1.50 s and 1.57 s, each within [`STATED_TOLERANCE`].
fn soft_ratio_tau_stated(runs: &Runs) -> (String, bool) {
    let (taus, text) = soft_ratio_taus(runs);
    let holds = match taus.as_slice() {
        [Some(a), Some(b)] => near(*a, 1.50) && near(*b, 1.57),
        _ => false,
    };
    (format!("{text}; the paper: 1.50 and 1.57 s"), holds)
}

/// The paper's stated times (τ, a duration, a bounce instant) are judged within 10 %: they are
/// given to three digits, and the paper does not define τ (rheolab's is the internal energy's
/// 99 % plateau, `docs/paper.md`), so a few per cent of it is the definition's.
const STATED_TOLERANCE: f64 = 0.1;

fn near(measured: f64, stated: f64) -> bool {
    (measured / stated - 1.0).abs() <= STATED_TOLERANCE
}

/// Fig 32: the kinetic energy peaks at the same time for both soft ratios.
fn soft_ratio_peaks(runs: &Runs) -> (String, bool) {
    let all = runs.of(SOFT_RATIO);
    let peaks: Vec<f64> = all.iter().filter_map(|o| o.facts().and_then(|f| f.kinetic_peak)).collect();
    let holds = peaks.len() == 2 && (peaks[0] - peaks[1]).abs() <= PEAK_TIME_TOLERANCE * peaks[0].max(peaks[1]);
    (format!("kinetic energy peaks at t = {} s{}", fmt_list(peaks.iter().copied()), stops(all)), holds)
}

/// "At essentially the same instants": within 5 % of the peak time, a few energy samples.
const PEAK_TIME_TOLERANCE: f64 = 0.05;

/// A gel releases less than 40 % of what spreading over the floor would (0.75).
const GEL_RELEASED: f64 = 0.3;
/// A fluid releases more than 80 % of it: the layer's ripples and the walls' kernel gap hold
/// back the rest.
const FLUID_RELEASED: f64 = 0.6;

/// Fig 33: the stiffest sample keeps its shape, the softest spreads.
fn gel_and_fluid(runs: &Runs) -> (String, bool) {
    let gel = ranked_facts(runs, GEL).and_then(|f| f.released);
    let fluid = ranked_facts(runs, FLUID).and_then(|f| f.released);
    let holds = gel.is_some_and(|g| g <= GEL_RELEASED) && fluid.is_some_and(|f| f >= FLUID_RELEASED);
    let text = format!(
        "released potential energy / (M g H/2) = {} (gel), {} (fluid){}",
        show(gel),
        show(fluid),
        stops(runs.of(ELASTIC_FACTOR))
    );
    (text, holds)
}

/// Fig 34 as shown: the gel steady by 0.43 s.
fn gel_time_stated(runs: &Runs) -> (String, bool) {
    let tau = ranked_facts(runs, GEL).and_then(|f| f.tau);
    (format!("τ = {} s; the paper: 0.43 s", show(tau)), tau.is_some_and(|t| near(t, 0.43)))
}

/// Fig 34 as physics: the gel comes to rest in at most half the fluid's time (the paper's
/// 0.43 s against 1.76 s is a quarter).
fn gel_time(runs: &Runs) -> (String, bool) {
    let (gel, fluid) = (ranked_facts(runs, GEL).and_then(|f| f.tau), ranked_facts(runs, FLUID).and_then(|f| f.tau));
    let holds = matches!((gel, fluid), (Some(g), Some(f)) if g <= GEL_TIME_FRACTION * f);
    (format!("τ = {} s (gel), {} s (fluid)", show(gel), show(fluid)), holds)
}

/// "Steady by about 0.43 s" where the fluid takes 1.76 s: the gel's τ at most half the fluid's.
const GEL_TIME_FRACTION: f64 = 0.5;

/// Figs 35–36: the number of potential-energy maxima of the run of stiffness `rank` within
/// `allowed`.
fn bounces(rank: usize, allowed: std::ops::RangeInclusive<usize>, runs: &Runs) -> (String, bool) {
    let f = ranked_facts(runs, rank);
    let count = f.and_then(|f| f.maxima);
    let text = format!(
        "{} potential-energy maxima, τ = {} s",
        count.map_or("–".into(), |c| c.to_string()),
        show(f.and_then(|f| f.tau))
    );
    (text, count.is_some_and(|c| allowed.contains(&c)))
}

/// Fig 35 as shown: the collapse lasts 1.76 s, with a bounce at 0.896 s.
fn fluid_times_stated(runs: &Runs) -> (String, bool) {
    let f = ranked_facts(runs, FLUID);
    let (tau, bounce) = (f.and_then(|f| f.tau), f.and_then(|f| f.first_bounce));
    let holds = tau.is_some_and(|t| near(t, 1.76)) && bounce.is_some_and(|b| near(b, 0.896));
    (format!("τ = {} s, first bounce at {} s; the paper: 1.76 s and 0.896 s", show(tau), show(bounce)), holds)
}

/// Fig 37 (and §5.3): the cylinder responds as the prism does at the same ε_CS.
fn cylinder(runs: &Runs) -> (String, bool) {
    let tc = runs.of("fig37_cylinder").first().and_then(|o| o.facts()).and_then(|f| f.tau);
    let tp = ranked_facts(runs, FLUID).and_then(|f| f.tau);
    let holds = matches!((tc, tp), (Some(c), Some(p)) if (c / p - 1.0).abs() <= CYLINDER_TAU_TOLERANCE);
    (format!("τ = {} s (cylinder), {} s (prism)", show(tc), show(tp)), holds)
}

/// "The same or equivalent type of responses": τ within 20 %, the cylinder's front having a
/// different path to the walls.
const CYLINDER_TAU_TOLERANCE: f64 = 0.2;

/// Fig 37: the unbalanced cylinder's centre of mass moves sideways by at least
/// [`ASYMMETRY_THRESHOLD`] of its radius.
fn asymmetry(runs: &Runs) -> (String, bool) {
    let Some(o) = runs.of("fig37_cylinder").first().copied() else { return ("not run".into(), false) };
    let shift = o.facts().and_then(|f| f.centre_shift);
    let text = match shift {
        Some(s) => format!("centre of mass shifted {s:.3} of the radius{}", stops(&[o])),
        None => format!("no centre-of-mass shift measured{}", stops(&[o])),
    };
    (text, o.completed() && shift.is_some_and(|s| s >= ASYMMETRY_THRESHOLD))
}

/// A non-symmetric collapse moves the fluid's centre of mass sideways by at least 5 % of the
/// column's radius (–): Figure 37 shows the column falling to one side, a shift of a good part
/// of the radius; 5 % is half a lattice spacing at the paper's ΔL, more than the rearrangement
/// of a lattice's edge rows moves it.
const ASYMMETRY_THRESHOLD: f64 = 0.05;

// ---- §2: the models in closed form ---------------------------------------------------------

/// Figs 3–5: the phases of the integrated Kelvin–Voigt and Maxwell models against tan δ = ωη/k
/// and k/(ωη).
fn closed_form_phases(_: &Runs) -> (String, bool) {
    let phases = closed_form::phases();
    let worst = phases.iter().map(|p| (p.fitted_deg - p.exact_deg).abs()).fold(0.0, f64::max);
    let text = phases
        .iter()
        .map(|p| {
            format!("{} at η = {} k/ω: δ = {:.3}° (closed form {:.3}°)", p.model, p.eta, p.fitted_deg, p.exact_deg)
        })
        .collect::<Vec<_>>()
        .join("; ");
    (format!("{text}; largest difference {worst:.1e}°"), worst <= CLOSED_FORM_TOLERANCE_DEG)
}

/// The integrated models' phases against the closed forms (degrees): RK4 at 2,000 steps a
/// period leaves 1e-10 of relative error, so 1e-6° is round-off of the fit with room to spare.
const CLOSED_FORM_TOLERANCE_DEG: f64 = 1e-6;

// ---- the table ---------------------------------------------------------------------------

macro_rules! judged {
    ($criterion:expr, $judge:expr) => {
        Column::Judged { criterion: $criterion, judge: $judge }
    };
}

/// The collapse rows' twin: none is needed.
const COLLAPSE_TWIN: Twin = Twin::None(
    "no twin: the collapse's parameters are physical (a free-surface flow at Mach 0.42); the full-size run (`rheolab paper --full`) is its test",
);
/// The plug rows' twin: none is known.
const PLUG_TWIN: Twin = Twin::None(
    "no twin yet: a stable elastic material whose yield stress (G_el times the affine yield strain) matches this pipe's wall stress ρ f R/2 = 0.1–1 Pa needs ε_CS near 1e-11 J at ΔL = 0.25 mm, where the elastic lattice's negative stiffness breaks it (docs/stability.md); moving σ off the neighbours, as the oscillatory twins do, is the next thing to try",
);

pub(super) const CLAIMS: &[Claim] = &[
    Claim {
        figure: "Figs 3–5",
        claim: "the Kelvin and Maxwell models under oscillating strain at η = k/ω, 0.5 k/ω and 2 k/ω: phase angles 45°, 26.6°, 63.4° (Kelvin–Voigt, the paper's eq. 4) and 45°, 63.4°, 26.6° (Maxwell, its eq. 3)",
        cases: &[],
        shown: judged!(
            "each model's differential equation integrated from rest (RK4, 2,000 steps a period, 20 periods settled), the last period fitted as a run is: δ within 1e-6° of the closed form",
            closed_form_phases
        ),
        physics: Column::NotApplicable("conceptual figures: the closed form is the claim (as_shown)"),
        twin: Twin::None("no run"),
    },
    Claim {
        figure: "Fig 11",
        claim: "a purely elastic sample shows G′ > G″ over a window of strain amplitudes, at every ε_CS and ω",
        cases: &[ELASTIC],
        shown: judged!(
            "the moving plate's stress over the whole run (start-up included, before any stop), as the paper's set-up plots it: at least one γ0 with G′ > G″ per (ε_CS, ω) series",
            |r| elastic_window(r, moving_plate)
        ),
        physics: judged!(
            "the steady moduli at the fixed plate, inertia corrected, of completed runs: at least one γ0 with G′ > G″ per (ε_CS, ω) series",
            |r| elastic_window(r, table_moduli)
        ),
        twin: Twin::Case(
            "ΔL 0.25 mm and a 1 mm gap (a rheometer's), σ = 0.6 ΔL so that U_CS is curved, not flat, at the nearest neighbours (the elastic mode of the paper's σ = ΔL is gone), ε_CS = 1e-12 J (G_el ≈ 2 Pa), c = 1 m/s (20 times the shear-wave speed), μ = 0 with δ-SPH 0.1 against the inviscid step's acoustic mode",
        ),
    },
    Claim {
        figure: "Figs 12–13",
        claim: "below a threshold ε_Soft the elastic lattice breaks, above it the lattice holds",
        cases: &[SOFT_THRESHOLD],
        shown: Column::NotApplicable(
            "the timelines are snapshots at 1e-5–1e-4 s, before any mode has grown: the threshold is as_physics's",
        ),
        physics: judged!(
            "a threshold: with ε_Soft from 0 to 4 ε_CS (Table 1's FCC range is 1.25–4), every run below some ε_Soft stops unstable and every run at or above it completes whole, both seen",
            soft_threshold
        ),
        twin: Twin::None("no twin: the claim is about the paper's lattice itself; the Fig 11 twin moves σ off the neighbours instead"),
    },
    Claim {
        figure: "Fig 16",
        claim: "a purely viscous sample shows G″ > G′ at every frequency and amplitude (δ ≈ 90°, Figs 14–15)",
        cases: &[VISCOUS],
        shown: judged!(
            "the moving plate's stress over the whole run, as the paper's set-up plots it (at the paper's 0.12 m gap |q| ≥ 134: the fixed plate sees a Stokes layer's tail), a quarter period at least: δ within 10° of 90° at every point",
            |r| phases_within(r, VISCOUS, moving_plate, VISCOUS_PHASE_DEG)
        ),
        physics: judged!(
            "the steady moduli at the fixed plate of completed runs: G″ > G′ (δ > 45°) at every point, and every point completed",
            |r| phases_within(r, VISCOUS, table_moduli, 45.0..=90.0)
        ),
        twin: Twin::Case(
            "ΔL 0.25 mm and a 1 mm gap, μ = 0.1 Pa s (|q| = 0.25 at 6.28 rad/s, where a plate rheometer measures the material, not its inertia), c = 1 m/s (c h/ν = 4.9, inside the step's stable range)",
        ),
    },
    Claim {
        figure: "Fig 19",
        claim: "a viscoelastic sample has 0° < δ < 90°, depending on ω and γ0",
        cases: &[VISCOELASTIC],
        shown: judged!(
            "the moving plate's stress over the whole run: δ within 5°–85° at every point and spread over more than 5°",
            |r| viscoelastic(r, moving_plate)
        ),
        physics: judged!(
            "the steady moduli at the fixed plate of completed runs: δ within 5°–85° at every point and spread over more than 5°",
            |r| viscoelastic(r, table_moduli)
        ),
        twin: Twin::Case(
            "the Fig 11 twin's lattice (G_el ≈ 2 Pa) with μ = 0.15 Pa s, so that ωμ/G_el spans 0.5–1 at ω = 6.28 and 12.57 rad/s (δ ≈ 27°–45° by Kelvin–Voigt); at the paper's ΔL = 5 mm G_el = 2,214 Pa against ωμ ≤ 0.6 Pa puts δ at 0.008°, elastic by construction",
        ),
    },
    Claim {
        figure: "Fig 23",
        claim: "ε_CS = 0 gives a Newtonian parabola at t = 0.4032 s",
        cases: &["fig23_newtonian_pipe"],
        shown: judged!(
            "the profile at 0.4032 s (νt/R² = 0.1) within 10 % L2 of the Newtonian start-up series at that instant (the series itself is 19 % from the parabola then)",
            startup_profile
        ),
        physics: judged!(
            "a steady Newtonian parabola: regime newtonian in a completed, steady run (c = 0.1 m/s against a steady centre speed of 0.5 m/s is Mach 5)",
            |r| regime("fig23_newtonian_pipe", Regime::Newtonian, r)
        ),
        twin: Twin::Case(
            "μ = 1e-2 Pa s and c = 0.5 m/s: the steady centre speed f R²/(4ν) = 0.05 m/s is Mach 0.1, and t_end = 0.3 s is νt/R² = 0.75, past the 0.6 a start-up needs to come within 2 % of steady",
        ),
    },
    Claim {
        figure: "Fig 24",
        claim: "ε_CS = 1e-14 J gives a plug (Bingham flow), with the caption's μ = 1e-4 Pa s",
        cases: &["fig24_plug_pipe_caption"],
        shown: judged!(
            "the profile at 0.4032 s (the run reaching it) has a flat core (within 5 % of the fastest bin) past 0.5 R, twice a parabola's 0.22 R; the start-up series' own core at that instant is given beside it",
            |r| plug_shown("fig24_plug_pipe_caption", r)
        ),
        physics: judged!("a steady plug: regime bingham in a completed, steady run", |r| regime(
            "fig24_plug_pipe_caption",
            Regime::Bingham,
            r
        )),
        twin: PLUG_TWIN,
    },
    Claim {
        figure: "Fig 24",
        claim: "ε_CS = 1e-14 J gives a plug (Bingham flow), with the text's μ = 1e-3 Pa s",
        cases: &["fig24_plug_pipe_text"],
        shown: judged!(
            "the profile at 0.4032 s has a flat core past 0.5 R (the paper gives μ = 1e-4 in the caption and 1e-3 in the text)",
            |r| plug_shown("fig24_plug_pipe_text", r)
        ),
        physics: judged!("a steady plug: regime bingham in a completed, steady run", |r| regime(
            "fig24_plug_pipe_text",
            Regime::Bingham,
            r
        )),
        twin: PLUG_TWIN,
    },
    Claim {
        figure: "Fig 25",
        claim: "ε_CS = 0 and μ = 1e-6 Pa s give a plug (Bingham flow) without elasticity",
        cases: &["fig25_plug_without_elasticity"],
        shown: judged!(
            "the profile at 0.6 s has a flat core past 0.5 R; at νt/R² = 1.5e-4 the Newtonian start-up series has one too",
            |r| plug_shown("fig25_plug_without_elasticity", r)
        ),
        physics: judged!(
            "a steady plug: regime bingham in a completed, steady run (a Newtonian fluid has none: the claim is false as physics)",
            |r| regime("fig25_plug_without_elasticity", Regime::Bingham, r)
        ),
        twin: Twin::None("no twin: a fluid without elasticity has no steady plug; the claim is the start-up's (as_shown)"),
    },
    Claim {
        figure: "Fig 26",
        claim: "ε_CS = 1e-12 J with μ = 1e-6 Pa s breaks the lattice up by t = 0.4 s",
        cases: &["fig26_unstable_plug"],
        shown: judged!(
            "the disruption as the snapshots show it: rings from 0.16 s, voids by 0.4 s; the run must stop unstable between 0.12 s and 0.4 s",
            break_up_shown
        ),
        physics: judged!("the material is unstable: the run stops unstable at or before 0.4 s", break_up),
        twin: Twin::None("no twin: the claim is an instability; the stabilised column asks whether it is the model's or the step's"),
    },
    Claim {
        figure: "Fig 27",
        claim: "without elasticity, plug flow appears at high π1 (low μ)",
        cases: &["fig27_pi1_map_without_elasticity"],
        shown: judged!(
            "a plug as the profiles show it at their instant (a flat core past 0.5 R), at higher π1 than every completed point without one; π1 has the unit m⁴ (eq. 32)",
            |r| pi1_map("fig27_pi1_map_without_elasticity", r, flat_core)
        ),
        physics: judged!(
            "a steady plug (regime bingham) at higher π1 than every other completed point, both kinds seen",
            |r| pi1_map("fig27_pi1_map_without_elasticity", r, steady_plug)
        ),
        twin: Twin::None("no twin: without elasticity a steady plug is not physical (Fig 25)"),
    },
    Claim {
        figure: "Fig 28",
        claim: "with ε_CS = 1e-14 J, plug flow appears at high π1 (low μ)",
        cases: &["fig28_pi1_map_elastic"],
        shown: judged!(
            "a plug as the profiles show it at their instant (a flat core past 0.5 R), at higher π1 than every completed point without one",
            |r| pi1_map("fig28_pi1_map_elastic", r, flat_core)
        ),
        physics: judged!(
            "a steady plug (regime bingham) at higher π1 than every other completed point, both kinds seen",
            |r| pi1_map("fig28_pi1_map_elastic", r, steady_plug)
        ),
        twin: PLUG_TWIN,
    },
    Claim {
        figure: "Fig 29",
        claim: "a yield stress appears at low π1 only when ε_CS is high enough",
        cases: &["fig29_yield_stress_against_pi1"],
        shown: judged!(
            "the Bingham fit of each profile at its instant, steady or not: the highest ε_CS has a yield stress at some π1, and the lowest ε_CS has a completed run at that π1 or below without one, and none below it",
            |r| yield_map(r, fitted_yield)
        ),
        physics: judged!(
            "the same with a steady plug's yield stress (regime bingham)",
            |r| yield_map(r, steady_yield)
        ),
        twin: PLUG_TWIN,
    },
    Claim {
        figure: "Fig 31",
        claim: "ε_Soft = 0.2 or 0.6 ε_CS changes the collapse little: τ = 1.50 and 1.57 s",
        cases: &[SOFT_RATIO],
        shown: judged!(
            "the stated τ: 1.50 s and 1.57 s, each within 10 % (stated to three digits; the paper does not define τ)",
            soft_ratio_tau_stated
        ),
        physics: judged!("the two τ within 10 % of each other (the paper's differ by 4.7 %)", soft_ratio_tau),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 32",
        claim: "the energy budgets of both soft ratios peak at the same instants",
        cases: &[SOFT_RATIO],
        shown: Column::NotApplicable("the figure is the budget over the whole run: its reading is as_physics's"),
        physics: judged!("kinetic-energy peaks within 5 % of each other's time", soft_ratio_peaks),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 33",
        claim: "ε_CS = 1e-2 J keeps its shape (a gel), 1e-4 J collapses (a fluid)",
        cases: &[ELASTIC_FACTOR],
        shown: Column::NotApplicable("the side views at 0.2–1.1 τ show the end states as_physics judges"),
        physics: judged!(
            "released potential energy ≤ 0.3 M g H/2 for the gel, ≥ 0.6 for the fluid (spread over the floor: 0.75)",
            gel_and_fluid
        ),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 34",
        claim: "ε_CS = 1e-2 J is steady by about 0.43 s",
        cases: &[ELASTIC_FACTOR],
        shown: judged!("the stated time: the gel's τ within 10 % of 0.43 s", gel_time_stated),
        physics: judged!(
            "the gel comes to rest early: its τ at most half the fluid's (the paper's 0.43 s against 1.76 s is a quarter)",
            gel_time
        ),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 35",
        claim: "ε_CS = 1e-4 J bounces: at least three maxima of the potential energy; the collapse lasts 1.76 s with a bounce at 0.896 s",
        cases: &[ELASTIC_FACTOR],
        shown: judged!(
            "the stated times: τ within 10 % of 1.76 s and the first bounce (the first potential-energy maximum standing 1 % of M g H/2 above the minimum before it) within 10 % of 0.896 s",
            fluid_times_stated
        ),
        physics: judged!(
            "at least three potential-energy maxima standing out by 1 % of M g H/2 (the collapse's own count)",
            |r| bounces(FLUID, 3..=usize::MAX, r)
        ),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 36",
        claim: "ε_CS = 1e-3 J collapses without multiple maxima of the potential energy",
        cases: &[ELASTIC_FACTOR],
        shown: Column::NotApplicable("the figure is the budget over the whole run: its reading is as_physics's"),
        physics: judged!("at most one maximum standing out by 1 % of M g H/2", |r| bounces(MIDDLE, 0..=1, r)),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 37",
        claim: "a cylindrical column responds as the prism does (§5.3)",
        cases: &["fig37_cylinder", ELASTIC_FACTOR],
        shown: Column::NotApplicable("the snapshots show the response as_physics judges"),
        physics: judged!(
            "τ within 20 % of the prism's at ε_CS = 1e-4 J (the cylinder with ε_Soft = 0.2 ε_CS, as Fig 37's caption; Fig 31 finds the soft ratio changes τ little)",
            cylinder
        ),
        twin: COLLAPSE_TWIN,
    },
    Claim {
        figure: "Fig 37",
        claim: "a deliberately unbalanced lattice makes the cylinder collapse non-symmetrically",
        cases: &["fig37_cylinder"],
        shown: Column::NotApplicable("the snapshots show the shift as_physics measures"),
        physics: judged!(
            "the fluid's centre of mass moves sideways by ≥ 5 % of the radius (half a lattice spacing at the paper's ΔL); the unbalance is the paper's unstated choice: the fluid lattice shifted by ΔL/8 along x (`geometry.unbalance`)",
            asymmetry
        ),
        twin: COLLAPSE_TWIN,
    },
];

#[cfg(test)]
mod tests {
    //! Every judge fed a result for which its claim is true and one for which it is false.

    use super::super::tests::outcome;
    use super::*;

    fn runs(outcomes: &[Outcome]) -> Runs<'_> {
        Runs::of_variant(outcomes, super::super::Variant::AsMade)
    }

    /// The verdict of the column (`shown` or not) of the claim of `figure` whose claim text
    /// contains `which`.
    fn judged(figure: &str, which: &str, shown: bool, outcomes: &[Outcome]) -> bool {
        let claim = CLAIMS.iter().find(|c| c.figure == figure && c.claim.contains(which)).expect("the claim");
        let column = if shown { &claim.shown } else { &claim.physics };
        column.verdict(&runs(outcomes)).holds.expect("a judged column")
    }

    fn done() -> Facts {
        Facts { completed: true, ..Facts::default() }
    }

    fn oscillatory(case: &'static str, g: (f64, f64), completed: bool) -> Outcome {
        let axes = [
            ("fluid.eps_cs", 1e-5),
            ("drive.angular_frequency", std::f64::consts::TAU),
            ("drive.strain_amplitude", 0.03),
        ];
        let facts = Facts { completed, moduli: completed.then_some(g), moving_plate: Some(g), ..Facts::default() };
        outcome(case, &axes, facts)
    }

    #[test]
    fn the_oscillatory_judges_can_fail() {
        for shown in [true, false] {
            assert!(judged("Fig 11", "", shown, &[oscillatory(ELASTIC, (2.0, 0.1), true)]));
            assert!(!judged("Fig 11", "", shown, &[oscillatory(ELASTIC, (0.1, 2.0), true)]));
            assert!(judged("Fig 16", "", shown, &[oscillatory(VISCOUS, (0.01, 2.0), true)]));
            assert!(!judged("Fig 16", "", shown, &[oscillatory(VISCOUS, (2.0, 0.5), true)]));
            let two = |a, b| [oscillatory(VISCOELASTIC, a, true), oscillatory(VISCOELASTIC, b, true)];
            assert!(judged("Fig 19", "", shown, &two((1.0, 0.3), (1.0, 1.0))));
            assert!(!judged("Fig 19", "", shown, &two((1.0, 0.001), (1.0, 0.002))), "elastic: δ ≈ 0°");
            assert!(!judged("Fig 19", "", shown, &two((1.0, 0.5), (1.0, 0.51))), "δ the same at both points");
        }
        // A run that broke has its moving plate's moduli, not steady ones.
        assert!(judged("Fig 11", "", true, &[oscillatory(ELASTIC, (2.0, 0.1), false)]));
        assert!(!judged("Fig 11", "", false, &[oscillatory(ELASTIC, (2.0, 0.1), false)]));
    }

    fn pipe(case: &'static str, facts: Facts) -> Vec<Outcome> {
        vec![outcome(case, &[], facts)]
    }

    #[test]
    fn the_pipe_judges_can_fail() {
        let c23 = "fig23_newtonian_pipe";
        assert!(judged("Fig 23", "", true, &pipe(c23, Facts { startup_error: Some(0.05), ..done() })));
        assert!(!judged("Fig 23", "", true, &pipe(c23, Facts { startup_error: Some(0.3), ..done() })));
        assert!(judged("Fig 23", "", false, &pipe(c23, Facts { regime: Some(Regime::Newtonian), ..done() })));
        assert!(!judged("Fig 23", "", false, &pipe(c23, Facts { regime: Some(Regime::Developing), ..done() })));
        for (which, case) in [("caption", "fig24_plug_pipe_caption"), ("text", "fig24_plug_pipe_text")] {
            assert!(judged("Fig 24", which, true, &pipe(case, Facts { core: Some(0.7), ..done() })));
            assert!(!judged("Fig 24", which, true, &pipe(case, Facts { core: Some(0.22), ..done() })));
            assert!(judged("Fig 24", which, false, &pipe(case, Facts { regime: Some(Regime::Bingham), ..done() })));
            let unsteady = Facts { regime: Some(Regime::Developing), core: Some(0.9), ..done() };
            assert!(!judged("Fig 24", which, false, &pipe(case, unsteady)));
        }
        let c25 = "fig25_plug_without_elasticity";
        assert!(judged("Fig 25", "", true, &pipe(c25, Facts { core: Some(0.9), ..done() })));
        assert!(!judged("Fig 25", "", true, &pipe(c25, Facts { core: Some(0.3), ..done() })));
        assert!(!judged("Fig 25", "", false, &pipe(c25, Facts { regime: Some(Regime::Newtonian), ..done() })));
        let c26 = "fig26_unstable_plug";
        let broke = |t| pipe(c26, Facts { unstable_at: Some(t), stop: Some("unstable".into()), ..Facts::default() });
        assert!(judged("Fig 26", "", true, &broke(0.2)));
        assert!(!judged("Fig 26", "", true, &broke(0.049)), "too early for the figure's 0.16 s");
        assert!(judged("Fig 26", "", false, &broke(0.049)));
        assert!(!judged("Fig 26", "", false, &pipe(c26, done())), "whole to its end");
    }

    #[test]
    fn the_pi1_and_yield_maps_can_fail() {
        let point = |case, pi1, plug: bool| {
            let regime = Some(if plug { Regime::Bingham } else { Regime::Newtonian });
            let core = Some(if plug { 0.8 } else { 0.2 });
            outcome(case, &[], Facts { pi1, regime, core, ..done() })
        };
        for (figure, case) in [("Fig 27", "fig27_pi1_map_without_elasticity"), ("Fig 28", "fig28_pi1_map_elastic")] {
            for shown in [true, false] {
                assert!(judged(figure, "", shown, &[point(case, 1e-6, true), point(case, 1e-12, false)]));
                assert!(
                    !judged(figure, "", shown, &[point(case, 1e-12, true), point(case, 1e-6, false)]),
                    "plugs at low π1"
                );
                assert!(!judged(figure, "", shown, &[point(case, 1e-6, true)]), "one kind only");
            }
        }
        let case = "fig29_yield_stress_against_pi1";
        let point = |eps: f64, pi1, yielded: bool| {
            let facts = Facts {
                pi1,
                regime: Some(Regime::Bingham),
                yield_stress: Some(if yielded { 0.1 } else { 0.0 }),
                ..done()
            };
            outcome(case, &[("fluid.eps_cs", eps)], facts)
        };
        for shown in [true, false] {
            let holds = [point(1e-12, 1e-9, true), point(1e-14, 1e-9, false), point(1e-14, 1e-6, true)];
            assert!(judged("Fig 29", "", shown, &holds));
            // Both ε_CS yield at the same π1: the yield stress does not need the higher ε_CS.
            let both = [point(1e-12, 1e-9, true), point(1e-14, 1e-9, true)];
            assert!(!judged("Fig 29", "", shown, &both));
            // The lower ε_CS never ran where the higher one yields: nothing tells them apart.
            let apart = [point(1e-12, 1e-9, true), point(1e-14, 1e-6, false)];
            assert!(!judged("Fig 29", "", shown, &apart));
        }
    }

    fn collapse(case: &'static str, axes: &[(&str, f64)], facts: Facts) -> Outcome {
        outcome(case, axes, facts)
    }

    /// The elastic-factor sweep: (τ, released, maxima, first bounce) of the gel, the middle
    /// and the fluid.
    fn factor(runs: [(f64, f64, usize, f64); 3]) -> Vec<Outcome> {
        [0.64, 0.064, 0.0064]
            .iter()
            .zip(runs)
            .map(|(&eps, (tau, released, maxima, bounce))| {
                let facts = Facts {
                    tau: Some(tau),
                    released: Some(released),
                    maxima: Some(maxima),
                    first_bounce: Some(bounce),
                    ..done()
                };
                collapse(ELASTIC_FACTOR, &[("fluid.eps_cs", eps)], facts)
            })
            .collect()
    }

    #[test]
    fn the_collapse_judges_can_fail() {
        let soft = |a: f64, b: f64, ka: f64, kb: f64| {
            [(1.28e-3, a, ka), (3.84e-3, b, kb)].map(|(e, tau, peak)| {
                collapse(
                    SOFT_RATIO,
                    &[("fluid.eps_soft", e)],
                    Facts { tau: Some(tau), kinetic_peak: Some(peak), ..done() },
                )
            })
        };
        assert!(judged("Fig 31", "", true, &soft(1.5, 1.57, 0.3, 0.3)));
        assert!(!judged("Fig 31", "", true, &soft(1.9, 1.91, 0.3, 0.3)), "close together, far from the stated τ");
        assert!(judged("Fig 31", "", false, &soft(1.9, 1.91, 0.3, 0.3)));
        assert!(!judged("Fig 31", "", false, &soft(1.5, 2.0, 0.3, 0.3)));
        assert!(judged("Fig 32", "", false, &soft(1.5, 1.5, 0.3, 0.305)));
        assert!(!judged("Fig 32", "", false, &soft(1.5, 1.5, 0.3, 0.4)));
        let paper = factor([(0.43, 0.1, 0, f64::NAN), (1.2, 0.5, 1, 0.5), (1.76, 0.7, 3, 0.896)]);
        assert!(judged("Fig 33", "", false, &paper));
        assert!(judged("Fig 34", "", true, &paper) && judged("Fig 34", "", false, &paper));
        assert!(judged("Fig 35", "", true, &paper) && judged("Fig 35", "", false, &paper));
        assert!(judged("Fig 36", "", false, &paper));
        // A gel that slumps, settles late and bounces; a middle that bounces; a fluid that
        // stands and bounces early.
        let wrong = factor([(1.36, 0.5, 3, 0.3), (1.5, 0.6, 2, 0.5), (1.9, 0.2, 2, 0.5)]);
        for (figure, shown) in [
            ("Fig 33", false),
            ("Fig 34", true),
            ("Fig 34", false),
            ("Fig 35", true),
            ("Fig 35", false),
            ("Fig 36", false),
        ] {
            assert!(!judged(figure, "", shown, &wrong), "{figure} (shown: {shown})");
        }
        let cylinder =
            |tau, shift| collapse("fig37_cylinder", &[], Facts { tau: Some(tau), centre_shift: Some(shift), ..done() });
        let with = |c: Outcome| {
            let mut all = paper
                .iter()
                .map(|o| {
                    outcome(ELASTIC_FACTOR, &[("fluid.eps_cs", o.axis("fluid.eps_cs"))], o.facts().unwrap().clone())
                })
                .collect::<Vec<_>>();
            all.push(c);
            all
        };
        assert!(judged("Fig 37", "prism", false, &with(cylinder(1.7, 0.0))));
        assert!(!judged("Fig 37", "prism", false, &with(cylinder(1.2, 0.0))));
        assert!(judged("Fig 37", "unbalanced", false, &with(cylinder(1.7, 0.1))));
        assert!(!judged("Fig 37", "unbalanced", false, &with(cylinder(1.7, 0.017))));
    }

    #[test]
    fn the_soft_threshold_judge_can_fail() {
        let run = |soft: f64, whole: bool| {
            let facts = if whole {
                done()
            } else {
                Facts { unstable_at: Some(0.1), stop: Some("unstable".into()), ..Facts::default() }
            };
            outcome(SOFT_THRESHOLD, &[("fluid.eps_soft", soft), ("fluid.eps_cs", 1e-5)], facts)
        };
        assert!(judged("Figs 12–13", "", false, &[run(0.0, false), run(4e-6, true), run(4e-5, true)]));
        assert!(
            !judged("Figs 12–13", "", false, &[run(0.0, true), run(4e-6, false), run(4e-5, false)]),
            "the other way round"
        );
        assert!(!judged("Figs 12–13", "", false, &[run(0.0, false), run(4e-5, false)]), "all break");
        assert!(
            !judged("Figs 12–13", "", false, &[run(0.0, false), run(4e-6, true), run(4e-5, false)]),
            "no single threshold"
        );
    }

    #[test]
    fn the_closed_form_row_holds_on_the_integrated_models() {
        assert!(judged("Figs 3–5", "", true, &[]));
    }
}
