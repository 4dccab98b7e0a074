//! One LSTM layer over a batch of sequences, forward and backward (backpropagation through
//! time) with analytic gradients; the encoder of CompILE is built from it. Checked against
//! central finite differences in the tests.
//!
//! Shapes (row-major): inputs `T x B x I` (step-major), hidden states `B x H` per step. The
//! four gates sit side by side in the `4H` columns, in the order input, forget, cell, output:
//! `z = x W_x + h_prev W_h + b`, `i, f, o = sigmoid(.)`, `g = tanh(.)`,
//! `c = f c_prev + i g`, `h = o tanh(c)`. The initial state is zero.
//!
//! An optional mask `m` (`B x T`, batch-major as CompILE keeps it) scales both states after
//! each step, `h_t = m_t h~_t`, `c_t = m_t c~_t`, the way CompILE's masked encoder removes what
//! earlier segments covered; the mask gets its gradient too (it depends on the boundaries).

use crate::gemm::{Op, Real, gemm};

/// The layer's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Lstm<T> {
    pub input: usize,
    pub hidden: usize,
    /// `I x 4H`.
    pub w_x: Vec<T>,
    /// `H x 4H`.
    pub w_h: Vec<T>,
    /// `4H`.
    pub b: Vec<T>,
}

/// What the forward pass keeps for the backward pass.
#[derive(Debug, Clone)]
pub struct Trace<T> {
    pub steps: usize,
    pub batch: usize,
    /// Hidden states `h_0 .. h_T` (`h_0 = 0`), each `B x H`.
    pub h: Vec<T>,
    /// Cell states `c_0 .. c_T`.
    pub c: Vec<T>,
    /// Gate activations per step, `B x 4H` (the bias is inside the projection).
    pub gates: Vec<T>,
    /// `tanh(c~_t)` per step, `B x H` (the backward pass needs it again).
    pub tanh_c: Vec<T>,
    /// The cell state before the mask, `c~_t`, per step (only kept with a mask).
    pub c_unmasked: Vec<T>,
    /// The mask, `B x T`.
    pub mask: Option<Vec<T>>,
}

impl<T> Trace<T> {
    /// The hidden state after step `t` (1-based; 0 is the initial state).
    pub fn h_at(&self, t: usize, hidden: usize) -> &[T] {
        let n = self.batch * hidden;
        &self.h[t * n..(t + 1) * n]
    }
}

/// Gradients of the parameters and of the inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients<T> {
    pub w_x: Vec<T>,
    pub w_h: Vec<T>,
    pub b: Vec<T>,
    /// `T x B x I`.
    pub x: Vec<T>,
    /// `B x T`, with a mask.
    pub mask: Option<Vec<T>>,
}

fn sigmoid<T: Real>(v: T) -> T {
    T::ONE / (T::ONE + (-v).exp())
}

/// The gradients of the recurrent part of a pass: the recurrent weights, the mask, and the
/// gate pre-activations `dz` (`T x B x 4H`), from which [`Lstm::projection_backward`] gives
/// the input weights', the bias's and the inputs' gradients.
#[derive(Debug, Clone, PartialEq)]
pub struct RecurrentGradients<T> {
    pub w_h: Vec<T>,
    pub mask: Option<Vec<T>>,
    pub dz: Vec<T>,
}

/// Gradients through [`Lstm::project`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectionGradients<T> {
    pub w_x: Vec<T>,
    pub b: Vec<T>,
    pub x: Vec<T>,
}

impl<T: Real> Lstm<T> {
    /// A layer with every weight drawn from `init` (a seeded generator).
    pub fn new(input: usize, hidden: usize, mut init: impl FnMut() -> T) -> Self {
        Lstm {
            input,
            hidden,
            w_x: (0..input * 4 * hidden).map(|_| init()).collect(),
            w_h: (0..hidden * 4 * hidden).map(|_| init()).collect(),
            b: (0..4 * hidden).map(|_| init()).collect(),
        }
    }

    /// The inputs' share of every gate, `x W_x + b`, for all `rows` (steps times batch) at
    /// once: one large product instead of one per step, and reusable by passes that share
    /// their inputs (CompILE's segments do).
    pub fn project(&self, x: &[T], rows: usize) -> Vec<T> {
        let g4 = 4 * self.hidden;
        assert_eq!(
            x.len(),
            rows * self.input,
            "inputs of {rows} x {}",
            self.input
        );
        let mut z = Vec::with_capacity(rows * g4);
        for _ in 0..rows {
            z.extend_from_slice(&self.b);
        }
        gemm(
            Op::new(x, rows, self.input),
            Op::new(&self.w_x, self.input, g4),
            T::ONE,
            &mut z,
        );
        z
    }

