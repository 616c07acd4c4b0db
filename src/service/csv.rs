//! CSV export of the result tables, through the `csv` crate: the header names each column
//! with its unit, the rows are the same serde rows the JSON answers carry.

use super::store::Modulus;

/// The rheometer table: one row per run.
pub fn moduli(rows: &[Modulus]) -> Result<String, csv::Error> {
    let mut out = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    out.write_record(Modulus::CSV_HEADER)?;
    for row in rows {
        out.serialize(row)?;
    }
    let bytes = out.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("CSV of numbers and ASCII names"))
}
