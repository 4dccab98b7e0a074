//! Dynamic time warping between two trajectories of points, with the step pattern the paper's
//! cited R/Python `dtw` package calls `symmetric2` (its default):
//!
//! `g(i, j) = min(g(i-1, j) + d(i, j), g(i-1, j-1) + 2 d(i, j), g(i, j-1) + d(i, j))`,
//! `g(1, 1) = d(1, 1)` (the package starts from the local cost, not twice it), with `d` the
//! Euclidean distance. Checked against dtw-python by `scripts/check_dtw_python.py` in CI. The normalised distance is
//! `g(n, m) / (n + m)`, the package's `normalizedDistance` for this pattern (symmetric2 is
//! normalisable by N + M). An optional Sakoe-Chiba band of half-width `w` restricts the
//! warping to `|i - j| <= w`, exactly the package's `window_type = "sakoechiba"` (with
//! sequences of different lengths it needs `w >= |n - m|` to leave a path).

use crate::geom::Vec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dtw {
    /// Accumulated cost g(n, m).
    pub distance: f64,
    /// distance / (n + m).
    pub normalized: f64,
}

/// DTW of `a` against `b`; `None` when either is empty or the band leaves no path.
pub fn dtw(a: &[Vec2], b: &[Vec2], band: Option<usize>) -> Option<Dtw> {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return None;
    }
    // Two rows of the cost matrix: O(m) memory. Each row is computed only over its band
    // [lo, hi]; everything else reads as infinity. `stale` is the range `cur` still holds
    // from two rows back, cleared before it is reused.
    let mut prev = vec![f64::INFINITY; m];
    let mut cur = vec![f64::INFINITY; m];
    let empty = (1usize, 0usize);
    let mut stale = empty;
    let mut prev_range = empty;
    for (i, ai) in a.iter().enumerate() {
        let (lo, hi) = match band {
            None => (0, m - 1),
            Some(w) => (i.saturating_sub(w), (i + w).min(m - 1)),
        };
        if stale.0 <= stale.1 {
            cur[stale.0..=stale.1].fill(f64::INFINITY);
        }
        if lo <= hi {
            let mut left = f64::INFINITY;
            for j in lo..=hi {
                let d = (ai - b[j]).norm();
                let g = if i == 0 && j == 0 {
                    d
                } else {
                    let up = prev[j];
                    let diag = if j > 0 {
                        prev[j - 1] + d
                    } else {
                        f64::INFINITY
                    };
                    d + up.min(diag).min(left)
                };
                cur[j] = g;
                left = g;
            }
        }
        stale = prev_range;
        prev_range = (lo, hi);
        std::mem::swap(&mut prev, &mut cur);
    }
    let g = prev[m - 1];
    g.is_finite().then(|| Dtw {
        distance: g,
        normalized: g / (n + m) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(ys: &[f64]) -> Vec<Vec2> {
        ys.iter()
            .enumerate()
            .map(|(i, y)| Vec2::new(i as f64, *y))
            .collect()
    }

    #[test]
    fn identical_is_zero_and_a_shift_costs_its_distance_per_step() {
        let a = line(&[0.0, 1.0, 2.0, 1.0]);
        assert_eq!(dtw(&a, &a, None).unwrap().distance, 0.0);
        let b: Vec<Vec2> = a.iter().map(|p| p + Vec2::new(0.0, 1.0)).collect();
        // The diagonal costs 2 d per step under symmetric2, the first cell d: 1 + 2 * 3.
        let r = dtw(&a, &b, None).unwrap();
        assert!((r.distance - 7.0).abs() < 1e-12, "{r:?}");
        assert!((r.normalized - 7.0 / 8.0).abs() < 1e-12);
    }

    #[test]
    fn warping_absorbs_a_repeated_point_and_the_band_limits_it() {
        // 1-D values on a fixed x, so only the y distance counts.
        let p = |ys: &[f64]| ys.iter().map(|y| Vec2::new(0.0, *y)).collect::<Vec<_>>();
        let a = p(&[0.0, 0.0, 0.0, 1.0, 2.0]);
        let b = p(&[0.0, 1.0, 2.0]);
        assert_eq!(dtw(&a, &b, None).unwrap().distance, 0.0);
        // By hand: within |i - j| <= 2 the free path (0,0) (1,0) (2,0) (3,1) (4,2) is allowed;
        // the end point (4, 2) itself needs |4 - 2| <= w, so w = 1 leaves no path at all.
        assert_eq!(dtw(&a, &b, Some(2)).unwrap().distance, 0.0);
        assert!(dtw(&a, &b, Some(1)).is_none());
        // Equal lengths: a zero-width band is the diagonal, 2 d per step.
        let c = p(&[0.0, 1.0, 2.0, 3.0]);
        let d = p(&[0.0, 0.0, 2.0, 2.0]);
        assert_eq!(
            dtw(&c, &d, Some(0)).unwrap().distance,
            2.0 * 1.0 + 2.0 * 1.0
        );
        assert!(dtw(&c, &d, None).unwrap().distance < 4.0);
        assert!(dtw(&[], &b, None).is_none());
    }
}