    /// The gradients through [`project`](Self::project) from the pre-activations' gradient.
    pub fn projection_backward(&self, x: &[T], dz: &[T], rows: usize) -> ProjectionGradients<T> {
        let g4 = 4 * self.hidden;
        let dzm = Op::new(dz, rows, g4);
        let mut w_x = vec![T::ZERO; self.w_x.len()];
        gemm(Op::new(x, rows, self.input).t(), dzm, T::ZERO, &mut w_x);
        let mut b = vec![T::ZERO; g4];
        for row in dz.chunks(g4) {
            for (bj, d) in b.iter_mut().zip(row) {
                *bj += *d;
            }
        }
        let mut dx = vec![T::ZERO; rows * self.input];
        gemm(
            dzm,
            Op::new(&self.w_x, self.input, g4).t(),
            T::ZERO,
            &mut dx,
        );
        ProjectionGradients { w_x, b, x: dx }
    }

    /// Runs the layer over `x` (`steps x batch x input`), with an optional `batch x steps`
    /// mask.
    pub fn forward(&self, x: &[T], steps: usize, batch: usize, mask: Option<&[T]>) -> Trace<T> {
        self.forward_projected(&self.project(x, steps * batch), steps, batch, mask)
    }

    /// [`forward`](Self::forward) from the inputs' projection ([`project`](Self::project)).
    pub fn forward_projected(
        &self,
        projected: &[T],
        steps: usize,
        batch: usize,
        mask: Option<&[T]>,
    ) -> Trace<T> {
        let h_n = self.hidden;
        let g4 = 4 * h_n;
        assert_eq!(
            projected.len(),
            steps * batch * g4,
            "projections of {steps} x {batch} x {g4}"
        );
        if let Some(m) = mask {
            assert_eq!(m.len(), batch * steps, "mask of {batch} x {steps}");
        }
        let bh = batch * h_n;
        let mut h = vec![T::ZERO; (steps + 1) * bh];
        let mut c = vec![T::ZERO; (steps + 1) * bh];
        let mut gates = projected.to_vec();
        let mut tanh_c = vec![T::ZERO; steps * bh];
        let mut c_unmasked = vec![T::ZERO; if mask.is_some() { steps * bh } else { 0 }];
        let mut scratch = vec![T::ZERO; h_n];
        for t in 0..steps {
            let z = &mut gates[t * batch * g4..(t + 1) * batch * g4];
            let (h_prev, h_rest) = h.split_at_mut((t + 1) * bh);
            let h_prev = &h_prev[t * bh..];
            gemm(
                Op::new(h_prev, batch, h_n),
                Op::new(&self.w_h, h_n, g4),
                T::ONE,
                z,
            );
            let (c_prev, c_rest) = c.split_at_mut((t + 1) * bh);
            let c_prev = &c_prev[t * bh..];
            let (h_new, c_new) = (&mut h_rest[..bh], &mut c_rest[..bh]);
            let tanh_t = &mut tanh_c[t * bh..(t + 1) * bh];
            for r in 0..batch {
                let (zi, rest) = z[r * g4..(r + 1) * g4].split_at_mut(h_n);
                let (zf, rest) = rest.split_at_mut(h_n);
                let (zg, zo) = rest.split_at_mut(h_n);
                // Simple loops over contiguous gates, so that they vectorise.
                for gate in [&mut *zi, &mut *zf, &mut *zo] {
                    for v in gate.iter_mut() {
                        *v = sigmoid(*v);
                    }
                }
                for v in zg.iter_mut() {
                    *v = v.tanh();
                }
                let row = r * h_n..(r + 1) * h_n;
                let mv = mask.map_or(T::ONE, |m| m[r * steps + t]);
                let (cp, cn, hn, tc) = (
                    &c_prev[row.clone()],
                    &mut c_new[row.clone()],
                    &mut h_new[row.clone()],
                    &mut tanh_t[row.clone()],
                );
                // The cell state before the mask is kept for the backward pass when there is
                // a mask; without one it goes to a scratch row.
                let cu = if mask.is_some() {
                    &mut c_unmasked[t * bh + row.start..t * bh + row.end]
                } else {
                    &mut scratch[..]
                };
                for j in 0..h_n {
                    let cv = zf[j] * cp[j] + zi[j] * zg[j];
                    let th = cv.tanh();
                    cu[j] = cv;
                    tc[j] = th;
                    cn[j] = mv * cv;
                    hn[j] = mv * zo[j] * th;
                }
            }
        }
        Trace {
            steps,
            batch,
            h,
            c,
            gates,
            tanh_c,
            c_unmasked,
            mask: mask.map(<[T]>::to_vec),
        }
    }

