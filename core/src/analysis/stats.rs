//! Group statistics of the paper's Table II: means with t-based 95 % intervals, Welch's t-test
//! between two conditions (unequal variances, Welch-Satterthwaite degrees of freedom,
//! two-sided p), and the Bonferroni correction; Student's paired t-test for the same units
//! measured twice (the with/without language comparison over seeds). The t distribution is
//! `statrs`'s; checked against scipy.stats by `scripts/check_stats_python.py` in CI.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean and unbiased (n - 1) variance; `None` with fewer than two values. Values that are all
/// the same have a variance of exactly 0 (their mean, summed in floating point, may differ
/// from them by an ulp, and a test of two such groups would find a "difference").
fn mean_var(x: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    if x.iter().all(|&v| v == x[0]) {
        return Some((x[0], 0.0));
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((mean, var))
}

/// Mean and sample standard deviation (n - 1); `None` with fewer than two values.
pub fn mean_sd(x: &[f64]) -> Option<(f64, f64)> {
    mean_var(x).map(|(m, v)| (m, v.sqrt()))
}

/// The two-sided test of a t statistic with `df` degrees of freedom.
fn two_sided(t: f64, df: f64) -> Option<TTest> {
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    Some(TTest {
        t,
        df,
        p: 2.0 * (1.0 - dist.cdf(t.abs())),
    })
}

/// A t statistic with its degrees of freedom and two-sided p.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TTest {
    pub t: f64,
    pub df: f64,
    /// Two-sided.
    pub p: f64,
}

/// Welch's t-test of mean(a) = mean(b); `None` with fewer than two values in a group or no
/// variance at all.
pub fn welch(a: &[f64], b: &[f64]) -> Option<TTest> {
    let (ma, va) = mean_var(a)?;
    let (mb, vb) = mean_var(b)?;
    let (sa, sb) = (va / a.len() as f64, vb / b.len() as f64);
    let se2 = sa + sb;
    if se2 <= 0.0 {
        return None;
    }
    let t = (ma - mb) / se2.sqrt();
    let df = se2 * se2 / (sa * sa / (a.len() - 1) as f64 + sb * sb / (b.len() - 1) as f64);
    two_sided(t, df)
}

/// The difference mean(a) - mean(b) with its Welch confidence interval at `level` (0.95 for
/// 95 %: t quantile at the Welch-Satterthwaite degrees of freedom) and the test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    pub difference: f64,
    pub low: f64,
    pub high: f64,
    pub test: TTest,
}

/// `None` where [`welch`] is.
pub fn welch_difference(a: &[f64], b: &[f64], level: f64) -> Option<Difference> {
    let (ma, va) = mean_var(a)?;
    let (mb, vb) = mean_var(b)?;
    let test = welch(a, b)?;
    let se = (va / a.len() as f64 + vb / b.len() as f64).sqrt();
    let q = StudentsT::new(0.0, 1.0, test.df)
        .ok()?
        .inverse_cdf(0.5 + level / 2.0);
    let difference = ma - mb;
    Some(Difference {
        difference,
        low: difference - q * se,
        high: difference + q * se,
        test,
    })
}

/// Student's paired t-test of mean(a - b) = 0, pairs by index (the same seeds, the same
/// participants): df = n - 1. `None` with unequal lengths, fewer than two pairs, or differences
/// that do not vary.
pub fn paired_t(a: &[f64], b: &[f64]) -> Option<TTest> {
    if a.len() != b.len() {
        return None;
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (mean, var) = mean_var(&d)?;
    if var <= 0.0 {
        return None;
    }
    two_sided(mean / (var / d.len() as f64).sqrt(), (d.len() - 1) as f64)
}

/// Mean with its two-sided t confidence interval at `level` (0.95 for 95 %).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanInterval {
    pub mean: f64,
    pub low: f64,
    pub high: f64,
}

pub fn mean_interval(x: &[f64], level: f64) -> Option<MeanInterval> {
    let (mean, var) = mean_var(x)?;
    let dist = StudentsT::new(0.0, 1.0, (x.len() - 1) as f64).ok()?;
    let q = dist.inverse_cdf(0.5 + level / 2.0);
    let half = q * (var / x.len() as f64).sqrt();
    Some(MeanInterval {
        mean,
        low: mean - half,
        high: mean + half,
    })
}

