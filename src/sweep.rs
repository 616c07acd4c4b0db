//! Sweeps: a base spec and axes, expanded to the cartesian product of the axes' values.
//!
//! `{"base": SPEC, "axes": {"drive.strain_amplitude": [0.01, 0.1], "fluid.eps_cs":
//! {"log_from": 1e-16, "log_to": 1e-14, "points": 3}}}`; an axis is a list of values,
//! `{"log_from", "log_to", "points"}` (log-spaced) or `{"from", "to", "points"}` (linear).

use serde::Deserialize;
use serde_json::Value;

use crate::spec::{Spec, SpecError, SpecErrors};

/// The most points one sweep may expand to.
pub const MAX_POINTS: usize = 1000;

/// The most dot-separated segments an axis path may have. The deepest spec field is three
/// deep (`fluid.viscosity.mu`); the bound keeps a hostile path (13,000 segments in a 26 kB
/// body) from building a value nested so deep that cloning or dropping it overflows the stack.
pub const MAX_AXIS_DEPTH: usize = 8;

/// A sweep as submitted.
#[derive(Deserialize, utoipa::ToSchema)]
#[schema(as = SweepRequest)]
#[serde(deny_unknown_fields)]
pub struct RawSweep {
    /// The spec every point starts from.
    #[schema(value_type = Spec)]
    base: Value,
    /// Each axis by the dotted spec path it sets (e.g. `drive.strain_amplitude`), in the
    /// unit of that field.
    #[schema(value_type = std::collections::BTreeMap<String, Axis>)]
    axes: serde_json::Map<String, Value>,
    /// A name for the lists, up to [`MAX_NAME`] characters; optional.
    #[serde(default)]
    name: Option<String>,
    /// A free-text note, up to [`MAX_NOTE`] characters; optional.
    #[serde(default)]
    note: Option<String>,
    /// How far G′ may leave its plateau inside the linear-viscoelastic region (–, a fraction:
    /// 0.05 is 5 %), for the amplitude-sweep analysis (the linear limit); between 0 and 1
    /// exclusive; default 0.05. Stored with the sweep.
    #[serde(default)]
    lve_tolerance: Option<f64>,
}

/// The longest sweep name (characters).
pub const MAX_NAME: usize = 200;
/// The longest sweep note (characters).
pub const MAX_NOTE: usize = 10_000;

/// The values of an axis, in the unit of the field it sets.
#[derive(Deserialize, utoipa::ToSchema)]
#[schema(as = SweepAxis)]
#[serde(untagged, deny_unknown_fields)]
pub enum Axis {
    /// The values themselves.
    List(Vec<Value>),
    /// `points` values log-spaced from `log_from` to `log_to` (both > 0).
    Log { log_from: f64, log_to: f64, points: usize },
    /// `points` values evenly spaced from `from` to `to`.
    Linear { from: f64, to: f64, points: usize },
}

/// One point of a sweep: the values of the axes there, and its spec.
#[derive(Clone, Debug)]
pub struct Point {
    /// (axis path, value) in axis order.
    pub values: Vec<(String, Value)>,
    pub spec: Spec,
}

fn error(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> SpecErrors {
    SpecErrors(vec![SpecError { field: field.into(), value: value.to_string(), allowed: allowed.into() }])
}

/// The values of one axis.
fn values(name: &str, axis: Axis) -> Result<Vec<Value>, SpecErrors> {
    let field = format!("axes.{name}");
    let spaced = |from: f64, to: f64, points: usize, log: bool| -> Result<Vec<Value>, SpecErrors> {
        if points == 0 || points > MAX_POINTS {
            return Err(error(&format!("{field}.points"), points, format!("must be 1 to {MAX_POINTS}")));
        }
        if log && !(from > 0.0 && to > 0.0) {
            return Err(error(&format!("{field}.log_from"), from, "log axes need positive ends"));
        }
        Ok((0..points)
            .map(|k| {
                let s = if points == 1 { 0.0 } else { k as f64 / (points - 1) as f64 };
                let v = if log { (from.ln() + s * (to.ln() - from.ln())).exp() } else { from + s * (to - from) };
                Value::from(v)
            })
            .collect())
    };
    match axis {
        Axis::List(v) if v.is_empty() => Err(error(&field, "[]", "an axis needs at least one value")),
        Axis::List(v) => Ok(v),
        Axis::Log { log_from, log_to, points } => spaced(log_from, log_to, points, true),
        Axis::Linear { from, to, points } => spaced(from, to, points, false),
    }
}

/// Sets the dotted `path` of a JSON object to `value`, creating objects on the way.
fn set(target: &mut Value, path: &str, value: Value) -> Result<(), SpecErrors> {
    let mut node = target;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        if !node.is_object() {
            if node.is_null() {
                *node = Value::Object(Default::default());
            } else {
                return Err(error(&format!("axes.{path}"), node.to_string(), "the path must lead through objects"));
            }
        }
        let map = node.as_object_mut().expect("an object");
        if k + 1 == parts.len() {
            map.insert(part.to_string(), value);
            return Ok(());
        }
        node = map.entry(part.to_string()).or_insert(Value::Null);
    }
    Ok(())
}

