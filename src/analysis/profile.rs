//! Binned profiles of a per-particle quantity.

/// One bin of a profile.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Bin {
    /// Mean coordinate of the samples in the bin (unit of the coordinate).
    pub at: f64,
    /// Mean value (unit of the value).
    pub mean: f64,
    /// Standard deviation of the values (unit of the value).
    pub std: f64,
    /// Number of samples.
    pub n: usize,
}

/// Bins `(coordinate, value)` samples into bins of width `width` starting at `origin`;
/// empty bins are left out.
pub fn bin(samples: impl IntoIterator<Item = (f64, f64)>, origin: f64, width: f64) -> Vec<Bin> {
    let mut acc: std::collections::BTreeMap<i64, (f64, f64, f64, usize)> = Default::default();
    for (x, v) in samples {
        let k = ((x - origin) / width).floor() as i64;
        let e = acc.entry(k).or_default();
        *e = (e.0 + x, e.1 + v, e.2 + v * v, e.3 + 1);
    }
    acc.into_values()
        .map(|(sx, sv, svv, n)| {
            let nf = n as f64;
            let mean = sv / nf;
            Bin { at: sx / nf, mean, std: (svv / nf - mean * mean).max(0.0).sqrt(), n }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_their_samples() {
        let bins = bin([(0.1, 1.0), (0.2, 3.0), (1.5, 5.0)], 0.0, 1.0);
        assert_eq!(bins.len(), 2);
        assert_eq!((bins[0].n, bins[0].mean, bins[0].std), (2, 2.0, 1.0));
        assert!((bins[0].at - 0.15).abs() < 1e-15);
        assert_eq!((bins[1].n, bins[1].mean), (1, 5.0));
    }
}
