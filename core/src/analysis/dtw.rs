//! Dynamic time warping between two trajectories of points, with the step pattern the paper's
//! cited R/Python `dtw` package calls `symmetric2` (its default):
//!
//! `g(i, j) = min(g(i-1, j) + d(i, j), g(i-1, j-1) + 2 d(i, j), g(i, j-1) + d(i, j))`,
//! `g(1, 1) = d(1, 1)` (the package starts from the local cost, not twice it), with `d` the
//! Euclidean distance. Checked against dtw-python by `scripts/check_dtw_python.py` in CI. The
//! normalised distance is `g(n, m) / (n + m)`, the package's `normalizedDistance` for this
//! pattern (symmetric2 is normalisable by N + M). An optional Sakoe-Chiba band of half-width
//! `w` restricts the warping to `|i - j| <= w`, exactly the package's
//! `window_type = "sakoechiba"` (with sequences of different lengths it needs `w >= |n - m|`
//! to leave a path).
//!
//! The cost matrix is swept by anti-diagonals (`i + j = k`) rather than by rows: a row is one
//! long dependency chain (each cell waits for its left neighbour), while the cells of an
//! anti-diagonal depend only on the two diagonals before it, so the compiler vectorises the
//! sweep. The points are stored by coordinate and the second trajectory reversed, which makes
//! both trajectories' points along a diagonal contiguous. Only three diagonals are kept
//! (O(n) memory). The wider vector units of the machine are used when present; every lane does
//! the same IEEE operations (no fused multiply-add), so the result is bit for bit the same on
//! every path.

use crate::geom::Vec2;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dtw {
    /// Accumulated cost g(n, m).
    pub distance: f64,
    /// distance / (n + m).
    pub normalized: f64,
}

/// DTW of `a` against `b`; `None` when either is empty or the band leaves no path.
pub fn dtw(a: &[Vec2], b: &[Vec2], band: Option<usize>) -> Option<Dtw> {
    let columns = |p: &[Vec2], reverse: bool| -> Vec<Vec<f64>> {
        let mut xs: Vec<f64> = p.iter().map(|v| v.x).collect();
        let mut ys: Vec<f64> = p.iter().map(|v| v.y).collect();
        if reverse {
            xs.reverse();
            ys.reverse();
        }
        vec![xs, ys]
    };
    sweep(&columns(a, false), &columns(b, true), band)
}

/// DTW of two n-dimensional trajectories given as one slice per coordinate (all of `a`'s the
/// same length, all of `b`'s the same length, as many for `a` as for `b`). `None` when either
/// is empty, the dimensions differ, or the band leaves no path.
pub fn dtw_columns(a: &[&[f64]], b: &[&[f64]], band: Option<usize>) -> Option<Dtw> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let same_length = |c: &[&[f64]]| c.iter().all(|v| v.len() == c[0].len());
    if !same_length(a) || !same_length(b) {
        return None;
    }
    let a: Vec<Vec<f64>> = a.iter().map(|c| c.to_vec()).collect();
    let b: Vec<Vec<f64>> = b
        .iter()
        .map(|c| c.iter().rev().copied().collect())
        .collect();
    sweep(&a, &b, band)
}

/// Matrices smaller than this many cells are swept by one thread: below it, starting threads
/// costs more than it saves.
const PARALLEL_CELLS: usize = 1 << 20;
/// The fewest rows a thread's block gets.
const BLOCK_ROWS: usize = 512;

/// The anti-diagonal sweep over `a` (columns) and `b_reversed` (columns, last point first).
///
/// A large matrix is cut into blocks of rows, one thread each (up to the machine's
/// parallelism). A block needs, on each diagonal, the cost of the row just above it, which the
/// block above publishes diagonal by diagonal ([`Boundary`]); the blocks run as a pipeline, each
/// a diagonal or more behind the one above. Every cell is computed by the same operations
/// however the rows are cut, so the result does not depend on the number of threads.
fn sweep(a: &[Vec<f64>], b_reversed: &[Vec<f64>], band: Option<usize>) -> Option<Dtw> {
    let (n, m) = (a[0].len(), b_reversed[0].len());
    if n == 0 || m == 0 {
        return None;
    }
    let cells = match band {
        None => n * m,
        Some(w) => n * (2 * w + 1).min(m),
    };
    let threads = if cells < PARALLEL_CELLS {
        1
    } else {
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        cores.min(n / BLOCK_ROWS).max(1)
    };
    let g = sweep_in_blocks(a, b_reversed, band, threads);
    g.is_finite().then(|| Dtw {
        distance: g,
        normalized: g / (n + m) as f64,
    })
}

