//! The small layers around the LSTM: embedding, dense (linear) layer, ReLU, and the softmax
//! the decoder's cross-entropies use, each with its analytic gradient (checked against
//! central finite differences in the tests). Row-major `rows x features` activations.

use crate::gemm::{Op, Real, gemm};

/// `y = x W + b`, `W` is `input x output`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear<T> {
    pub input: usize,
    pub output: usize,
    pub w: Vec<T>,
    pub b: Vec<T>,
}

/// The gradients of a [`Linear`] layer and of its input.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearGradients<T> {
    pub w: Vec<T>,
    pub b: Vec<T>,
    pub x: Vec<T>,
}

impl<T: Real> Linear<T> {
    /// A layer with every weight drawn from `init` (biases zero).
    pub fn new(input: usize, output: usize, mut init: impl FnMut() -> T) -> Self {
        Linear {
            input,
            output,
            w: (0..input * output).map(|_| init()).collect(),
            b: vec![T::ZERO; output],
        }
    }

    /// `rows x output` outputs of `rows x input` inputs.
    pub fn forward(&self, x: &[T], rows: usize) -> Vec<T> {
        let mut y = Vec::with_capacity(rows * self.output);
        for _ in 0..rows {
            y.extend_from_slice(&self.b);
        }
        gemm(
            Op::new(x, rows, self.input),
            Op::new(&self.w, self.input, self.output),
            T::ONE,
            &mut y,
        );
        y
    }

    /// Gradients from the outputs' gradient `dy`.
    pub fn backward(&self, x: &[T], dy: &[T], rows: usize) -> LinearGradients<T> {
        let mut w = vec![T::ZERO; self.w.len()];
        gemm(
            Op::new(x, rows, self.input).t(),
            Op::new(dy, rows, self.output),
            T::ZERO,
            &mut w,
        );
        let mut b = vec![T::ZERO; self.output];
        for r in 0..rows {
            for (bj, d) in b
                .iter_mut()
                .zip(&dy[r * self.output..(r + 1) * self.output])
            {
                *bj += *d;
            }
        }
        let mut dx = vec![T::ZERO; rows * self.input];
        gemm(
            Op::new(dy, rows, self.output),
            Op::new(&self.w, self.input, self.output).t(),
            T::ZERO,
            &mut dx,
        );
        LinearGradients { w, b, x: dx }
    }
}

/// `max(x, 0)` in place.
pub fn relu<T: Real>(x: &mut [T]) {
    for v in x {
        if *v < T::ZERO {
            *v = T::ZERO;
        }
    }
}

/// The gradient through [`relu`], given its output `y`: `dy` where `y > 0`, else 0.
pub fn relu_backward<T: Real>(y: &[T], dy: &mut [T]) {
    for (d, v) in dy.iter_mut().zip(y) {
        if *v <= T::ZERO {
            *d = T::ZERO;
        }
    }
}

/// A lookup table of `vocabulary x width` vectors.
#[derive(Debug, Clone, PartialEq)]
pub struct Embedding<T> {
    pub vocabulary: usize,
    pub width: usize,
    pub table: Vec<T>,
}

impl<T: Real> Embedding<T> {
    pub fn new(vocabulary: usize, width: usize, mut init: impl FnMut() -> T) -> Self {
        Embedding {
            vocabulary,
            width,
            table: (0..vocabulary * width).map(|_| init()).collect(),
        }
    }

    /// The vectors of `symbols`, one row each.
    pub fn forward(&self, symbols: &[u32]) -> Vec<T> {
        let mut out = Vec::with_capacity(symbols.len() * self.width);
        for &s in symbols {
            let s = s as usize;
            assert!(s < self.vocabulary, "symbol {s} outside the vocabulary");
            out.extend_from_slice(&self.table[s * self.width..(s + 1) * self.width]);
        }
        out
    }

    /// The table's gradient: each row's gradient added to its symbol's vector.
    pub fn backward(&self, symbols: &[u32], dy: &[T]) -> Vec<T> {
        let mut g = vec![T::ZERO; self.table.len()];
        for (r, &s) in symbols.iter().enumerate() {
            let s = s as usize;
            for (gj, d) in g[s * self.width..(s + 1) * self.width]
                .iter_mut()
                .zip(&dy[r * self.width..(r + 1) * self.width])
            {
                *gj += *d;
            }
        }
        g
    }
}

