//! Every number a README of `cases/` states about a case file is the file's: a table row that
//! names `NAME.json` in its first cell and says `ε_CS = 1e-14 J` (or μ, c, ω, γ0, γ̇, dL, α)
//! must find that value among the file's normalised specs (a sweep's every point, defaults
//! filled in).

use std::path::Path;

use serde_json::Value;

/// The symbols a README writes and the spec path each means.
const SYMBOLS: &[(&str, &str)] = &[
    ("ε_CS", "fluid.eps_cs"),
    ("μ", "fluid.viscosity.mu"),
    ("c", "fluid.c"),
    ("ω", "drive.angular_frequency"),
    ("γ0", "drive.strain_amplitude"),
    ("γ̇", "drive.shear_rate"),
    ("dL", "lattice.dl"),
    ("α", "fluid.viscosity.alpha"),
];

/// The units a README writes a number in, and their factor to SI.
const PREFIXES: &[(&str, f64)] = &[("%", 0.01), ("mm", 1e-3), ("cm", 1e-2), ("mPa", 1e-3)];

/// Values are written to three or four digits: 1e-9 relative is a number written exactly.
const SAME: f64 = 1e-9;

/// The first number after `symbol = ` in `text` (the later ones may be alternatives the text
/// discusses, as `μ = 0 pairs the fluid`), where the symbol stands alone.
fn stated(text: &str, symbol: &str) -> Option<f64> {
    let pattern = format!("{symbol} = ");
    let mut from = 0;
    while let Some(at) = text[from..].find(&pattern) {
        let start = from + at;
        from = start + pattern.len();
        let alone = text[..start].chars().next_back().is_none_or(|ch| !ch.is_alphanumeric() && ch != '_' && ch != '/');
        let number: String =
            text[from..].chars().take_while(|ch| ch.is_ascii_digit() || ".e-+".contains(*ch)).collect();
        let number = number.trim_end_matches(['.', '-']);
        if let (true, Ok(v)) = (alone, number.parse::<f64>()) {
            let unit = text[from + number.len()..].trim_start();
            let scale = PREFIXES.iter().find(|(p, _)| unit.starts_with(p)).map_or(1.0, |(_, s)| *s);
            return Some(v * scale);
        }
    }
    None
}

/// Every value the spec path takes in the file's normalised specs.
fn values(file: &Path, path: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let mut value: Value = serde_json::from_str(&text).unwrap();
    if value.get("axes").is_none() {
        value = serde_json::json!({"base": value, "axes": {}});
    }
    let points = rheolab::sweep::expand(value).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    points
        .iter()
        .filter_map(|p| {
            let spec = p.spec.to_value();
            path.split('.').try_fold(&spec, |v, key| v.get(key)).and_then(Value::as_f64)
        })
        .collect()
}

fn check(readme: &Path) -> Vec<String> {
    let dir = readme.parent().unwrap();
    let text = std::fs::read_to_string(readme).unwrap();
    let mut wrong = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").collect();
        let said = cells[1..].join(" | ");
        for name in cells[0].split(", ").filter_map(|c| c.trim().trim_matches('`').strip_suffix(".json")) {
            let file = dir.join(format!("{name}.json"));
            if !file.exists() {
                wrong.push(format!("{}: names {name}.json, which is not there", readme.display()));
                continue;
            }
            for (symbol, path) in SYMBOLS {
                let Some(v) = stated(&said, symbol) else { continue };
                let has = values(&file, path);
                if !has.is_empty() && !has.iter().any(|h| (h - v).abs() <= SAME * v.abs().max(f64::MIN_POSITIVE)) {
                    wrong.push(format!(
                        "{}: {name}.json: the README says {symbol} = {v}, the file has {has:?}",
                        readme.display()
                    ));
                }
            }
        }
    }
    wrong
}

#[test]
fn every_number_a_cases_readme_states_about_a_file_is_the_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let wrong: Vec<String> = ["README.md", "paper/README.md"].iter().flat_map(|r| check(&root.join(r))).collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn the_check_finds_a_stated_number_the_file_does_not_have() {
    assert_eq!(stated("with ε_CS = 1e-14 J anchored", "ε_CS"), Some(1e-14));
    assert_eq!(stated("damped by μ = 3e-3 Pa s (μ = 0 pairs)", "μ"), Some(3e-3));
    assert_eq!(stated("the ratio σ/c = 3", "c"), None, "c inside σ/c is not the sound speed");
    assert_eq!(stated("γ0 = 5 %, dL = 2.5 cm", "γ0"), Some(0.05));
    assert_eq!(stated("γ0 = 5 %, dL = 2.5 cm", "dL"), Some(0.025));
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/plug_pipe.json"), dir.path().join("p.json"))
        .unwrap();
    let readme = dir.path().join("README.md");
    std::fs::write(&readme, "| file | what |\n|---|---|\n| `p.json` | a pipe with ε_CS = 1e-13 J |\n").unwrap();
    assert_eq!(check(&readme).len(), 1, "{:?}", check(&readme));
}
