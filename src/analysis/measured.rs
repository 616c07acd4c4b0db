//! Measured oscillatory sweeps read from CSV text: rheolab's own rheometer table, a bare
//! `omega (rad/s),G' (Pa),G'' (Pa)` table, and the exports of TA TRIOS ("Angular frequency",
//! "Storage modulus", "Oscillation strain"…) and Anton Paar RheoCompass ("Angular Frequency",
//! "Storage Modulus", "Shear Strain"…).
//!
//! Columns are found by their header in any order, other columns ignored. A unit is read from
//! the header (`Storage modulus (Pa)`, `Storage Modulus [Pa]`) or from a row of units right
//! under it (TRIOS and RheoCompass put them there); lines before the header (an export's
//! preamble) are skipped. Fields are separated by tabs, semicolons or commas; with tabs or
//! semicolons a decimal comma (`1,5`) is read as a decimal point.

use std::fmt;

use super::fit::Point;

/// Most data rows a file may have.
pub const MAX_ROWS: usize = 10_000;

/// Most lines a file may have: the data rows, and room for an export's preamble, units row
/// and blank lines. Counted before anything is split, so that a file of many short lines
/// costs a scan, not a record each.
pub const MAX_LINES: usize = MAX_ROWS + 1_000;

/// One measured point of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
pub struct Measured {
    /// Angular frequency ω (rad/s); null in a file without a frequency column.
    pub omega: Option<f64>,
    /// Strain amplitude γ0 (–, a fraction: 1 % is 0.01); null in a file without a strain column.
    pub gamma0: Option<f64>,
    /// Storage modulus G′ (Pa).
    pub g_storage: f64,
    /// Loss modulus G″ (Pa).
    pub g_loss: f64,
}

/// The fit points of a measured sweep: its rows with a frequency.
pub fn fit_points(rows: &[Measured]) -> Vec<Point> {
    rows.iter().filter_map(|r| Some(Point { omega: r.omega?, g_storage: r.g_storage, g_loss: r.g_loss })).collect()
}

/// Why a file cannot be read: the line (1-based, of the file) and column at fault, where there
/// is one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvError {
    /// The file's line (1-based).
    pub line: Option<usize>,
    /// The column's header.
    pub column: Option<String>,
    /// What is wrong and what is allowed.
    pub detail: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.line, &self.column) {
            (Some(l), Some(c)) => write!(f, "row {l}, column {c:?}: {}", self.detail),
            (Some(l), None) => write!(f, "row {l}: {}", self.detail),
            (None, Some(c)) => write!(f, "column {c:?}: {}", self.detail),
            (None, None) => f.write_str(&self.detail),
        }
    }
}

impl std::error::Error for CsvError {}

/// The quantities read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Quantity {
    Frequency,
    Strain,
    Storage,
    Loss,
}

/// A column's quantity from its name (lower case, units removed), or `None` for a column
/// that is ignored. `angular` says whether a frequency name means ω rather than f.
fn quantity(name: &str) -> Option<(Quantity, bool)> {
    let name = name.replace(['′', '’'], "'").replace(['″', '"'], "''");
    Some(match name.as_str() {
        "omega" | "ω" | "angular frequency" | "ang. frequency" => (Quantity::Frequency, true),
        "frequency" | "freq" | "f" => (Quantity::Frequency, false),
        "gamma0" | "γ0" | "strain" | "oscillation strain" | "shear strain" | "strain amplitude" => {
            (Quantity::Strain, false)
        }
        "g'" | "storage modulus" => (Quantity::Storage, false),
        "g''" | "loss modulus" => (Quantity::Loss, false),
        _ => return None,
    })
}

/// A header cell split into its name and unit: `Storage modulus (Pa)` → (`storage modulus`,
/// `pa`).
fn name_and_unit(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim().to_lowercase();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let Some(body) = cell.strip_suffix(close) {
            if let Some(at) = body.rfind(open) {
                return (body[..at].trim().to_string(), Some(body[at + 1..].trim().to_string()));
            }
        }
    }
    (cell, None)
}

/// A unit cell of a units row: `[Pa]` or `Pa` → `pa`.
fn bare_unit(cell: &str) -> String {
    cell.trim().trim_start_matches(['(', '[']).trim_end_matches([')', ']']).trim().to_lowercase()
}

