//! The statistics of the reports: mean, sample standard deviation, the Student-t quantile, the
//! two-sided 95% interval of a mean, and the paired comparison of two samples. `compare` (its
//! tables and claims) and `sweep` (its summary) both use these, so both report the same
//! estimator. (Bookkeeping; no paper equation.)
//!
//! Pure functions over slices of `f64`: no state, no I/O, no allocation except
//! [`paired`]'s differences. Sums run left to right in slice order (`Iterator::sum`), never
//! reordered or compensated, so a report's numbers stay bit for bit those of the same inputs.
//!
//! The estimators, for a sample `x_1 .. x_n`:
//! - mean `m = (x_1 + ... + x_n) / n`;
//! - sample standard deviation `s = sqrt(sum (x_i - m)^2 / (n - 1))` (Bessel's n - 1: the
//!   spread of the population the runs are drawn from, not of these n runs);
//! - two-sided 95% interval of the mean `m ± t_{0.975, n-1} s / sqrt(n)` (Student's t, as the
//!   population sd is unknown and n is small: a few seeds);
//! - paired comparison of A and B measured on the same units (seeds): the interval above of
//!   the differences `d_i = a_i - b_i`, which removes what a seed does to both.
//!
//! Where an estimator is undefined the value is NaN: the mean of no value, the sd and the
//! interval of fewer than two. What a table shows instead is its caller's choice.

/// Mean of `values`, summed in slice order; NaN when empty.
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (n - 1 denominator) of `values` about their [`mean`]; NaN for
/// fewer than two values (one value says nothing about the spread).
pub fn sample_sd(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    (values.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom: the critical value of a
/// two-sided 95% interval. Exact to the printed table's three decimals up to 30 degrees of
/// freedom; `2 + 1.2 / df` up to 60; the normal's 1.96 beyond. NaN for `df = 0`.
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110,
        2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        d if d <= 30 => T[d - 1],
        d if d <= 60 => 2.0 + 1.2 / d as f64,
        _ => 1.96,
    }
}

/// Half-width of the two-sided 95% Student-t interval of the mean of `values`,
/// `t_{0.975, n-1} s / sqrt(n)`; NaN for fewer than two values.
pub fn ci95_half_width(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    t975(n - 1) * sample_sd(values) / (n as f64).sqrt()
}

/// Two-sided 95% Student-t interval of the mean of `values`, `[low, high]`; NaN for fewer than
/// two values.
pub fn ci95(values: &[f64]) -> [f64; 2] {
    let (m, half) = (mean(values), ci95_half_width(values));
    [m - half, m + half]
}

/// The 95% interval of the grand mean of a crossed two-way sample: `cells[r][c]` for rows r
/// (training seeds) and columns c (evaluation seeds), every cell present. The variance of the
/// grand mean is taken as `s_r^2 / R + s_c^2 / C`, where `s_r^2` is the sample variance of the
/// R row means and `s_c^2` that of the C column means: each source's main effect, the
/// interaction counted in both (conservative: the `- MS_residual / (R C)` term of the exact
/// random-effects variance is not subtracted, so the variance cannot come out negative). The
/// degrees of freedom are Satterthwaite's, rounded down; the critical value is [`t975`]. With
/// one row it is the Student-t interval of the column means (`s_c^2 / C`, C - 1 degrees of
/// freedom), and with one column that of the row means (R - 1); NaN when neither source has
/// two levels. Returns `[low, high]` and the degrees of
/// freedom used.
pub fn crossed_ci95(cells: &[Vec<f64>]) -> ([f64; 2], usize) {
    let rows = cells.len();
    let cols = cells.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 || cells.iter().any(|r| r.len() != cols) {
        return ([f64::NAN; 2], 0);
    }
    let row_means: Vec<f64> = cells.iter().map(|r| mean(r)).collect();
    let col_means: Vec<f64> = (0..cols).map(|c| mean(&cells.iter().map(|r| r[c]).collect::<Vec<f64>>())).collect();
    let m = mean(&row_means);
    let part = |means: &[f64]| if means.len() > 1 { sample_sd(means).powi(2) / means.len() as f64 } else { 0.0 };
    let (a, b) = (part(&row_means), part(&col_means));
    let df = match (rows, cols) {
        (1, 1) => 0,
        // One level of a source: the other's Student-t degrees of freedom. (Satterthwaite's
        // ratio is that number in exact arithmetic, but in floating point it can fall just
        // below it, and its floor then loses one.)
        (1, c) => c - 1,
        (r, 1) => r - 1,
        (r, c) => {
            let denom = a * a / (r - 1) as f64 + b * b / (c - 1) as f64;
            if denom > 0.0 {
                ((a + b).powi(2) / denom).floor() as usize
            } else {
                // No spread at all: the levels available.
                (r - 1).max(c - 1)
            }
        }
    };
    if df == 0 {
        return ([f64::NAN; 2], 0);
    }
    let half = t975(df) * (a + b).sqrt();
    ([m - half, m + half], df)
}

