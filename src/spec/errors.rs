//! Spec errors: each names the dotted field, the value given and what is allowed; a
//! [`Checker`] collects them while a spec is validated, so that one answer lists them all.

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;

/// A spec error: which field, what it was, what is allowed.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct SpecError {
    /// Dotted path of the field, e.g. `fluid.viscosity.mu` (array items as `geometry.box[0]`).
    pub field: String,
    /// The value given, as JSON text.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.allowed)
    }
}

/// All the errors found in a spec.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecErrors(pub Vec<SpecError>);

impl std::fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecErrors {}

/// The least magnitude of a non-zero number in a spec: the least normal f64, 2.2e-308.
pub const MIN_NORMAL: f64 = f64::MIN_POSITIVE;

/// A number as an error shows it: as Rust prints it, but in exponent form where that would
/// run to many digits (5e-324, not 324 characters of zeros).
fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Collects errors while a spec is checked.
#[derive(Default)]
pub struct Checker(pub Vec<SpecError>);

impl Checker {
    /// Records that `field` = `value` is not allowed.
    pub fn fail(&mut self, field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) {
        self.0.push(SpecError { field: field.into(), value: value.to_string(), allowed: allowed.into() });
    }

    /// Requires `lo < v` (or `lo ≤ v` with `inclusive`) and v ≤ `hi`, finite and not
    /// subnormal (see [`MIN_NORMAL`]); returns `v`.
    pub fn range(&mut self, field: &str, v: f64, lo: f64, inclusive: bool, hi: f64) -> f64 {
        let above = if inclusive { v >= lo } else { v > lo };
        if !v.is_finite() || !above || v > hi {
            let lower = if inclusive { "≥" } else { ">" };
            let upper = if hi.is_finite() { format!(" and ≤ {hi:e}") } else { String::new() };
            self.fail(field, shown(v), format!("must be a finite number {lower} {lo:e}{upper}"));
        } else if v != 0.0 && v.abs() < MIN_NORMAL {
            self.fail(
                field,
                shown(v),
                format!("is subnormal: must be 0 or ≥ {MIN_NORMAL:e} in magnitude (a subnormal number carries fewer than 16 digits, and its products in the physics underflow to 0)"),
            );
        }
        v
    }

    /// Requires `v` to be 0 or at least `least` (> 0), with `why` the physics of that bound;
    /// for a field that [`Checker::range`] has checked already (a subnormal `v` it refused
    /// is not refused twice).
    pub fn zero_or_at_least(&mut self, field: &str, v: f64, least: f64, why: &str) {
        if v != 0.0 && v < least && v.abs() >= MIN_NORMAL {
            self.fail(field, shown(v), format!("must be 0 or ≥ {least:e}: {why}"));
        }
    }

    /// Requires a finite `v` > 0; returns it.
    pub fn positive(&mut self, field: &str, v: f64) -> f64 {
        self.range(field, v, 0.0, false, f64::INFINITY)
    }

    /// The value named `given` among `names` for `field`, or `default` when none is given or
    /// (after recording it) when the name is none of them.
    pub fn choice<T: Copy>(&mut self, field: &str, given: Option<&str>, default: T, names: &[(&str, T)]) -> T {
        let Some(given) = given else { return default };
        match names.iter().find(|(name, _)| *name == given) {
            Some(&(_, value)) => value,
            None => {
                let names: Vec<String> = names.iter().map(|(name, _)| format!("{name:?}")).collect();
                self.fail(field, format!("{given:?}"), format!("one of {}", names.join(", ")));
                default
            }
        }
    }

    /// Requires a length (m) the kernel fits into: at least the lattice constant `dl` and
    /// `supports` kernel supports `h` (m).
    pub fn thick(&mut self, field: &str, v: f64, supports: f64, dl: f64, h: f64) {
        let before = self.0.len();
        self.positive(field, v);
        if self.0.len() > before {
            return;
        }
        if v < dl {
            self.fail(field, v, format!("is smaller than lattice.dl = {dl:e}; must be ≥ {:e}", supports * h));
        } else if v < supports * h {
            self.fail(
                field,
                v,
                format!("must be ≥ {supports} kernel supports ({:e} m, lattice.h = {h:e})", supports * h),
            );
        }
    }

    /// Deserialises `value`, the part of a spec at `prefix` (e.g. `geometry`); an error
    /// names the dotted field inside it and the value given there.
    pub fn part<T: DeserializeOwned>(&mut self, prefix: &str, value: &Value) -> Option<T> {
        match serde_path_to_error::deserialize::<_, T>(value) {
            Ok(t) => Some(t),
            Err(e) => {
                self.0.push(deserialisation_error(prefix, value, &e));
                None
            }
        }
    }
}

/// The error of deserialising `value` (the part of a spec at `prefix`, "" for the whole
/// spec): the dotted path of the field that failed, the value given there (or `(absent)`)
/// and serde's reason.
fn deserialisation_error(prefix: &str, value: &Value, e: &serde_path_to_error::Error<serde_json::Error>) -> SpecError {
    use serde_path_to_error::Segment;
    let mut field = prefix.to_string();
    let mut at = Some(value);
    for segment in e.path().iter() {
        match segment {
            Segment::Map { key } => {
                if !field.is_empty() {
                    field.push('.');
                }
                field.push_str(key);
                at = at.and_then(|v| v.get(key));
            }
            Segment::Seq { index } => {
                field.push_str(&format!("[{index}]"));
                at = at.and_then(|v| v.get(index));
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    let reason = e.inner().to_string();
    // serde_json appends the position in the text, which means nothing for a value.
    let reason = match reason.find(" at line ") {
        Some(k) => reason[..k].to_string(),
        None => reason,
    };
    let shown = match at {
        Some(v) => v.to_string(),
        None => "(absent)".into(),
    };
    SpecError { field: if field.is_empty() { "(spec)".into() } else { field }, value: shown, allowed: reason }
}
