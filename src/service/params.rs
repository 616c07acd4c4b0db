//! The numeric parameters of a run, by dotted path: every number of its normalised spec
//! (`fluid.viscosity.mu`, `drive.strain_amplitude`) and the dimensionless groups (`pi1`,
//! `ga`, `pi2`, `mu`). They are stored beside the run so `GET /runs` filters on ranges of
//! them, and `min.PATH` / `max.PATH` query keys name such ranges.

use std::collections::HashMap;

use serde_json::Value;

use super::problem::Problem;
use super::store::Range;
use crate::scene::run;
use crate::spec::Spec;

/// The parameters of a spec: (dotted path, value in the unit of that field).
pub fn of(spec: &Spec) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    flatten(&spec.to_value(), &mut String::new(), &mut out);
    let groups = run::groups(spec);
    out.push(("mu".into(), groups.mu));
    for (name, value) in [("pi1", groups.pi1), ("ga", groups.ga), ("pi2", groups.pi2)] {
        if let Some(v) = value.filter(|v| v.is_finite()) {
            out.push((name.into(), v));
        }
    }
    out
}

fn flatten(v: &Value, path: &mut String, out: &mut Vec<(String, f64)>) {
    match v {
        Value::Object(map) => {
            for (key, child) in map {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(key);
                flatten(child, path, out);
                path.truncate(len);
            }
        }
        Value::Number(n) => out.extend(n.as_f64().filter(|x| x.is_finite()).map(|x| (path.clone(), x))),
        _ => {}
    }
}

/// The most parameter ranges one run list may filter on: each is a sub-select, and a
/// database's expression tree has bounds (999 ranges answered 500 before this limit).
pub const MAX_RANGES: usize = 32;

/// The ranges named by `min.PATH=x` and `max.PATH=y` query keys, sorted by path; more than
/// [`MAX_RANGES`] paths is a 400 naming the limit.
pub fn ranges(query: &HashMap<String, String>) -> Result<Vec<Range>, Problem> {
    let mut out: Vec<Range> = Vec::new();
    for (key, text) in query {
        let Some((end, path)) = key.split_once('.').filter(|(end, _)| *end == "min" || *end == "max") else {
            continue;
        };
        let value: f64 = text
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| Problem::bad_query(key, text, "a finite number"))?;
        let at = match out.iter().position(|r| r.path == path) {
            Some(k) => k,
            None => {
                out.push(Range { path: path.into(), min: None, max: None });
                out.len() - 1
            }
        };
        if end == "min" {
            out[at].min = Some(value);
        } else {
            out[at].max = Some(value);
        }
    }
    if out.len() > MAX_RANGES {
        return Err(Problem::bad_query(
            "min.PATH / max.PATH",
            &format!("{} parameter ranges", out.len()),
            &format!("at most {MAX_RANGES} parameter ranges in one query"),
        ));
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_pair_min_and_max_of_a_path_and_refuse_non_numbers() {
        let q: HashMap<String, String> =
            [("min.fluid.viscosity.mu", "1e-3"), ("max.fluid.viscosity.mu", "0.1"), ("scene", "pipe")]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
        let r = ranges(&q).unwrap();
        assert_eq!(r, vec![Range { path: "fluid.viscosity.mu".into(), min: Some(1e-3), max: Some(0.1) }]);
        let bad: HashMap<String, String> = [("max.pi1".to_string(), "lots".to_string())].into_iter().collect();
        let p = ranges(&bad).unwrap_err();
        assert_eq!(p.0.field.as_deref(), Some("max.pi1"));
        let many =
            |n: usize| -> HashMap<String, String> { (0..n).map(|k| (format!("min.p{k}"), "1".into())).collect() };
        assert_eq!(ranges(&many(MAX_RANGES)).unwrap().len(), MAX_RANGES);
        let p = ranges(&many(MAX_RANGES + 1)).unwrap_err();
        assert_eq!(p.0.status, 400);
        assert!(p.0.detail.contains(&MAX_RANGES.to_string()), "{}", p.0.detail);
    }
}