/// Bonferroni: each of `tests` p-values multiplied by their number, capped at 1.
pub fn bonferroni(p: f64, tests: usize) -> f64 {
    (p * tests as f64).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paired_test_is_a_one_sample_test_of_the_differences() {
        // Differences 1, 2, 3: mean 2, sd 1, t = 2 / (1 / sqrt 3) = 2 sqrt 3, df 2.
        let t = paired_t(&[2.0, 4.0, 6.0], &[1.0, 2.0, 3.0]).unwrap();
        assert!((t.t - 2.0 * 3f64.sqrt()).abs() < 1e-12, "{t:?}");
        assert_eq!(t.df, 2.0);
        // With df 2, P(|T| > t) = 1 - t / sqrt(t^2 + 2) in closed form.
        let p = 1.0 - t.t / (t.t * t.t + 2.0).sqrt();
        assert!((t.p - p).abs() < 1e-12, "{} vs {p}", t.p);
        assert!(paired_t(&[1.0, 2.0], &[1.0]).is_none());
        assert_eq!(mean_sd(&[1.0, 2.0, 3.0]), Some((2.0, 1.0)));
        assert_eq!(mean_sd(&[1.0]), None);
        assert!(
            paired_t(&[3.0, 4.0], &[1.0, 2.0]).is_none(),
            "constant differences"
        );
    }

    #[test]
    fn welch_on_a_textbook_case() {
        // Equal sizes and variances: Welch's t equals Student's, df = 2n - 2.
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b = [3.0, 4.0, 5.0, 6.0, 7.0];
        let w = welch(&a, &b).unwrap();
        assert!((w.t + 2.0).abs() < 1e-12, "{w:?}");
        assert!((w.df - 8.0).abs() < 1e-12);
        // t(8) two-sided p for |t| = 2 is 0.0805 (tables).
        assert!((w.p - 0.0805).abs() < 5e-4, "{w:?}");
        assert!(welch(&[1.0], &b).is_none());
        assert!(welch(&[1.0, 1.0], &[2.0, 2.0]).is_none());
        // Constant groups whose float means are an ulp apart: no variance, no test (a learning
        // rate of 0.1 for every student once gave p = 0).
        let (ca, cb) = ([0.1; 2], [0.1; 3]);
        assert_ne!(ca.iter().sum::<f64>() / 2.0, cb.iter().sum::<f64>() / 3.0);
        assert!(welch(&ca, &cb).is_none());
        // The interval: difference -2, se 1, t(8, 0.975) = 2.306 (tables).
        let d = welch_difference(&a, &b, 0.95).unwrap();
        assert_eq!(d.difference, -2.0);
        assert!((d.high + 2.0 - 2.306).abs() < 1e-3, "{d:?}");
        assert!((d.low + 2.0 + 2.306).abs() < 1e-3, "{d:?}");
        assert_eq!(d.test, w);
    }

    #[test]
    fn intervals_and_bonferroni() {
        let x = [10.0, 12.0, 11.0, 13.0];
        let ci = mean_interval(&x, 0.95).unwrap();
        assert_eq!(ci.mean, 11.5);
        // t(3, 0.975) = 3.182; sd = 1.291; half = 3.182 * 1.291 / 2.
        assert!((ci.high - ci.mean - 2.054).abs() < 2e-3, "{ci:?}");
        assert_eq!(bonferroni(0.02, 3), 0.06);
        assert_eq!(bonferroni(0.5, 3), 1.0);
    }
}

/// The Wilson score interval at 95 % for `k` successes in `n` trials, as shares (0..1);
/// `None` without trials. Kept inside 0..1 where the normal approximation would leave it.
pub fn wilson(k: usize, n: usize) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let z = 1.959_963_984_540_054;
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

#[cfg(test)]
mod wilson_tests {
    /// Reference values: Wilson's closed form evaluated in Python (8/20 and 0/10).
    #[test]
    fn wilson_matches_the_reference() {
        let (lo, hi) = super::wilson(8, 20).unwrap();
        assert!(
            (lo - 0.218807).abs() < 1e-6 && (hi - 0.613418).abs() < 1e-6,
            "{lo} {hi}"
        );
        let (lo, hi) = super::wilson(0, 10).unwrap();
        assert!(lo == 0.0 && (hi - 0.277533).abs() < 1e-6, "{lo} {hi}");
        assert!(super::wilson(0, 0).is_none());
    }
}

/// Spearman's rank correlation (mid-ranks for ties): how well one measure orders units as
/// another does, whatever their units. `None` with fewer than two pairs, unequal lengths or a
/// constant side.
pub fn spearman(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let (ra, rb) = (mid_ranks(a), mid_ranks(b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
    (va > 0.0 && vb > 0.0).then(|| cov / (va * vb).sqrt())
}

/// Each value's rank (0-based), ties given the mean of their ranks.
fn mid_ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|x, y| v[*x].total_cmp(&v[*y]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        for k in &idx[i..=j] {
            r[*k] = (i + j) as f64 / 2.0;
        }
        i = j + 1;
    }
    r
}

#[cfg(test)]
mod spearman_tests {
    /// Reference: scipy.stats.spearmanr([1, 2, 2, 5, 3], [2, 1, 4, 4, 9]) = 0.605263... and
    /// spearmanr([3, 1, 2, 7, 5, 5], [1, 2, 3, 4, 5, 6]) = 0.637748...
    #[test]
    fn spearman_matches_scipy_with_ties() {
        let rho = super::spearman(&[1.0, 2.0, 2.0, 5.0, 3.0], &[2.0, 1.0, 4.0, 4.0, 9.0]);
        assert!((rho.unwrap() - 0.605_263_16).abs() < 1e-6, "{rho:?}");
        let rho = super::spearman(
            &[3.0, 1.0, 2.0, 7.0, 5.0, 5.0],
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        );
        assert!((rho.unwrap() - 0.637_748_14).abs() < 1e-6, "{rho:?}");
        assert_eq!(super::spearman(&[1.0, 1.0], &[1.0, 2.0]), None);
        assert_eq!(super::spearman(&[1.0], &[1.0]), None);
    }
}
