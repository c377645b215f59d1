//! Error measures on slices.

/// Largest absolute entry (0 for an empty slice).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Largest absolute entry difference of two equally long slices; NaN counts as infinite.
pub fn max_diff_vec(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let e = (x - y).abs();
            if e.is_nan() { f64::INFINITY } else { e }
        })
        .fold(0.0, f64::max)
}

/// `max |got - want| / max(max |want|, floor)`; NaN in `got` counts as infinite error.
pub fn rel_err(got: &[f64], want: &[f64], floor: f64) -> f64 {
    max_diff_vec(got, want) / max_abs(want).max(floor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_an_infinite_error() {
        assert_eq!(rel_err(&[f64::NAN], &[1.0], 1.0), f64::INFINITY);
        assert_eq!(rel_err(&[1.5, 4.0], &[1.0, 4.0], 1.0), 0.5 / 4.0);
    }
}
