//! The paper's cases as the dashboard shows them: each file of `cases/paper/` (full size) with
//! its reduced copy, the rows of [`docs/paper.md`](../../docs/paper.md) that name it, and the
//! canonical hashes of every spec it expands to (full, reduced and `--quick`), so that a run
//! of any of them is recognised as that case wherever it was submitted from.

use std::sync::OnceLock;

use serde::Serialize;
use serde_json::{json, Value};

use crate::sweep;

/// A file of `cases/paper/`: its name without `.json`, the full-size text and the reduced one.
pub struct File {
    pub name: &'static str,
    pub full: &'static str,
    pub reduced: &'static str,
}

macro_rules! files {
    ($($name:literal),* $(,)?) => {
        const FILES: &[File] = &[$(File {
            name: $name,
            full: include_str!(concat!("../../cases/paper/", $name, ".json")),
            reduced: include_str!(concat!("../../cases/paper/reduced/", $name, ".json")),
        }),*];
    };
}

files!(
    "fig11_elastic",
    "fig12_13_soft_threshold",
    "fig16_viscous",
    "fig19_viscoelastic",
    "fig23_newtonian_pipe",
    "fig24_plug_pipe_caption",
    "fig24_plug_pipe_text",
    "fig25_plug_without_elasticity",
    "fig26_unstable_plug",
    "fig27_pi1_map_without_elasticity",
    "fig28_pi1_map_elastic",
    "fig29_yield_stress_against_pi1",
    "fig31_32_soft_ratio",
    "fig33_36_elastic_factor",
    "fig37_cylinder",
);

/// The page the rows come from, as the repository holds it.
const DOC: &str = include_str!("../../docs/paper.md");
/// Its path in the repository.
pub const DOC_PATH: &str = "docs/paper.md";

/// The file `name` (without `.json`).
pub fn file(name: &str) -> Option<&'static File> {
    FILES.iter().find(|f| f.name == name)
}

/// A row of a figure table of `docs/paper.md`.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct DocRow {
    /// The section the row stands in, as headed (`§5.2: pipe flow (Figures 20–29)`).
    pub section: String,
    /// Its first cell: the figure or figures (`Fig 23`, `Figs 27–28`).
    pub figure: String,
    /// An anchor made of the figure (`fig-23`, `figs-27-28`), unique on the page.
    pub anchor: String,
    /// The table's column headings.
    pub columns: Vec<String>,
    /// The row's cells, as written (Markdown).
    pub cells: Vec<String>,
    /// The case files the row names, without `.json`.
    pub cases: Vec<String>,
}

/// A case file with what the dashboard needs of it.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct PaperCase {
    /// The file's name without `.json`, in `cases/paper/` (its reduced copy in `cases/paper/reduced/`).
    pub name: String,
    /// `spec` or `sweep`.
    pub kind: String,
    /// The anchors of the rows of `docs/paper.md` that name it.
    pub rows: Vec<String>,
    /// The full-size file.
    pub full: Value,
    /// The reduced file (`rheolab paper` runs it).
    pub reduced: Value,
    /// Canonical hashes of every spec the full, reduced and quick files expand to.
    pub spec_hashes: Vec<String>,
}

/// The paper's cases and the rows of `docs/paper.md`.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Catalogue {
    /// Where the rows come from (`docs/paper.md`).
    pub doc: &'static str,
    pub rows: Vec<DocRow>,
    pub cases: Vec<PaperCase>,
}

/// The catalogue, built once.
pub fn catalogue() -> &'static Catalogue {
    static CATALOGUE: OnceLock<Catalogue> = OnceLock::new();
    CATALOGUE.get_or_init(|| {
        let rows = doc_rows(DOC);
        let quick = super::as_made(super::Size::Quick, &[]).unwrap_or_default();
        let cases = FILES
            .iter()
            .map(|f| {
                let full: Value = serde_json::from_str(f.full).expect("a case file of cases/paper is JSON");
                let reduced: Value = serde_json::from_str(f.reduced).expect("a reduced case file is JSON");
                let mut spec_hashes: Vec<String> = [&full, &reduced]
                    .into_iter()
                    .flat_map(|v| hashes(v.clone()))
                    .chain(quick.iter().filter(|p| p.case == f.name).map(|p| p.spec.canonical_hash()))
                    .collect();
                spec_hashes.sort();
                spec_hashes.dedup();
                PaperCase {
                    name: f.name.into(),
                    kind: if full.get("axes").is_some() { "sweep" } else { "spec" }.into(),
                    rows: rows
                        .iter()
                        .filter(|r| r.cases.iter().any(|c| c == f.name))
                        .map(|r| r.anchor.clone())
                        .collect(),
                    full,
                    reduced,
                    spec_hashes,
                }
            })
            .collect();
        Catalogue { doc: DOC_PATH, rows, cases }
    })
}