/// The factor to SI of a unit of a quantity, or what is allowed.
fn factor(q: Quantity, angular: bool, unit: Option<&str>) -> Result<f64, String> {
    let tau = std::f64::consts::TAU;
    let allowed = match q {
        Quantity::Frequency => "rad/s, or Hz (then ω = 2π f)",
        Quantity::Strain => "%, or - (a fraction)",
        Quantity::Storage | Quantity::Loss => "Pa, kPa or MPa",
    };
    let f = match (q, unit) {
        (Quantity::Frequency, Some("rad/s" | "rad s-1" | "1/s" | "s-1")) => Some(1.0),
        (Quantity::Frequency, Some("hz")) => Some(tau),
        (Quantity::Frequency, None | Some("")) if angular => Some(1.0),
        (Quantity::Strain, Some("%")) => Some(0.01),
        (Quantity::Strain, Some("-" | "–" | "1")) => Some(1.0),
        (Quantity::Storage | Quantity::Loss, Some("pa")) => Some(1.0),
        (Quantity::Storage | Quantity::Loss, Some("kpa")) => Some(1e3),
        (Quantity::Storage | Quantity::Loss, Some("mpa")) => Some(1e6),
        _ => None,
    };
    f.ok_or_else(|| format!("the unit {:?} is not known here; allowed: {allowed}", unit.unwrap_or("(none)")))
}

/// A column found: where, which quantity, its header, and (once the unit is known) its factor.
struct Column {
    index: usize,
    quantity: Quantity,
    angular: bool,
    header: String,
    unit: Option<String>,
}

/// The columns a header row gives, if it names G′, G″ and a frequency or a strain (the first
/// column of each quantity is taken).
fn header_columns(cells: &[String]) -> Option<Vec<Column>> {
    let mut columns: Vec<Column> = Vec::new();
    for (index, cell) in cells.iter().enumerate() {
        let (name, unit) = name_and_unit(cell);
        if let Some((quantity, angular)) = quantity(&name) {
            if !columns.iter().any(|c| c.quantity == quantity) {
                columns.push(Column { index, quantity, angular, header: cell.trim().to_string(), unit });
            }
        }
    }
    let has = |q| columns.iter().any(|c: &Column| c.quantity == q);
    (has(Quantity::Storage) && has(Quantity::Loss) && (has(Quantity::Frequency) || has(Quantity::Strain)))
        .then_some(columns)
}

/// A number of a cell; with `decimal_comma`, `1,5` reads as 1.5.
fn number(cell: &str, decimal_comma: bool) -> Option<f64> {
    let cell = cell.trim();
    let text = if decimal_comma && !cell.contains('.') { cell.replace(',', ".") } else { cell.to_string() };
    text.parse().ok()
}

/// The records of `text` split on `delimiter`, each with its line (1-based).
fn records(text: &str, delimiter: u8) -> Vec<(usize, Vec<String>)> {
    let mut reader =
        csv::ReaderBuilder::new().delimiter(delimiter).has_headers(false).flexible(true).from_reader(text.as_bytes());
    reader
        .records()
        .filter_map(Result::ok)
        .map(|r| (r.position().map_or(0, |p| p.line() as usize), r.iter().map(str::to_string).collect()))
        .collect()
}