/// The paired comparison of A and B, measured on the same units in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// `a_i - b_i`, in the units' order.
    pub differences: Vec<f64>,
    /// Mean of the differences (NaN with no pair).
    pub mean: f64,
    /// 95% interval of that mean (NaN with fewer than two pairs).
    pub ci95: [f64; 2],
}

/// The paired comparison of `a` and `b`: unit i is `(a[i], b[i])`. The slices have one value
/// per unit, so their lengths are equal.
pub fn paired(a: &[f64], b: &[f64]) -> Paired {
    debug_assert_eq!(a.len(), b.len(), "paired samples have one value per unit");
    let differences: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    Paired { mean: mean(&differences), ci95: ci95(&differences), differences }
}

/// Four significant digits, scientific when small or large.
pub fn sig(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}


#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn t_quantiles_are_those_of_the_printed_table() {
        // t_{0.975, df} from a printed Student-t table (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2).
        for (df, t) in [(1, 12.706), (2, 4.303), (4, 2.776), (9, 2.262), (30, 2.042)] {
            assert_eq!(t975(df), t, "df = {df}");
        }
        // Beyond the table: t_{0.975, 40} = 2.021 (the 2 + 1.2/df rule gives 2.030), and the
        // normal limit 1.960.
        assert!(close(t975(40), 2.021, 0.01), "{}", t975(40));
        assert_eq!(t975(1000), 1.96);
        assert!(t975(0).is_nan(), "no degree of freedom, no quantile");
    }

    #[test]
    fn mean_and_sample_sd_of_a_small_set() {
        // 2, 4, 4, 4, 5, 5, 7, 9: sum 40, mean 5; squared deviations 9+1+1+1+0+0+4+16 = 32;
        // sample variance 32/7, sd sqrt(32/7) = 2.138090 (the population sd would be 2).
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_eq!(mean(&x), 5.0);
        assert!(close(sample_sd(&x), 2.138_090, 1e-6), "{}", sample_sd(&x));
    }

    #[test]
    fn the_mean_sums_in_slice_order() {
        // Left to right: 1 + 1e16 rounds to 1e16 (the spacing of doubles there is 2), then
        // - 1e16 gives 0. Summed right to left, or compensated, it is 1: mean 1/3, and the
        // reports' numbers would change.
        assert_eq!(mean(&[1.0, 1e16, -1e16]), 0.0);
    }

    #[test]
    fn undefined_estimators_are_nan() {
        assert!(mean(&[]).is_nan());
        assert!(sample_sd(&[3.0]).is_nan() && sample_sd(&[]).is_nan());
        assert!(ci95(&[3.0]).iter().all(|v| v.is_nan()));
        assert!(ci95(&[]).iter().all(|v| v.is_nan()));
        assert!(ci95_half_width(&[3.0]).is_nan());
    }

    #[test]
    fn interval_of_three_values() {
        // 1, 2, 3: mean 2, sd sqrt((1 + 0 + 1) / 2) = 1, df 2: half-width 4.303 / sqrt(3)
        // = 4.303 / 1.7320508 = 2.484338: interval [-0.484338, 4.484338].
        let [lo, hi] = ci95(&[1.0, 2.0, 3.0]);
        assert!(close(lo, -0.484_338, 1e-6) && close(hi, 4.484_338, 1e-6), "[{lo}, {hi}]");
        assert!(close(ci95_half_width(&[1.0, 2.0, 3.0]), 2.484_338, 1e-6));
    }

    #[test]
    fn two_values_use_one_degree_of_freedom() {
        // 0, 2: mean 1, sd sqrt(2), df 1: half-width 12.706 sqrt(2) / sqrt(2) = 12.706.
        let [lo, hi] = ci95(&[0.0, 2.0]);
        assert!(close(lo, -11.706, 1e-9) && close(hi, 13.706, 1e-9), "[{lo}, {hi}]");
    }

    #[test]
    fn no_spread_gives_a_zero_width_interval() {
        assert_eq!(sample_sd(&[-2.0, -2.0, -2.0]), 0.0);
        assert_eq!(ci95(&[-2.0, -2.0, -2.0]), [-2.0, -2.0]);
    }

    #[test]
    fn paired_differences_are_a_minus_b() {
        // A = 10, 12, 9; B = 8, 11, 9: differences 2, 1, 0; mean 1, sd 1, df 2:
        // interval 1 ± 2.484338 = [-1.484338, 3.484338].
        let p = paired(&[10.0, 12.0, 9.0], &[8.0, 11.0, 9.0]);
        assert_eq!(p.differences, vec![2.0, 1.0, 0.0]);
        assert_eq!(p.mean, 1.0);
        assert!(close(p.ci95[0], -1.484_338, 1e-6) && close(p.ci95[1], 3.484_338, 1e-6), "{:?}", p.ci95);
        let none = paired(&[], &[]);
        assert!(none.differences.is_empty() && none.mean.is_nan() && none.ci95.iter().all(|v| v.is_nan()));
    }

    #[test]
    fn a_crossed_sample_without_cells_or_with_ragged_rows_has_no_interval() {
        // No row; two rows of no column; rows of different lengths: no interval, 0 degrees of
        // freedom (not the levels of an empty source: `cols - 1` of 0 columns).
        for cells in [vec![], vec![vec![], vec![]], vec![vec![1.0, 2.0], vec![3.0]]] {
            let (ci, df) = crossed_ci95(&cells);
            assert!(ci.iter().all(|v| v.is_nan()) && df == 0, "{cells:?}: {ci:?}, df {df}");
        }
        // One training seed: the Student-t interval of the evaluation seeds' values, by hand
        // (1, 2, 3: [-0.484338, 4.484338], df 2, as interval_of_three_values).
        let (ci, df) = crossed_ci95(&[vec![1.0, 2.0, 3.0]]);
        assert!(df == 2 && close(ci[0], -0.484_338, 1e-6) && close(ci[1], 4.484_338, 1e-6), "{ci:?}, df {df}");
    }

    #[test]
    fn a_crossed_sample_without_spread_has_a_zero_width_interval_on_the_levels_available() {
        // 2 training seeds x 3 evaluation seeds, every cell -1.5: no variance from either
        // source; the interval is [-1.5, -1.5] with max(R - 1, C - 1) = 2 degrees of freedom.
        let (ci, df) = crossed_ci95(&[vec![-1.5; 3], vec![-1.5; 3]]);
        assert_eq!((ci, df), ([-1.5, -1.5], 2));
        // 3 x 2: max(2, 1) = 2 again, now from the rows.
        assert_eq!(crossed_ci95(&[vec![0.25; 2], vec![0.25; 2], vec![0.25; 2]]), ([0.25, 0.25], 2));
    }

    #[test]
    fn a_crossed_sample_by_hand() {
        // Rows (training seeds) 1, 2 x columns (evaluation seeds) 1, 2, 3:
        //   [1, 2, 3]
        //   [3, 4, 8]   row means 2, 5; column means 2, 3, 5.5; grand mean 3.5.
        // s_r^2 = ((2-3.5)^2 + (5-3.5)^2) / 1 = 4.5, over R = 2: a = 2.25.
        // s_c^2 = ((2-3.5)^2 + (3-3.5)^2 + (5.5-3.5)^2) / 2 = 3.25, over C = 3: b = 1.083333.
        // Satterthwaite: (a + b)^2 / (a^2 / 1 + b^2 / 2) = 11.111111 / 5.649306 = 1.9668: df 1.
        // Half-width t(1) sqrt(a + b) = 12.706 x 1.825742 = 23.197876.
        let (ci, df) = crossed_ci95(&[vec![1.0, 2.0, 3.0], vec![3.0, 4.0, 8.0]]);
        assert_eq!(df, 1);
        assert!(close(ci[0], 3.5 - 23.197_876, 1e-5) && close(ci[1], 3.5 + 23.197_876, 1e-5), "{ci:?}");
        // [0, 10, 20] / [1, 11, 21]: row means 10, 11 (s_r^2 = 0.5, a = 0.25); column means
        // 0.5, 10.5, 20.5 (s_c^2 = 100, b = 33.333333); grand mean 10.5. Satterthwaite:
        // 33.583333^2 / (0.0625 + 1111.111111 / 2) = 2.0299: df 2 (the columns' term weighs
        // in). Half-width t(2) sqrt(a + b) = 4.303 x 5.795113 = 24.936371.
        let (ci, df) = crossed_ci95(&[vec![0.0, 10.0, 20.0], vec![1.0, 11.0, 21.0]]);
        assert_eq!(df, 2);
        assert!(close(ci[0], 10.5 - 24.936_371, 1e-5) && close(ci[1], 10.5 + 24.936_371, 1e-5), "{ci:?}");
    }

    #[test]
    fn one_level_of_a_source_gives_the_others_levels_minus_one_degrees_of_freedom() {
        // Eight training seeds, one evaluation seed: R - 1 = 7 degrees of freedom exactly.
        // Satterthwaite's ratio is then s^4 / (s^4 / 7) = 7 in exact arithmetic; in floating
        // point it came out below 7 for these values (found by a search: 4,592 of 320,000 such
        // samples of 2 to 9 rows), and its floor gave 6.
        let cells: Vec<Vec<f64>> = (0..8).map(|i| vec![((i as f64 + 1.0) * 0.136).sin() * 3.7]).collect();
        assert_eq!(crossed_ci95(&cells).1, 7, "{cells:?}");
        let row: Vec<f64> = cells.iter().map(|c| c[0]).collect();
        assert_eq!(crossed_ci95(&[row]).1, 7);
        for r in 2..8 {
            let cells: Vec<Vec<f64>> = (0..r).map(|i| vec![(i as f64 * 0.37).sin()]).collect();
            assert_eq!(crossed_ci95(&cells).1, r - 1, "{r} rows of one column");
            let row: Vec<f64> = (0..r).map(|i| (i as f64 * 1.3).cos()).collect();
            assert_eq!(crossed_ci95(&[row]).1, r - 1, "one row of {r} columns");
        }
    }
}