/// Expands a sweep to its points, validating every spec.
pub fn expand(sweep: Value) -> Result<Vec<Point>, SpecErrors> {
    let raw: RawSweep = serde_json::from_value(sweep).map_err(|e| error("(sweep)", "(object)", e.to_string()))?;
    for (field, text, max) in [("name", &raw.name, MAX_NAME), ("note", &raw.note, MAX_NOTE)] {
        let length = text.as_deref().map_or(0, |t| t.chars().count());
        if length > max {
            return Err(error(field, format!("({length} characters)"), format!("at most {max} characters")));
        }
    }
    if let Some(t) = raw.lve_tolerance {
        if !(t > 0.0 && t < 1.0) {
            return Err(error("lve_tolerance", t, "a fraction between 0 and 1 exclusive (0.05 is 5 %)"));
        }
    }
    let mut axes = Vec::new();
    let mut total = 1usize;
    for (name, axis) in raw.axes {
        let depth = name.split('.').count();
        if depth > MAX_AXIS_DEPTH || name.split('.').any(str::is_empty) {
            let shown: String = name.chars().take(60).collect();
            return Err(error(
                "axes",
                format!("{shown}{}", if shown.len() < name.len() { "…" } else { "" }),
                format!("an axis path has 1 to {MAX_AXIS_DEPTH} non-empty dot-separated segments ({depth} given)"),
            ));
        }
        let shown = axis.to_string();
        let axis: Axis = serde_json::from_value(axis).map_err(|_| {
            error(&format!("axes.{name}"), shown, "a list of values, {log_from, log_to, points} or {from, to, points}")
        })?;
        let v = values(&name, axis)?;
        total = total.saturating_mul(v.len());
        axes.push((name, v));
    }
    if total > MAX_POINTS {
        return Err(error("axes", total, format!("a sweep may have at most {MAX_POINTS} points")));
    }
    let mut points = Vec::with_capacity(total);
    for index in 0..total {
        let mut spec = raw.base.clone();
        let mut chosen = Vec::new();
        let mut rest = index;
        // The last axis varies fastest.
        let mut picks = vec![0; axes.len()];
        for a in (0..axes.len()).rev() {
            picks[a] = rest % axes[a].1.len();
            rest /= axes[a].1.len();
        }
        for (a, (name, v)) in axes.iter().enumerate() {
            set(&mut spec, name, v[picks[a]].clone())?;
            chosen.push((name.clone(), v[picks[a]].clone()));
        }
        let spec = Spec::from_value(spec).map_err(|mut e| {
            for err in &mut e.0 {
                err.field = format!("point {index}: {}", err.field);
            }
            e
        })?;
        points.push(Point { values: chosen, spec });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn expands_the_cartesian_product_last_axis_fastest() {
        let base = json!({"scene": "channel", "geometry": {"gap": 5e-3, "length_x": 1e-3, "length_z": 1e-3}, "drive": {"body_force": 1e-3}});
        let sweep = json!({"base": base, "axes": {"fluid.c": [1.0, 2.0], "fluid.eps_cs": {"log_from": 1e-16, "log_to": 1e-14, "points": 3}}});
        let points = expand(sweep).unwrap();
        assert_eq!(points.len(), 6);
        assert_eq!(points[0].spec.fluid.c, 1.0);
        assert_eq!(points[3].spec.fluid.c, 2.0);
        // exp(ln a + s(ln b − ln a)) is within a few ulp of the decade.
        assert!((points[1].spec.fluid.eps_cs / 1e-15 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_bad_point_names_itself_and_the_field() {
        let base = json!({"scene": "channel", "geometry": {"gap": 5e-3, "length_x": 1e-3, "length_z": 1e-3}, "drive": {"body_force": 1e-3}});
        let e = expand(json!({"base": base, "axes": {"fluid.c": [1.0, -1.0]}})).unwrap_err();
        assert!(e.0[0].field.contains("point 1: fluid.c"), "{e}");
    }

    #[test]
    fn a_path_too_deep_is_refused_before_it_is_built() {
        let deep = vec!["a"; 13_000].join(".");
        let e = expand(json!({"base": {}, "axes": {deep: [1]}})).unwrap_err();
        assert_eq!(e.0[0].field, "axes", "{e}");
        assert!(e.0[0].allowed.contains("13000 given"), "{e}");
        let e = expand(json!({"base": {}, "axes": {"fluid..c": [1]}})).unwrap_err();
        assert!(e.0[0].allowed.contains("non-empty"), "{e}");
    }
}