/// The canonical hashes of the specs a case file (a spec or a sweep) expands to.
fn hashes(file: Value) -> Vec<String> {
    let sweep = if file.get("axes").is_some() { file } else { json!({"base": file, "axes": {}}) };
    sweep::expand(sweep).map(|points| points.iter().map(|p| p.spec.canonical_hash()).collect()).unwrap_or_default()
}

/// The rows of the figure tables of a Markdown page: a table row whose first cell starts with
/// `Fig` or `Table`, under the table's heading row and the section heading above it; the
/// table of a run's verdicts (a `holds` or an `as physics` column) is not a figure table.
fn doc_rows(doc: &str) -> Vec<DocRow> {
    let cells = |line: &str| -> Vec<String> {
        line.trim().trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect()
    };
    let (mut section, mut columns) = (String::new(), Vec::new());
    let mut rows: Vec<DocRow> = Vec::new();
    for line in doc.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            section = heading.trim().into();
        } else if line.starts_with('|') {
            let c = cells(line);
            let first = c.first().map(String::as_str).unwrap_or("");
            let verdicts = columns.iter().any(|h| h == "holds" || h == "as physics");
            if (first.starts_with("Fig") || first.starts_with("Table")) && !verdicts {
                let mut anchor = anchor_of(first);
                if rows.iter().any(|r| r.anchor == anchor) {
                    anchor = format!("{anchor}-{}", rows.iter().filter(|r| r.anchor.starts_with(&anchor)).count() + 1);
                }
                let cases = case_names(c.last().map(String::as_str).unwrap_or(""));
                rows.push(DocRow {
                    section: section.clone(),
                    figure: first.into(),
                    anchor,
                    columns: columns.clone(),
                    cells: c,
                    cases,
                });
            } else if !first.starts_with("---") {
                columns = c;
            }
        }
    }
    rows
}

/// `Figs 27–28` → `figs-27-28`.
fn anchor_of(figure: &str) -> String {
    let words: Vec<String> =
        figure.split(|ch: char| !ch.is_alphanumeric()).filter(|w| !w.is_empty()).map(str::to_lowercase).collect();
    words.join("-")
}

/// The names (without `.json`) of the case files a cell names in backticks.
fn case_names(cell: &str) -> Vec<String> {
    cell.split('`').skip(1).step_by(2).filter_map(|s| s.strip_suffix(".json")).map(str::to_string).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_file_has_a_row_of_docs_paper_md_and_every_named_file_exists() {
        let c = catalogue();
        assert_eq!(c.cases.len(), FILES.len());
        for case in &c.cases {
            assert!(!case.rows.is_empty(), "{} has no row in docs/paper.md", case.name);
            assert!(!case.spec_hashes.is_empty(), "{} expands to no spec", case.name);
        }
        for row in &c.rows {
            for name in &row.cases {
                assert!(file(name).is_some(), "docs/paper.md row {} names {name}.json, not in cases/paper", row.figure);
            }
        }
    }

    #[test]
    fn rows_carry_their_section_columns_and_a_unique_anchor() {
        let rows = doc_rows(DOC);
        let fig23 = rows.iter().find(|r| r.figure == "Fig 23").expect("a row for Fig 23");
        assert_eq!(fig23.anchor, "fig-23");
        assert!(fig23.section.contains("pipe"), "{}", fig23.section);
        assert_eq!(fig23.columns.len(), fig23.cells.len());
        assert_eq!(fig23.cases, ["fig23_newtonian_pipe"]);
        let mut anchors: Vec<&str> = rows.iter().map(|r| r.anchor.as_str()).collect();
        anchors.sort();
        let n = anchors.len();
        anchors.dedup();
        assert_eq!(anchors.len(), n, "anchors repeat");
        assert_eq!(anchor_of("Figs 27–28"), "figs-27-28");
    }

    #[test]
    fn a_reduced_quick_point_is_recognised_as_its_case() {
        let quick = super::super::as_made(super::super::Size::Quick, &["23".into()]).unwrap();
        let hash = quick[0].spec.canonical_hash();
        let case = catalogue().cases.iter().find(|c| c.spec_hashes.contains(&hash)).expect("the quick point's case");
        assert_eq!(case.name, "fig23_newtonian_pipe");
    }
}