/// The sweep cut into `threads` blocks of rows (at most one per row); the last cell's cost.
fn sweep_in_blocks(
    a: &[Vec<f64>],
    b_reversed: &[Vec<f64>],
    band: Option<usize>,
    threads: usize,
) -> f64 {
    let (n, m) = (a[0].len(), b_reversed[0].len());
    let threads = threads.clamp(1, n);
    if threads == 1 {
        let whole = Block {
            a,
            b_reversed,
            band,
            rows: 0..n,
        };
        whole.sweep(None, None)
    } else {
        let diagonals = n + m - 1;
        let boundaries: Vec<Boundary> =
            (0..threads - 1).map(|_| Boundary::new(diagonals)).collect();
        let cut = |t: usize| t * n / threads;
        std::thread::scope(|scope| {
            let mut last = None;
            for t in 0..threads {
                let block = Block {
                    a,
                    b_reversed,
                    band,
                    rows: cut(t)..cut(t + 1),
                };
                let above = t.checked_sub(1).map(|u| &boundaries[u]);
                let below = boundaries.get(t);
                let handle = scope.spawn(move || block.sweep(above, below));
                if t == threads - 1 {
                    last = Some(handle);
                }
            }
            last.expect("at least two threads")
                .join()
                .expect("a DTW block panicked")
        })
    }
}

/// The cost of one block's last row on every diagonal, published for the block below.
struct Boundary {
    /// f64 bits by diagonal; infinity where the row is not on the diagonal (or in the band).
    costs: Vec<AtomicU64>,
    /// How many diagonals have been published.
    done: AtomicUsize,
}

impl Boundary {
    fn new(diagonals: usize) -> Self {
        Boundary {
            costs: (0..diagonals)
                .map(|_| AtomicU64::new(f64::INFINITY.to_bits()))
                .collect(),
            done: AtomicUsize::new(0),
        }
    }

    /// The cost on diagonal `k`, once it is published (spinning, then yielding, until then).
    fn cost(&self, k: usize) -> f64 {
        let mut spins = 0u32;
        while self.done.load(Ordering::Acquire) <= k {
            if spins < 128 {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        f64::from_bits(self.costs[k].load(Ordering::Relaxed))
    }

    fn publish(&self, k: usize, cost: Option<f64>) {
        if let Some(c) = cost {
            self.costs[k].store(c.to_bits(), Ordering::Relaxed);
        }
        self.done.store(k + 1, Ordering::Release);
    }
}

/// Rows `rows` of the cost matrix.
struct Block<'a> {
    a: &'a [Vec<f64>],
    b_reversed: &'a [Vec<f64>],
    band: Option<usize>,
    rows: std::ops::Range<usize>,
}

impl Block<'_> {
    /// Sweeps every diagonal over the block's rows, reading the row above from `above` and
    /// publishing its last row to `below`. Returns the cost of the matrix's last cell (only
    /// meaningful for the block that holds the last row).
    fn sweep(&self, above: Option<&Boundary>, below: Option<&Boundary>) -> f64 {
        let (n, m) = (self.a[0].len(), self.b_reversed[0].len());
        let (r0, r1) = (self.rows.start, self.rows.end);
        let rows = r1 - r0;
        // Diagonal buffers indexed by i - r0 + 1: slot 0 is the row above the block (infinity
        // for the first block). Every slot outside a diagonal's range holds infinity;
        // `Diagonal::written` lets only the stale part be cleared when a buffer is reused.
        let mut bufs = [
            Diagonal::new(rows),
            Diagonal::new(rows),
            Diagonal::new(rows),
        ];
        // Squared distances of a diagonal, for points of other than two dimensions.
        let plane = self.a.len() == 2;
        let mut squared = vec![0.0; if plane { 0 } else { rows }];
        for k in 0..n + m - 1 {
            let (lo, hi) = range(k, n, m, self.band);
            let (lo, hi) = (lo.max(r0), hi.min(r1 - 1));
            let [older, previous, current] = &mut bufs;
            current.clear_outside((lo <= hi).then(|| (lo - r0, hi - r0)));
            if lo <= hi {
                if lo == r0
                    && let Some(above) = above
                {
                    previous.cells[0] = above.cost(k - 1);
                    older.cells[0] = k.checked_sub(2).map_or(f64::INFINITY, |k2| above.cost(k2));
                }
                let (l, h) = (lo - r0, hi - r0);
                let len = h - l + 1;
                let rb = lo + m - 1 - k; // b's reversed index of the cell (lo, k - lo)
                let out = &mut current.cells[l + 1..=h + 1];
                let up = &previous.cells[l..=h];
                let left = &previous.cells[l + 1..=h + 1];
                let diag = &older.cells[l..=h];
                if let ([ax, ay], [bx, by]) = (self.a, self.b_reversed) {
                    // Points in the plane, the common case: distances computed in the same
                    // pass (the same operations as the general path, so the same bits).
                    let (ax, ay) = (&ax[lo..lo + len], &ay[lo..lo + len]);
                    let (bx, by) = (&bx[rb..rb + len], &by[rb..rb + len]);
                    if k == 0 {
                        let (dx, dy) = (ax[0] - bx[0], ay[0] - by[0]);
                        out[0] = (dx * dx + dy * dy).sqrt();
                    } else {
                        step_plane(out, up, left, diag, ax, ay, bx, by);
                    }
                } else {
                    let sq = &mut squared[..len];
                    squared_distances(sq, self.a, self.b_reversed, lo, rb);
                    if k == 0 {
                        out[0] = sq[0].sqrt();
                    } else {
                        step(out, up, left, diag, sq);
                    }
                }
            }
            if let Some(below) = below {
                let on_last_row = lo <= hi && hi == r1 - 1;
                below.publish(k, on_last_row.then(|| current.cells[rows]));
            }
            bufs.rotate_left(1);
        }
        // After the last rotation the final diagonal is the middle buffer.
        bufs[1].cells[rows]
    }
}