    /// Backpropagation through time: `dh` is the loss's gradient with respect to each step's
    /// output `h_1 .. h_T` (`T x B x H`).
    pub fn backward(&self, x: &[T], trace: &Trace<T>, dh: &[T]) -> Gradients<T> {
        let rec = self.backward_recurrent(trace, dh);
        let proj = self.projection_backward(x, &rec.dz, trace.steps * trace.batch);
        Gradients {
            w_x: proj.w_x,
            w_h: rec.w_h,
            b: proj.b,
            x: proj.x,
            mask: rec.mask,
        }
    }

    /// The recurrent half of [`backward`](Self::backward): everything but the input
    /// projection's gradients, which the caller may sum over passes first.
    pub fn backward_recurrent(&self, trace: &Trace<T>, dh: &[T]) -> RecurrentGradients<T> {
        let h_n = self.hidden;
        let (steps, batch) = (trace.steps, trace.batch);
        let bh = batch * h_n;
        let g4 = 4 * h_n;
        assert_eq!(
            dh.len(),
            steps * bh,
            "output gradients of {steps} x {batch} x {h_n}"
        );
        let mut mask_grad = trace.mask.as_ref().map(|m| vec![T::ZERO; m.len()]);
        let mut dh_next = vec![T::ZERO; bh];
        let mut dc_next = vec![T::ZERO; bh];
        let mut dz_all = vec![T::ZERO; steps * batch * g4];
        let mut d_h = vec![T::ZERO; h_n];
        let mut d_c_out = vec![T::ZERO; h_n];
        for t in (0..steps).rev() {
            let gates = &trace.gates[t * batch * g4..(t + 1) * batch * g4];
            let c_prev = &trace.c[t * bh..(t + 1) * bh];
            let tanh_c = &trace.tanh_c[t * bh..(t + 1) * bh];
            let dz = &mut dz_all[t * batch * g4..(t + 1) * batch * g4];
            for r in 0..batch {
                let row = r * h_n..(r + 1) * h_n;
                let gr = &gates[r * g4..(r + 1) * g4];
                let (ig, fg, gg, og) = (
                    &gr[..h_n],
                    &gr[h_n..2 * h_n],
                    &gr[2 * h_n..3 * h_n],
                    &gr[3 * h_n..],
                );
                let tc = &tanh_c[row.clone()];
                let dht = &dh[t * bh + row.start..t * bh + row.end];
                for j in 0..h_n {
                    d_h[j] = dht[j] + dh_next[row.start + j];
                    d_c_out[j] = dc_next[row.start + j];
                }
                // Through the mask: the step's outputs were scaled by it.
                if let (Some(m), Some(dm)) = (trace.mask.as_deref(), mask_grad.as_mut()) {
                    let mv = m[r * steps + t];
                    let cu = &trace.c_unmasked[t * bh + row.start..t * bh + row.end];
                    let mut acc = T::ZERO;
                    for j in 0..h_n {
                        acc += d_h[j] * og[j] * tc[j] + d_c_out[j] * cu[j];
                        d_h[j] = d_h[j] * mv;
                        d_c_out[j] = d_c_out[j] * mv;
                    }
                    dm[r * steps + t] += acc;
                }
                let cp = &c_prev[row.clone()];
                let dcn = &mut dc_next[row.clone()];
                let dzr = &mut dz[r * g4..(r + 1) * g4];
                let (dzi, rest) = dzr.split_at_mut(h_n);
                let (dzf, rest) = rest.split_at_mut(h_n);
                let (dzg, dzo) = rest.split_at_mut(h_n);
                for j in 0..h_n {
                    let d_o = d_h[j] * tc[j];
                    let d_c = d_h[j] * og[j] * (T::ONE - tc[j] * tc[j]) + d_c_out[j];
                    dcn[j] = d_c * fg[j];
                    dzi[j] = d_c * gg[j] * ig[j] * (T::ONE - ig[j]);
                    dzf[j] = d_c * cp[j] * fg[j] * (T::ONE - fg[j]);
                    dzg[j] = d_c * ig[j] * (T::ONE - gg[j] * gg[j]);
                    dzo[j] = d_o * og[j] * (T::ONE - og[j]);
                }
            }
            gemm(
                Op::new(dz, batch, g4),
                Op::new(&self.w_h, h_n, g4).t(),
                T::ZERO,
                &mut dh_next,
            );
        }
        // The recurrent weights' gradient in one product over all steps: h_0 .. h_{T-1} are
        // stored contiguously.
        let mut w_h = vec![T::ZERO; self.w_h.len()];
        gemm(
            Op::new(&trace.h[..steps * bh], steps * batch, h_n).t(),
            Op::new(&dz_all, steps * batch, g4),
            T::ZERO,
            &mut w_h,
        );
        RecurrentGradients {
            w_h,
            mask: mask_grad,
            dz: dz_all,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_gradient, signed as noise};

    /// The test loss: sum over steps of <h_t, R_t>.
    fn loss(l: &Lstm<f64>, x: &[f64], r: &[f64], steps: usize, batch: usize) -> f64 {
        masked_loss(l, x, r, steps, batch, None)
    }

    fn masked_loss(
        l: &Lstm<f64>,
        x: &[f64],
        r: &[f64],
        steps: usize,
        batch: usize,
        mask: Option<&[f64]>,
    ) -> f64 {
        let tr = l.forward(x, steps, batch, mask);
        let bh = batch * l.hidden;
        (0..steps)
            .map(|t| {
                tr.h_at(t + 1, l.hidden)
                    .iter()
                    .zip(&r[t * bh..(t + 1) * bh])
                    .map(|(h, w)| h * w)
                    .sum::<f64>()
            })
            .sum()
    }

    #[test]
    fn gradients_agree_with_central_finite_differences() {
        let (input, hidden, batch, steps) = (3, 4, 2, 5);
        let mut rnd = noise(7);
        let l = Lstm::new(input, hidden, || 0.8 * rnd());
        let x: Vec<f64> = (0..steps * batch * input).map(|_| rnd()).collect();
        let r: Vec<f64> = (0..steps * batch * hidden).map(|_| rnd()).collect();
        let tr = l.forward(&x, steps, batch, None);
        let g = l.backward(&x, &tr, &r);
        let f = |m: &Lstm<f64>, x: &[f64]| loss(m, x, &r, steps, batch);
        let with = |set: &dyn Fn(&mut Lstm<f64>)| {
            let mut m = l.clone();
            set(&mut m);
            m
        };
        assert_gradient("w_x", &l.w_x, &g.w_x, 1e-6, |w| {
            f(&with(&|m| m.w_x = w.to_vec()), &x)
        });
        assert_gradient("w_h", &l.w_h, &g.w_h, 1e-6, |w| {
            f(&with(&|m| m.w_h = w.to_vec()), &x)
        });
        assert_gradient("b", &l.b, &g.b, 1e-6, |b| {
            f(&with(&|m| m.b = b.to_vec()), &x)
        });
        assert_gradient("x", &x, &g.x, 1e-6, |x| f(&l, x));
        assert!(
            g.w_h.iter().any(|v| v.abs() > 1e-3),
            "non-trivial gradients"
        );
    }

    #[test]
    fn masked_gradients_agree_with_finite_differences_mask_included() {
        let (input, hidden, batch, steps) = (2, 3, 2, 4);
        let mut rnd = noise(21);
        let l = Lstm::new(input, hidden, || 0.8 * rnd());
        let x: Vec<f64> = (0..steps * batch * input).map(|_| rnd()).collect();
        let r: Vec<f64> = (0..steps * batch * hidden).map(|_| rnd()).collect();
        // Soft masks in (0, 1), as CompILE's products of cumulative sums are.
        let mask: Vec<f64> = (0..batch * steps).map(|_| 0.5 + 0.45 * rnd()).collect();
        let tr = l.forward(&x, steps, batch, Some(&mask));
        let g = l.backward(&x, &tr, &r);
        let f = |m: &Lstm<f64>, x: &[f64], mask: &[f64]| {
            masked_loss(m, x, &r, steps, batch, Some(mask))
        };
        let dm = g.mask.as_ref().unwrap();
        assert_gradient("mask", &mask, dm, 1e-6, |m| f(&l, &x, m));
        assert_gradient("w_h", &l.w_h, &g.w_h, 1e-6, |w| {
            let mut m = l.clone();
            m.w_h = w.to_vec();
            f(&m, &x, &mask)
        });
        assert_gradient("x", &x, &g.x, 1e-6, |x| f(&l, x, &mask));
        // A zero mask at a step cuts the sequence: that step's state is zero.
        let mut cut = vec![1.0; batch * steps];
        cut[1] = 0.0; // row 0, step 1
        let trc = l.forward(&x, steps, batch, Some(&cut));
        assert!(trc.h_at(2, hidden)[..hidden].iter().all(|v| *v == 0.0));
        assert!(trc.h_at(2, hidden)[hidden..].iter().any(|v| *v != 0.0));
    }

    #[test]
    fn a_batch_is_its_rows_run_alone() {
        let (input, hidden, steps) = (2, 3, 4);
        let mut rnd = noise(3);
        let l = Lstm::new(input, hidden, &mut rnd);
        let x: Vec<f64> = (0..steps * 2 * input).map(|_| rnd()).collect();
        let both = l.forward(&x, steps, 2, None);
        let second: Vec<f64> = (0..steps)
            .flat_map(|t| x[(t * 2 + 1) * input..(t * 2 + 2) * input].to_vec())
            .collect();
        let alone = l.forward(&second, steps, 1, None);
        for t in 1..=steps {
            assert_eq!(&both.h_at(t, hidden)[hidden..], alone.h_at(t, hidden));
        }
    }
}
