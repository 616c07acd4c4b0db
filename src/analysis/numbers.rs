//! JSON numbers that may be null: serde_json writes NaN and ±∞ as null, so a stored result that
//! holds one reads back through these, as NaN.

use serde::{Deserialize, Deserializer};

/// Reads a number back that JSON holds as null: serde_json writes NaN and ±∞ as null, and a
/// result that holds one (a fit on too few points) must still read back, as NaN.
pub fn number<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`number`] for every item of a series.
pub fn numbers<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// [`numbers`] in single precision (side views).
pub fn numbers_f32<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
    Ok(Vec::<Option<f32>>::deserialize(d)?.into_iter().map(|x| x.unwrap_or(f32::NAN)).collect())
}
