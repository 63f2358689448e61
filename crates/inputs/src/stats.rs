//! The one percentile every report of the app quotes (medians, p99s of
//! frame, plan and round-trip times).

/// The `p`-quantile (`p` from 0 to 1: 0.5 the median, 0.99 the p99) of
/// `sorted`, which holds the samples in ascending order; `None` when empty.
///
/// Definition: the sample nearest the linear-interpolation position, no
/// interpolation: the sample at index round((n − 1)·p) of the n sorted
/// samples, a tie (an index ending in .5) rounded up. The median of an even
/// number of samples is thus the upper of the two middle ones. A `p` past 1
/// gives the largest sample, below 0 the smallest.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    // A negative or NaN position casts to index 0.
    let i = (last as f64 * p).round() as usize;
    sorted.get(i.min(last)).copied()
}

#[cfg(test)]
mod tests {
    use super::percentile;

    #[test]
    fn picks_the_sample_at_the_rounded_position() {
        assert_eq!(percentile(&[], 0.5), None);
        assert_eq!(percentile(&[7.0], 0.99), Some(7.0));
        let v: Vec<f64> = (1..=4).map(f64::from).collect();
        // Position 1.5 rounds up: the upper middle sample.
        assert_eq!(percentile(&v, 0.5), Some(3.0));
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&v, 1.0), Some(4.0));
        assert_eq!(percentile(&v, 2.0), Some(4.0));
        let w: Vec<f64> = (0..=200).map(f64::from).collect();
        assert_eq!(percentile(&w, 0.99), Some(198.0));
        assert_eq!(percentile(&w, 0.5), Some(100.0));
    }
}
