//! `rheolab paper`: the paper's figures re-run on the reduced cases of `cases/paper/reduced/`
//! (or the full-size pipes and collapses of `cases/paper/`), each figure's claim checked by
//! numbers in four columns: as the figure shows it, as physics, stabilised, and on a twin.
//! [`docs/paper.md`](../../docs/paper.md) holds the table of the figures, the parameters the
//! paper states and the choices where it is silent; `cases/paper/README.md` states each
//! reduction and each twin.
//!
//! A claim is the paper's; what is measured is rheolab's; a claim that does not hold is
//! reported as such, with the tolerance it was judged by and why that tolerance.

pub mod catalogue;
mod claims;
mod closed_form;
mod facts;
mod stabilise;

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::{json, Value};

use crate::report::Report;
use crate::scene::run;
use crate::sweep;
use claims::CLAIMS;
use facts::Facts;
use stabilise::{stabilise, Stabiliser};

/// A case to run: its name in the [`catalogue`], the axes `--quick` runs instead of the
/// reduced file's (values inside the file's ranges), and whether `--full` runs its full-size
/// file (the pipes and collapses; the oscillatory sweeps stay reduced, `rheolab paper --full`
/// says what they would cost).
struct Case {
    name: &'static str,
    quick_axes: Option<&'static str>,
    full_size: bool,
}

macro_rules! case {
    ($name:literal, $quick:expr) => {
        Case { name: $name, quick_axes: $quick, full_size: true }
    };
    ($name:literal, $quick:expr, reduced only) => {
        Case { name: $name, quick_axes: $quick, full_size: false }
    };
}

/// The quick collapse: ΔL doubled again (0.1 m, h = 2.1 ΔL), α halved again (μ = αchρ/10
/// kept) and ε_CS × 8 (G_el = C ε_CS/ΔL³ kept), written after the case's own axes.
macro_rules! coarse {
    () => {
        r#""lattice.dl": [0.1], "lattice.h": [0.21], "fluid.viscosity.alpha": [0.2]}"#
    };
}