/// The cells `[lo, hi]` (as i) of anti-diagonal `k` inside the matrix and the band; empty
/// (`lo > hi`) when the band leaves none.
fn range(k: usize, n: usize, m: usize, band: Option<usize>) -> (usize, usize) {
    let mut lo = k.saturating_sub(m - 1);
    let mut hi = k.min(n - 1);
    if let Some(w) = band {
        // |i - j| <= w with j = k - i:  (k - w) / 2 <= i <= (k + w) / 2.
        lo = lo.max((k.saturating_sub(w)).div_ceil(2));
        hi = hi.min((k + w) / 2);
    }
    (lo, hi)
}

/// One diagonal of accumulated costs and the slots it has written.
struct Diagonal {
    cells: Vec<f64>,
    /// Slots `[from, to]` (buffer indices) that may hold finite values.
    written: (usize, usize),
}

impl Diagonal {
    fn new(n: usize) -> Self {
        Diagonal {
            cells: vec![f64::INFINITY; n + 1],
            written: (1, 0),
        }
    }

    /// Resets to infinity the written slots that the diagonal's local rows `[lo, hi]` (none
    /// when `None`) will not overwrite.
    fn clear_outside(&mut self, rows: Option<(usize, usize)>) {
        let (from, to) = self.written;
        if from <= to {
            match rows {
                None => self.cells[from..=to].fill(f64::INFINITY),
                Some((lo, hi)) => {
                    let (new_from, new_to) = (lo + 1, hi + 1);
                    if from < new_from {
                        self.cells[from..new_from.min(to + 1)].fill(f64::INFINITY);
                    }
                    if to > new_to {
                        self.cells[(new_to + 1).max(from)..=to].fill(f64::INFINITY);
                    }
                }
            }
        }
        self.written = rows.map_or((1, 0), |(lo, hi)| (lo + 1, hi + 1));
    }
}