/// The softmax of a row written into `p`, and the row's `ln sum exp` (so that a class's
/// negative log-likelihood is `lse - row[class]` and its gradient `p - onehot`).
pub fn softmax_log_sum<T: Real>(row: &[T], p: &mut [T]) -> T {
    let max = row
        .iter()
        .copied()
        .fold(row[0], |m, v| if v > m { v } else { m });
    let mut sum = T::ZERO;
    for (pi, &v) in p.iter_mut().zip(row) {
        *pi = (v - max).exp();
        sum += *pi;
    }
    for pi in p.iter_mut() {
        *pi = *pi / sum;
    }
    sum.ln() + max
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_gradient, signed as noise};

    #[test]
    fn linear_and_relu_gradients_agree_with_finite_differences() {
        let (rows, input, hidden, classes) = (4, 3, 5, 6);
        let mut rnd = noise(11);
        let l1 = Linear::new(input, hidden, &mut rnd);
        let mut l1 = l1;
        l1.b = (0..hidden).map(|_| rnd()).collect();
        let l2 = Linear::new(hidden, classes, &mut rnd);
        let x: Vec<f64> = (0..rows * input).map(|_| rnd()).collect();
        let r: Vec<f64> = (0..rows * classes).map(|_| rnd()).collect();
        // loss(x, l1, l2) = <l2(relu(l1(x))), R>.
        let loss = |l1: &Linear<f64>, l2: &Linear<f64>, x: &[f64]| {
            let mut h = l1.forward(x, rows);
            relu(&mut h);
            let y = l2.forward(&h, rows);
            y.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>()
        };
        let mut h = l1.forward(&x, rows);
        relu(&mut h);
        let dy = r.clone();
        let g2 = l2.backward(&h, &dy, rows);
        let mut dh = g2.x.clone();
        relu_backward(&h, &mut dh);
        let g1 = l1.backward(&x, &dh, rows);
        assert_gradient("l2.w", &l2.w, &g2.w, 1e-6, |w| {
            loss(
                &l1,
                &Linear {
                    w: w.to_vec(),
                    ..l2.clone()
                },
                &x,
            )
        });
        assert_gradient("l2.b", &l2.b, &g2.b, 1e-6, |b| {
            loss(
                &l1,
                &Linear {
                    b: b.to_vec(),
                    ..l2.clone()
                },
                &x,
            )
        });
        assert_gradient("l1.w", &l1.w, &g1.w, 1e-6, |w| {
            loss(
                &Linear {
                    w: w.to_vec(),
                    ..l1.clone()
                },
                &l2,
                &x,
            )
        });
        assert_gradient("l1.b", &l1.b, &g1.b, 1e-6, |b| {
            loss(
                &Linear {
                    b: b.to_vec(),
                    ..l1.clone()
                },
                &l2,
                &x,
            )
        });
        assert_gradient("x", &x, &g1.x, 1e-6, |x| loss(&l1, &l2, x));
    }

    #[test]
    fn embedding_gradient_accumulates_per_symbol() {
        let mut rnd = noise(5);
        let e = Embedding::new(4, 3, &mut rnd);
        let symbols = [2u32, 0, 2, 3];
        let r: Vec<f64> = (0..symbols.len() * 3).map(|_| rnd()).collect();
        let loss = |table: &[f64]| {
            let e = Embedding {
                table: table.to_vec(),
                ..e.clone()
            };
            e.forward(&symbols)
                .iter()
                .zip(&r)
                .map(|(a, b)| a * b)
                .sum::<f64>()
        };
        let g = e.backward(&symbols, &r);
        assert_gradient("table", &e.table, &g, 1e-6, loss);
        assert!(
            g[3..6].iter().all(|v| *v == 0.0),
            "symbol 1 unused: no gradient"
        );
    }

    #[test]
    fn softmax_and_log_sum_have_their_defining_values() {
        let mut p = [0.0; 3];
        // Uniform over 3: ln sum exp = ln 3.
        let lse = softmax_log_sum(&[0.0, 0.0, 0.0], &mut p);
        assert!((lse - 3f64.ln()).abs() < 1e-12 && (p[1] - 1.0 / 3.0).abs() < 1e-12);
        // All mass on the first, stable at 1000.
        let lse = softmax_log_sum(&[1000.0, 0.0, 0.0], &mut p);
        assert!((lse - 1000.0).abs() < 1e-9 && p[0] > 1.0 - 1e-12 && p[1] < 1e-300);
    }
}
