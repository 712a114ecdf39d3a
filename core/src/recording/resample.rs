//! Repairs of sampled series: linear filling of short runs of missing
//! samples, and linear interpolation of irregularly time-stamped samples
//! onto a uniform grid. Linear interpolation keeps every value within its
//! neighbours (no overshoot) and attenuates a sinusoid of frequency f
//! sampled at fs by at most sinc²(f/fs), negligible for sway below 2 Hz at
//! the 50 Hz and more labs record at.

/// Why a run of missing samples was not filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GapProblem {
    /// The run starting at `index` is `len` samples, more than allowed.
    TooLong { index: usize, len: usize },
    /// The run starting at `index` touches the start or the end.
    AtEdge { index: usize, edge: &'static str },
}

/// Fills every run of NaN of at most `max_len` samples by the straight line
/// between its neighbours; the number of samples filled.
pub fn fill_gaps(values: &mut [f64], max_len: usize) -> Result<usize, GapProblem> {
    let mut filled = 0;
    let mut i = 0;
    while let Some(next_gap) = super::first_where(&values[i..], f64::is_nan) {
        let start = i + next_gap;
        i = start;
        while i < values.len() && values[i].is_nan() {
            i += 1;
        }
        let len = i - start;
        if len > max_len {
            return Err(GapProblem::TooLong { index: start, len });
        }
        if start == 0 {
            return Err(GapProblem::AtEdge {
                index: start,
                edge: "start",
            });
        }
        if i == values.len() {
            return Err(GapProblem::AtEdge {
                index: start,
                edge: "end",
            });
        }
        let (before, after) = (values[start - 1], values[i]);
        let span = (len + 1) as f64;
        for (k, value) in values[start..i].iter_mut().enumerate() {
            let w = (k + 1) as f64 / span;
            *value = before + w * (after - before);
        }
        filled += len;
    }
    Ok(filled)
}

/// `values` (sampled at the strictly increasing `time`) linearly
/// interpolated at `t0 + k / rate_hz`, k = 0 … n−1; grid points past the
/// last time stamp take the last value.
pub fn resample_linear(time: &[f64], values: &[f64], t0: f64, rate_hz: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    let last = time.len().saturating_sub(1);
    for k in 0..n {
        let t = t0 + k as f64 / rate_hz;
        while j + 1 < last && time[j + 1] <= t {
            j += 1;
        }
        if last == 0 {
            out.push(values[0]);
            continue;
        }
        let (ta, tb) = (time[j], time[j + 1]);
        let w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        out.push(values[j] + w * (values[j + 1] - values[j]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_gaps_are_filled_on_the_straight_line() {
        let mut v = [0.0, f64::NAN, f64::NAN, 3.0, 4.0, f64::NAN, 8.0];
        assert_eq!(fill_gaps(&mut v, 2), Ok(3));
        assert_eq!(v, [0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0]);
    }

    #[test]
    fn long_and_edge_gaps_are_refused_with_their_position() {
        let mut v = [0.0, f64::NAN, f64::NAN, f64::NAN, 4.0];
        assert_eq!(
            fill_gaps(&mut v, 2),
            Err(GapProblem::TooLong { index: 1, len: 3 })
        );
        let mut v = [f64::NAN, 1.0];
        assert_eq!(
            fill_gaps(&mut v, 2),
            Err(GapProblem::AtEdge {
                index: 0,
                edge: "start"
            })
        );
        let mut v = [1.0, f64::NAN];
        assert_eq!(
            fill_gaps(&mut v, 2),
            Err(GapProblem::AtEdge {
                index: 1,
                edge: "end"
            })
        );
    }

    #[test]
    fn a_line_is_resampled_exactly() {
        // v = 2 t on irregular stamps; on the grid the values are 2 t again.
        let time = [0.0, 0.013, 0.02, 0.037, 0.04, 0.052];
        let values: Vec<f64> = time.iter().map(|t| 2.0 * t).collect();
        let out = resample_linear(&time, &values, 0.0, 100.0, 6);
        for (k, v) in out.iter().enumerate() {
            assert!((v - 2.0 * k as f64 / 100.0).abs() < 1e-12, "{k}: {v}");
        }
    }
}