/// Defines `fn $name` whose body is compiled three times, for AVX-512, AVX2 and the x86-64
/// baseline, and run in the widest form the processor has (checked once per call; elsewhere
/// than x86-64 just the body).
macro_rules! widest_vectors {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),*) $body:block) => {
        $(#[$doc])*
        fn $name($($arg: $ty),*) {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                #[allow(clippy::too_many_arguments)]
                fn avx512($($arg: $ty),*) {
                    body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                fn avx2($($arg: $ty),*) {
                    body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512F, checked just above.
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

widest_vectors! {
    /// `sq[t]` = squared distance between `a[lo + t]` and `b_reversed[r0 + t]`.
    fn squared_distances(sq: &mut [f64], a: &[Vec<f64>], b_reversed: &[Vec<f64>], lo: usize, r0: usize) {
        let len = sq.len();
        sq.fill(0.0);
        for (ac, bc) in a.iter().zip(b_reversed) {
            for ((s, x), y) in sq.iter_mut().zip(&ac[lo..lo + len]).zip(&bc[r0..r0 + len]) {
                let t = x - y;
                *s += t * t;
            }
        }
    }
}

widest_vectors! {
    /// One diagonal of the recurrence: `out = d + min(up, diag + d, left)`, `d = sqrt(sq)`.
    fn step(out: &mut [f64], up: &[f64], left: &[f64], diag: &[f64], sq: &[f64]) {
        for ((((o, &u), &l), &g), &s) in out.iter_mut().zip(up).zip(left).zip(diag).zip(sq) {
            let d = s.sqrt();
            *o = d + lesser(lesser(u, g + d), l);
        }
    }
}

widest_vectors! {
    /// [`step`] for points in the plane, with `d` computed from the coordinates.
    #[allow(clippy::too_many_arguments)]
    fn step_plane(
        out: &mut [f64],
        up: &[f64],
        left: &[f64],
        diag: &[f64],
        ax: &[f64],
        ay: &[f64],
        bx: &[f64],
        by: &[f64]
    ) {
        let n = out.len();
        let (up, left, diag) = (&up[..n], &left[..n], &diag[..n]);
        let (ax, ay, bx, by) = (&ax[..n], &ay[..n], &bx[..n], &by[..n]);
        for t in 0..n {
            let (dx, dy) = (ax[t] - bx[t], ay[t] - by[t]);
            let d = (dx * dx + dy * dy).sqrt();
            out[t] = d + lesser(lesser(up[t], diag[t] + d), left[t]);
        }
    }
}

/// `min` as one vector instruction (the costs are never NaN).
#[inline(always)]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook row-by-row recurrence, the reference for the diagonal sweep.
    fn by_rows(a: &[Vec2], b: &[Vec2], band: Option<usize>) -> Option<Dtw> {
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

    #[test]
    fn the_diagonal_sweep_equals_the_row_recurrence_bit_for_bit() {
        // Seeded random walks of many shapes, full and in bands (also bands narrower than the
        // length difference, which leave no path, and zero-width ones).
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut walk = |n: usize| {
            let mut p = Vec2::zeros();
            (0..n)
                .map(|_| {
                    p += Vec2::new(next(), next());
                    p
                })
                .collect::<Vec<_>>()
        };
        for (n, m) in [
            (1, 1),
            (1, 7),
            (7, 1),
            (2, 3),
            (17, 17),
            (40, 23),
            (23, 40),
            (130, 97),
        ] {
            let a = walk(n);
            let b = walk(m);
            for band in [
                None,
                Some(0),
                Some(1),
                Some(5),
                Some(n.abs_diff(m)),
                Some(200),
            ] {
                assert_eq!(
                    dtw(&a, &b, band).map(|r| r.distance.to_bits()),
                    by_rows(&a, &b, band).map(|r| r.distance.to_bits()),
                    "{n} x {m}, band {band:?}"
                );
            }
            let cols = |p: &[Vec2]| -> [Vec<f64>; 2] {
                [
                    p.iter().map(|v| v.x).collect(),
                    p.iter().map(|v| v.y).collect(),
                ]
            };
            let (ca, cb) = (cols(&a), cols(&b));
            assert_eq!(
                dtw_columns(&[&ca[0], &ca[1]], &[&cb[0], &cb[1]], None),
                dtw(&a, &b, None)
            );
            // Cut into blocks of rows swept by threads in a pipeline: the same bits.
            let rb: Vec<Vec<f64>> = cb
                .iter()
                .map(|c| c.iter().rev().copied().collect())
                .collect();
            for band in [None, Some(3), Some(n.abs_diff(m) + 2)] {
                let one = sweep_in_blocks(&ca, &rb, band, 1);
                for threads in [2, 3, 7, n] {
                    assert_eq!(
                        sweep_in_blocks(&ca, &rb, band, threads).to_bits(),
                        one.to_bits(),
                        "{n} x {m}, band {band:?}, {threads} threads"
                    );
                }
            }
        }
    }

    #[test]
    fn columns_of_other_dimensions() {
        // 1-D: the same as 2-D points on a fixed x.
        let a = [0.0, 0.0, 0.0, 1.0, 2.0];
        let b = [0.0, 1.0, 2.0];
        assert_eq!(dtw_columns(&[&a], &[&b], None).unwrap().distance, 0.0);
        // 3-D, a constant offset of (1, 2, 2) (length 3): 3 + 2 * 3 * 2 = 15.
        let x = [0.0, 1.0, 2.0];
        let (x1, y1, z1) = ([1.0, 2.0, 3.0], [2.0; 3], [2.0; 3]);
        let r = dtw_columns(&[&x, &x, &x], &[&x1, &y1, &z1], None).unwrap();
        let offset = |i: usize| {
            let (dx, dy, dz) = (x1[i] - x[i], y1[i] - x[i], z1[i] - x[i]);
            (dx * dx + dy * dy + dz * dz).sqrt()
        };
        let diagonal = offset(0) + 2.0 * (offset(1) + offset(2));
        assert!(r.distance <= diagonal + 1e-12, "{r:?} vs {diagonal}");
        assert!(r.distance > 0.0);
        // Mismatched dimensions or ragged columns are refused.
        assert!(dtw_columns(&[&x], &[&x1, &y1], None).is_none());
        assert!(dtw_columns(&[&x, &a], &[&x1, &y1], None).is_none());
    }
}