/// Reads a measured sweep (see the module's notes); every error names the row (the file's
/// line) and the column.
pub fn parse(text: &str) -> Result<Vec<Measured>, CsvError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some((at, _)) = text.match_indices('\n').nth(MAX_LINES) {
        let line = text[..at].bytes().filter(|b| *b == b'\n').count() + 1;
        return Err(CsvError { line: Some(line), column: None, detail: format!("at most {MAX_LINES} lines") });
    }
    let found = [b'\t', b';', b','].into_iter().find_map(|d| {
        let records = records(text, d);
        let at = records.iter().position(|(_, cells)| header_columns(cells).is_some())?;
        Some((d, records, at))
    });
    let Some((delimiter, records, at)) = found else {
        return Err(CsvError {
            line: None,
            column: None,
            detail: "no header row names G′ and G″ (\"G' (Pa)\", \"Storage modulus\") and a frequency or strain \
                     (\"omega (rad/s)\", \"Angular frequency\", \"Frequency (Hz)\", \"Oscillation strain (%)\"), \
                     separated by tabs, semicolons or commas"
                .into(),
        });
    };
    let mut columns = header_columns(&records[at].1).expect("found as a header");
    let decimal_comma = delimiter != b',';
    let mut body = &records[at + 1..];
    // A units row: no number in any of the columns read.
    if let Some((_, cells)) = body.first() {
        let cell = |c: &Column| cells.get(c.index).map_or("", String::as_str);
        if columns.iter().all(|c| number(cell(c), decimal_comma).is_none()) {
            for c in &mut columns {
                let unit = bare_unit(cell(c));
                if c.unit.is_none() && !unit.is_empty() {
                    c.unit = Some(unit);
                }
            }
            body = &body[1..];
        }
    }
    let header_line = records[at].0;
    let header_cells = records[at].1.len();
    let factors = columns
        .iter()
        .map(|c| {
            factor(c.quantity, c.angular, c.unit.as_deref()).map_err(|detail| CsvError {
                line: Some(header_line),
                column: Some(c.header.clone()),
                detail,
            })
        })
        .collect::<Result<Vec<f64>, _>>()?;
    let mut rows = Vec::new();
    for (line, cells) in body {
        if cells.iter().all(|c| c.trim().is_empty()) {
            continue;
        }
        if rows.len() == MAX_ROWS {
            return Err(CsvError { line: Some(*line), column: None, detail: format!("at most {MAX_ROWS} rows") });
        }
        // A cell past the header's last column belongs to no column: the row is not of this
        // table (a misplaced delimiter, a row of another table), not something to drop.
        if let Some(extra) = cells.iter().skip(header_cells).position(|c| !c.trim().is_empty()) {
            return Err(CsvError {
                line: Some(*line),
                column: None,
                detail: format!(
                    "{} cells where the header has {header_cells} columns (cell {} {:?} has no column)",
                    cells.len(),
                    header_cells + extra + 1,
                    cells[header_cells + extra]
                ),
            });
        }
        let mut row = Measured { omega: None, gamma0: None, g_storage: f64::NAN, g_loss: f64::NAN };
        for (c, f) in columns.iter().zip(&factors) {
            let cell = cells.get(c.index).map_or("", String::as_str);
            let bad = |detail: String| CsvError { line: Some(*line), column: Some(c.header.clone()), detail };
            let v = number(cell, decimal_comma).ok_or_else(|| bad(format!("{cell:?} is not a number")))? * f;
            let (ok, allowed) = match c.quantity {
                Quantity::Frequency => (v > 0.0 && v.is_finite(), "a finite number above 0"),
                Quantity::Strain => (v >= 0.0 && v.is_finite(), "a finite number ≥ 0"),
                // A passive material stores and dissipates: G′, G″ ≥ 0 (the second law), and the
                // fits and figures read them on log axes, where 0 has no place.
                Quantity::Storage | Quantity::Loss => (v > 0.0 && v.is_finite(), "a finite number above 0 Pa"),
            };
            if !ok {
                return Err(bad(format!("{cell} is out of range; allowed: {allowed}")));
            }
            match c.quantity {
                Quantity::Frequency => row.omega = Some(v),
                Quantity::Strain => row.gamma0 = Some(v),
                Quantity::Storage => row.g_storage = v,
                Quantity::Loss => row.g_loss = v,
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(CsvError { line: Some(header_line), column: None, detail: "no data row under the header".into() });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rheolab_s_own_table_and_a_bare_one() {
        let own = "run_id,gamma0 (-),omega (rad/s),G' (Pa),G'' (Pa),G' standard error (Pa),G'' standard error (Pa),\
                   tan_delta (-),delta (deg),|G*| (Pa),|eta*| (Pa s),I3/I1 (-),clean,corrected\n\
                   3,0.05,2,10.5,4.25,0.1,0.1,0.4,22,11,5.5,0.01,true,true\n";
        assert_eq!(
            parse(own).unwrap(),
            vec![Measured { omega: Some(2.0), gamma0: Some(0.05), g_storage: 10.5, g_loss: 4.25 }]
        );
        let bare = "G'' (Pa),omega (rad/s),G' (Pa)\n1,2,3\n";
        assert_eq!(
            parse(bare).unwrap(),
            vec![Measured { omega: Some(2.0), gamma0: None, g_storage: 3.0, g_loss: 1.0 }]
        );
    }

    #[test]
    fn a_trios_export_with_preamble_and_a_units_row_in_hz_and_percent() {
        let trios = "Filename\tgel_1\nInstrument name\t5333-0052\n[step]\nFrequency sweep - 1\n\
                     Frequency\tOscillation strain\tStorage modulus\tLoss modulus\tTemperature\n\
                     Hz\t%\tPa\tkPa\t°C\n\
                     0.5\t1.0\t120.5\t0.0305\t25.0\n";
        let rows = parse(trios).unwrap();
        // ω = 2π · 0.5 Hz exactly to round-off; strain 1 % = 0.01; 0.0305 kPa = 30.5 Pa.
        assert!((rows[0].omega.unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert!((rows[0].gamma0.unwrap() - 0.01).abs() < 1e-17 && rows[0].g_storage == 120.5);
        assert!((rows[0].g_loss - 30.5).abs() < 1e-12);
    }

    #[test]
    fn a_rheocompass_export_with_semicolons_and_decimal_commas() {
        let rc = "Project:;gel\n;Meas. Pts.;Angular Frequency [rad/s];Shear Strain [%];Storage Modulus [Pa];Loss Modulus [Pa]\n\
                  ;1;100;0,5;1.234,5;12\n;2;10;0,5;1,5e2;10,25\n";
        // "1.234,5" has a thousands point: not taken apart, refused with its row and column.
        let e = parse(rc).unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("Storage Modulus [Pa]")), "{e}");
        let rc = rc.replace("1.234,5", "1234,5");
        let rows = parse(&rc).unwrap();
        assert_eq!(rows[0], Measured { omega: Some(100.0), gamma0: Some(0.005), g_storage: 1234.5, g_loss: 12.0 });
        assert_eq!(rows[1].g_storage, 150.0);
        assert_eq!(rows[1].g_loss, 10.25);
    }

    #[test]
    fn bad_files_name_the_row_and_column() {
        let e = parse("omega (rad/s),G' (Pa),G'' (Pa)\n1,2,3\n2,x,3\n").unwrap_err();
        assert_eq!(e.to_string(), "row 3, column \"G' (Pa)\": \"x\" is not a number");
        let e = parse("omega (rad/s),G' (Pa),G'' (Pa)\n-1,2,3\n").unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(2), Some("omega (rad/s)")));
        assert!(e.detail.contains("above 0"), "{e}");
        let e = parse("frequency (rpm),G' (Pa),G'' (Pa)\n1,2,3\n").unwrap_err();
        assert!(e.to_string().contains("row 1, column \"frequency (rpm)\"") && e.detail.contains("Hz"), "{e}");
        assert!(parse("a,b,c\n1,2,3\n").unwrap_err().detail.contains("no header row"));
        assert!(parse("omega (rad/s),G' (Pa),G'' (Pa)\n").unwrap_err().detail.contains("no data row"));
    }

    #[test]
    fn extra_cells_non_positive_moduli_and_too_many_lines_are_refused() {
        let head = "omega (rad/s),G' (Pa),G'' (Pa)\n";
        let e = parse(&format!("{head}1,2,3\n8,1,5,0,4\n")).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.detail.contains("5 cells where the header has 3 columns"), "{e}");
        // Trailing empty cells (a spreadsheet's trailing delimiters) are no data.
        assert_eq!(parse(&format!("{head}1,2,3,,\n")).unwrap().len(), 1);
        for row in ["1,0,3", "1,-2,3", "1,2,0", "1,2,-3"] {
            let e = parse(&format!("{head}{row}\n")).unwrap_err();
            assert!(e.detail.contains("above 0 Pa"), "{row}: {e}");
        }
        let e = parse(&format!("{head}{}", "1\n".repeat(500_000))).unwrap_err();
        assert_eq!(e.line, Some(MAX_LINES + 1), "{e}");
    }
}