const CASES: &[Case] = &[
    case!(
        "fig11_elastic",
        Some(r#"{"fluid.eps_cs": [1e-5], "drive.strain_amplitude": [0.03], "drive.angular_frequency": [6.28]}"#), reduced only
    ),
    case!("fig12_13_soft_threshold", Some(r#"{"fluid.eps_soft": [0.0, 4e-6, 1.25e-5, 4e-5]}"#), reduced only),
    case!(
        "fig16_viscous",
        Some(r#"{"fluid.viscosity.mu": [1e-3], "drive.strain_amplitude": [0.3], "drive.angular_frequency": [31.42]}"#), reduced only
    ),
    case!(
        "fig19_viscoelastic",
        Some(
            r#"{"fluid.viscosity.mu": [0.1], "drive.strain_amplitude": [0.1], "drive.angular_frequency": [3.14, 6.28]}"#
        ), reduced only
    ),
    case!("fig23_newtonian_pipe", None),
    case!("fig24_plug_pipe_caption", None),
    case!("fig24_plug_pipe_text", None),
    case!("fig25_plug_without_elasticity", None),
    case!("fig26_unstable_plug", None),
    case!(
        "fig27_pi1_map_without_elasticity",
        Some(r#"{"fluid.viscosity.mu": [1e-6, 1e-3], "drive.body_force": [0.1]}"#)
    ),
    case!("fig28_pi1_map_elastic", Some(r#"{"fluid.viscosity.mu": [1e-6, 1e-3], "drive.body_force": [0.1]}"#)),
    case!(
        "fig29_yield_stress_against_pi1",
        Some(r#"{"fluid.eps_cs": [1e-14, 1e-12], "fluid.viscosity.mu": [1e-6, 1e-4], "drive.body_force": [0.1]}"#)
    ),
    case!(
        "fig31_32_soft_ratio",
        Some(concat!(r#"{"fluid.eps_cs": [6.4e-3], "fluid.eps_soft": [1.28e-3, 3.84e-3], "#, coarse!()))
    ),
    case!("fig33_36_elastic_factor", Some(concat!(r#"{"fluid.eps_cs": [0.64, 0.064, 0.0064], "#, coarse!()))),
    case!("fig37_cylinder", Some(concat!(r#"{"fluid.eps_cs": [6.4e-3], "fluid.eps_soft": [1.28e-3], "#, coarse!()))),
];

/// Which set of runs a point belongs to: the case as the paper made it, the same with the
/// stabiliser the stability analysis recommends, or the case's twin (`cases/paper/twins/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Variant {
    AsMade,
    Stabilised,
    Twin,
}

/// One point of a case to run.
pub struct Point {
    /// The case's file name without `.json`.
    pub case: &'static str,
    /// The axis values of the point, `path=value` joined by spaces (empty for a single spec).
    pub label: String,
    pub variant: Variant,
    values: Vec<(String, Value)>,
    spec: crate::spec::Spec,
    stabiliser: Option<Stabiliser>,
}

/// A point run: what the judges read of its report, or why it did not run.
pub struct Outcome {
    case: &'static str,
    variant: Variant,
    values: Vec<(String, Value)>,
    facts: Result<Facts, String>,
    wall_time_s: f64,
    /// The recommended stabiliser of an as-made point, and what it set.
    stabiliser: Option<Recommended>,
    /// The report, when the point ran.
    pub report: Option<Report>,
}

/// What the analysis recommended for an as-made point, without the stabilised spec.
#[derive(Clone, Debug, PartialEq)]
enum Recommended {
    NotNeeded,
    Unavailable(String),
    Applied(String),
}

impl Outcome {
    /// The value of `path` at this point: its axis value, else its run's normalised spec's.
    fn axis(&self, path: &str) -> f64 {
        let axis = self.values.iter().find(|(p, _)| p == path).map(|(_, v)| v);
        let spec = || self.report.as_ref().and_then(|r| path.split('.').try_fold(&r.spec, |v, key| v.get(key)));
        axis.or_else(spec).and_then(Value::as_f64).unwrap_or(f64::NAN)
    }

    fn facts(&self) -> Option<&Facts> {
        self.facts.as_ref().ok()
    }

    fn completed(&self) -> bool {
        self.facts().is_some_and(|f| f.completed)
    }

    /// How the run ended when it did not complete: the stop's reason and time, or the error.
    fn stop(&self) -> Option<String> {
        match &self.facts {
            Err(e) => Some(format!("not run: {e}")),
            Ok(f) => f.stop.clone(),
        }
    }
}

/// A column's verdict.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    /// Whether the claim holds by the criterion; null where the column does not apply.
    pub holds: Option<bool>,
    /// What is judged, with the tolerance and why it is that; where the column does not apply,
    /// why.
    pub criterion: String,
    /// What rheolab measured (empty where nothing was run).
    pub measured: String,
}

/// A figure's claim, judged four ways.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The figure (or figures), e.g. `Fig 11`.
    pub figure: &'static str,
    /// What the paper claims.
    pub claim: &'static str,
    /// The quantity the figure shows, at the instant it shows it, judged the way the figure
    /// can be read.
    pub as_shown: Verdict,
    /// The steady meaning of the claim (a yield stress, a steady plug, steady moduli).
    pub as_physics: Verdict,
    /// `as_physics` on the case run with what the stability analysis recommends.
    pub stabilised: Verdict,
    /// `as_physics` on the nearest material and geometry in which the phenomenon is physical
    /// and the run stable (`cases/paper/twins/`).
    pub twin: Verdict,
    /// The reduced (or full-size) cases it was judged on.
    pub cases: Vec<&'static str>,
    /// Wall time of every run behind the row (s).
    pub wall_time_s: f64,
}

/// The twin of a case, by the case's name: a file of `cases/paper/twins/`.
fn twin_file(case: &str) -> Option<&'static str> {
    TWINS.iter().find(|(name, _)| *name == case).map(|(_, text)| *text)
}

macro_rules! twins {
    ($($name:literal),* $(,)?) => {
        const TWINS: &[(&str, &str)] = &[$(($name, include_str!(concat!("../../cases/paper/twins/", $name, ".json")))),*];
    };
}

twins!("fig11_elastic", "fig16_viscous", "fig19_viscoelastic", "fig23_newtonian_pipe");

/// The figures `--only` may name, in the order of the paper.
pub fn figures() -> Vec<&'static str> {
    CLAIMS.iter().map(|c| c.figure).collect()
}

/// Which size of the paper's cases to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// The reduced cases on their `--quick` axes.
    Quick,
    /// The reduced cases (`cases/paper/reduced/`).
    Reduced,
    /// The full-size cases (`cases/paper/`) of the pipes and collapses.
    Full,
}

/// The points to run for the claims of `only` (every claim when empty), at `size`: each
/// case as made, its stabilised runs where the analysis recommends a stabiliser, and its twin.
pub fn points(size: Size, only: &[String]) -> Result<Vec<Point>, String> {
    let mut out = Vec::new();
    for mut p in as_made(size, only)? {
        let stabiliser = stabilise(&p.spec);
        if let Stabiliser::Applied(spec, _) = &stabiliser {
            out.push(Point { variant: Variant::Stabilised, spec: (**spec).clone(), ..p.clone_axes() });
        }
        p.stabiliser = Some(stabiliser);
        out.push(p);
    }
    if size != Size::Full {
        for case in CASES.iter().filter(|case| wanted(only).iter().any(|c| c.cases.contains(&case.name))) {
            if let Some(text) = twin_file(case.name) {
                out.extend(expand(case.name, text, None, Variant::Twin)?);
            }
        }
    }
    Ok(out)
}

/// The claims of `only` (every claim when empty).
fn wanted(only: &[String]) -> Vec<&'static Claim> {
    CLAIMS.iter().filter(|c| selected(c, only)).collect()
}

/// The as-made points of the claims of `only` at `size`, without their stabilisers.
pub(crate) fn as_made(size: Size, only: &[String]) -> Result<Vec<Point>, String> {
    let wanted = wanted(only);
    if wanted.is_empty() {
        return Err(format!("no figure matches {only:?}; the figures are {:?}", figures()));
    }
    let mut out = Vec::new();
    for case in CASES.iter().filter(|case| wanted.iter().any(|c| c.cases.contains(&case.name))) {
        if size == Size::Full && !case.full_size {
            continue;
        }
        let file = catalogue::file(case.name).ok_or_else(|| format!("{}: not in the catalogue", case.name))?;
        let text = if size == Size::Full { file.full } else { file.reduced };
        let quick = if size == Size::Quick { case.quick_axes } else { None };
        out.extend(expand(case.name, text, quick, Variant::AsMade)?);
    }
    Ok(out)
}

impl Point {
    /// The same case and axes, for another variant's spec.
    fn clone_axes(&self) -> Point {
        Point {
            case: self.case,
            label: self.label.clone(),
            variant: self.variant,
            values: self.values.clone(),
            spec: self.spec.clone(),
            stabiliser: None,
        }
    }
}

/// The points of a case file's text (a spec or a sweep), on `quick` axes where given.
fn expand(case: &'static str, text: &str, quick: Option<&str>, variant: Variant) -> Result<Vec<Point>, String> {
    let mut value: Value = serde_json::from_str(text).map_err(|e| format!("{case}: {e}"))?;
    if value.get("axes").is_none() {
        value = json!({"base": value, "axes": {}});
    }
    if let Some(axes) = quick {
        value["axes"] = serde_json::from_str(axes).map_err(|e| format!("{case}: {e}"))?;
    }
    Ok(sweep::expand(value)
        .map_err(|e| format!("{case}: {e}"))?
        .into_iter()
        .map(|p| {
            let label = p.values.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
            Point { case, label, variant, values: p.values, spec: p.spec, stabiliser: None }
        })
        .collect())
}

/// Whether `only` names the claim's figure: `3`, `4` or `5` name `Figs 3–5`.
fn selected(claim: &Claim, only: &[String]) -> bool {
    let numbers = claim.figure.trim_start_matches("Figs ").trim_start_matches("Fig ");
    let named = |f: &String| match numbers.split_once('–') {
        Some((a, b)) => {
            matches!((a.parse::<u32>(), b.parse::<u32>(), f.parse::<u32>()), (Ok(a), Ok(b), Ok(n)) if (a..=b).contains(&n))
        }
        None => numbers == f,
    };
    only.is_empty() || only.iter().any(named)
}

/// Runs one point to its end (or its stop), without progress output.
pub fn run(point: Point) -> Outcome {
    let run = run::unattended(&point.spec).map_err(|e| e.to_string());
    let stabiliser = point.stabiliser.map(|s| match s {
        Stabiliser::NotNeeded => Recommended::NotNeeded,
        Stabiliser::Unavailable(why) => Recommended::Unavailable(why),
        Stabiliser::Applied(_, what) => Recommended::Applied(what),
    });
    Outcome {
        case: point.case,
        variant: point.variant,
        values: point.values,
        facts: run.as_ref().map(Facts::of).map_err(Clone::clone),
        wall_time_s: run.as_ref().map_or(0.0, |r| r.wall_time_s),
        stabiliser,
        report: run.ok(),
    }
}

/// The rows of the claims of `only` (every claim when empty), judged on `outcomes`.
pub fn judge(outcomes: &[Outcome], only: &[String]) -> Vec<Row> {
    CLAIMS.iter().filter(|c| selected(c, only)).map(|c| c.row(outcomes)).collect()
}

/// Picks a column of a row.
pub type Pick = fn(&Row) -> &Verdict;

/// The columns of a row by name, for a summary.
pub const COLUMNS: [(&str, Pick); 4] = [
    ("as_shown", |r| &r.as_shown),
    ("as_physics", |r| &r.as_physics),
    ("stabilised", |r| &r.stabilised),
    ("twin", |r| &r.twin),
];

impl Outcome {
    /// The name of its report's file: `CASE[.stabilised|.twin][.LABEL].json`, the label's
    /// `path=value` pairs with `/` and spaces made safe.
    pub fn file_name(&self) -> Option<String> {
        self.report.as_ref()?;
        let variant = match self.variant {
            Variant::AsMade => "",
            Variant::Stabilised => ".stabilised",
            Variant::Twin => ".twin",
        };
        let label: String = self
            .values
            .iter()
            .map(|(k, v)| format!(".{k}={v}"))
            .collect::<String>()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || "._=-".contains(c) { c } else { '_' })
            .collect();
        Some(format!("{}{variant}{label}.json", self.case))
    }
}

/// The cases `--full` leaves reduced among the claims of `only`: per case its number of
/// full-size points and their pre-flight cost estimate (s).
pub fn reduced_only_cost(only: &[String]) -> Vec<(&'static str, usize, f64)> {
    let wanted = wanted(only);
    CASES
        .iter()
        .filter(|case| !case.full_size && wanted.iter().any(|c| c.cases.contains(&case.name)))
        .filter_map(|case| {
            let file = catalogue::file(case.name)?;
            let points = expand(case.name, file.full, None, Variant::AsMade).ok()?;
            let seconds =
                points.iter().filter_map(|p| run::check(&p.spec).ok()).map(|v| v.cost.estimated_seconds).sum();
            Some((case.name, points.len(), seconds))
        })
        .collect()
}

/// The outcomes of the cases, by case name.
struct Runs<'a>(BTreeMap<&'static str, Vec<&'a Outcome>>);

impl<'a> Runs<'a> {
    /// The outcomes of `variant`; for the stabilised variant, the as-made outcomes that
    /// needed no stabiliser stand in for their own stabilised runs.
    fn of_variant(outcomes: &'a [Outcome], variant: Variant) -> Runs<'a> {
        let mut runs = Runs(BTreeMap::new());
        let stands_in = |o: &Outcome| {
            variant == Variant::Stabilised
                && o.variant == Variant::AsMade
                && o.stabiliser == Some(Recommended::NotNeeded)
        };
        for o in outcomes.iter().filter(|o| o.variant == variant || stands_in(o)) {
            runs.0.entry(o.case).or_default().push(o);
        }
        runs
    }

    fn of(&self, case: &str) -> &[&'a Outcome] {
        self.0.get(case).map_or(&[], Vec::as_slice)
    }
}

impl Claim {
    /// The claim's row, judged on `outcomes`.
    fn row(&self, outcomes: &[Outcome]) -> Row {
        let mine = |o: &&Outcome| self.cases.contains(&o.case);
        let as_made = Runs::of_variant(outcomes, Variant::AsMade);
        let wall_time_s = outcomes.iter().filter(mine).map(|o| o.wall_time_s).sum();
        Row {
            figure: self.figure,
            claim: self.claim,
            as_shown: self.shown.verdict(&as_made),
            as_physics: self.physics.verdict(&as_made),
            stabilised: self.stabilised(outcomes),
            twin: self.twin_verdict(outcomes),
            cases: self.cases.to_vec(),
            wall_time_s,
        }
    }

    /// The physics judge on the stabilised runs, where the analysis recommends a stabiliser
    /// for some point and every point has one or needs none.
    fn stabilised(&self, outcomes: &[Outcome]) -> Verdict {
        let Column::Judged { criterion, .. } = &self.physics else { return not_applicable("no run") };
        let recommended: Vec<&Recommended> = outcomes
            .iter()
            .filter(|o| o.variant == Variant::AsMade && self.cases.contains(&o.case))
            .filter_map(|o| o.stabiliser.as_ref())
            .collect();
        if recommended.is_empty() {
            return not_applicable("no run");
        }
        if let Some(why) = recommended.iter().find_map(|r| match r {
            Recommended::Unavailable(why) => Some(why),
            _ => None,
        }) {
            return not_applicable(&format!("no stabiliser applies: {why}"));
        }
        let applied: Vec<&String> = recommended
            .iter()
            .filter_map(|r| match r {
                Recommended::Applied(what) => Some(what),
                _ => None,
            })
            .collect();
        let Some(first) = applied.first() else {
            return not_applicable(
                "not needed: the stability analysis predicts every run of the claim whole to its end; as_physics is its verdict",
            );
        };
        let mut v = self.physics.verdict(&Runs::of_variant(outcomes, Variant::Stabilised));
        v.criterion = format!("{criterion}, on {} of {} runs with {first}", applied.len(), recommended.len());
        v
    }

    /// The physics judge on the claim's twin cases.
    fn twin_verdict(&self, outcomes: &[Outcome]) -> Verdict {
        match (&self.twin, &self.physics) {
            (Twin::Case(why), Column::Judged { criterion, .. }) => {
                let mut v = self.physics.verdict(&Runs::of_variant(outcomes, Variant::Twin));
                v.criterion = format!("{criterion}, on the twin: {why}");
                v
            }
            (Twin::None(why), _) | (Twin::Case(why), Column::NotApplicable(_)) => not_applicable(why),
        }
    }
}

/// A verdict that does not apply, and why.
fn not_applicable(why: &str) -> Verdict {
    Verdict { holds: None, criterion: why.to_string(), measured: String::new() }
}

/// How a column of a claim is judged.
enum Column {
    /// By a judge of the runs, with its criterion (the tolerance and why).
    Judged { criterion: &'static str, judge: fn(&Runs) -> (String, bool) },
    /// Not at all, and why.
    NotApplicable(&'static str),
}

impl Column {
    fn verdict(&self, runs: &Runs) -> Verdict {
        match self {
            Column::Judged { criterion, judge } => {
                let (measured, holds) = judge(runs);
                Verdict { holds: Some(holds), criterion: criterion.to_string(), measured }
            }
            Column::NotApplicable(why) => not_applicable(why),
        }
    }
}

/// A claim's twin.
enum Twin {
    /// `cases/paper/twins/` holds a twin of each of the claim's cases: what it changes and why.
    Case(&'static str),
    /// No twin, and why.
    None(&'static str),
}

/// A figure's claim and how each column judges it.
struct Claim {
    figure: &'static str,
    claim: &'static str,
    cases: &'static [&'static str],
    shown: Column,
    physics: Column,
    twin: Twin,
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_expands_to_valid_specs_at_every_size_and_every_twin_too() {
        for size in [Size::Quick, Size::Reduced, Size::Full] {
            let points = as_made(size, &[]).expect("the cases expand");
            for case in CASES.iter().filter(|c| size != Size::Full || c.full_size) {
                assert!(points.iter().any(|p| p.case == case.name), "{} has no point ({size:?})", case.name);
            }
        }
        for (case, text) in TWINS {
            assert!(CASES.iter().any(|c| c.name == *case), "twin of an unknown case {case}");
            assert!(!expand(case, text, None, Variant::Twin).expect("the twin expands").is_empty());
        }
    }

    #[test]
    fn only_selects_figures_by_number() {
        let count = |f: &str| CLAIMS.iter().filter(|c| selected(c, &[f.to_string()])).count();
        assert_eq!(count("24"), 2, "two rows for Fig 24");
        assert_eq!(count("11"), 1);
        assert_eq!(count("99"), 0);
        assert_eq!(count("4"), 1, "Figs 3–5");
    }

    /// An outcome of `case` at `axes` whose run measured `facts`.
    pub(super) fn outcome(case: &'static str, axes: &[(&str, f64)], facts: Facts) -> Outcome {
        Outcome {
            case,
            variant: Variant::AsMade,
            values: axes.iter().map(|(k, v)| (k.to_string(), json!(v))).collect(),
            facts: Ok(facts),
            wall_time_s: 1.0,
            stabiliser: Some(Recommended::NotNeeded),
            report: None,
        }
    }

    #[test]
    fn the_stabilised_column_says_why_it_does_not_apply_or_judges_the_stabilised_runs() {
        let fig26 = CLAIMS.iter().find(|c| c.figure == "Fig 26").unwrap();
        let broke = Facts { unstable_at: Some(0.05), stop: Some("unstable".into()), ..Facts::default() };
        let mut as_made = outcome("fig26_unstable_plug", &[], broke.clone());
        let stable = fig26.stabilised(std::slice::from_ref(&as_made));
        assert_eq!(stable.holds, None);
        assert!(stable.criterion.starts_with("not needed"), "{}", stable.criterion);
        as_made.stabiliser = Some(Recommended::Unavailable("an Elastic mode".into()));
        let none = fig26.stabilised(std::slice::from_ref(&as_made));
        assert!(none.holds.is_none() && none.criterion.contains("an Elastic mode"), "{none:?}");
        // With a stabiliser applied, the physics judge reads the stabilised run: one that
        // completed whole fails the claim of a break-up.
        as_made.stabiliser = Some(Recommended::Applied("δ = 0.06".into()));
        let mut stabilised = outcome("fig26_unstable_plug", &[], Facts { completed: true, ..Facts::default() });
        stabilised.variant = Variant::Stabilised;
        let judged = fig26.stabilised(&[as_made, stabilised]);
        assert_eq!(judged.holds, Some(false), "{judged:?}");
        assert!(judged.criterion.contains("δ = 0.06"), "{}", judged.criterion);
    }
}
