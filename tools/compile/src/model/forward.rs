//! The forward pass, segment by segment as the authors' `CompILE.forward`: encode the
//! embedded sequence under the mask left by the earlier segments, place the segment's boundary
//! (Gumbel-softmax in training, argmax in evaluation; the last segment ends at the sequence's
//! end marker), read the latent from the encoding just before the boundary, decode it, and
//! narrow the mask for the next segment. Everything the backward pass needs is kept.
//!
//! Layouts: the LSTM works step-major (`steps x rows x hidden`); boundaries, masks and
//! segment weights are batch-major (`rows x steps`), as the authors keep them.

use super::{Batch, CompIle, Embed, Inputs, Latent, Noise};
use crate::distributions::{NEG_INF, gaussian_sample, gumbel_softmax, log_cumsum};
use crate::gemm::Real;
use crate::layers::relu;
use crate::lstm::Trace;

/// Training samples the boundaries and latents with the given noise; evaluation takes the
/// argmax boundary and the latent's mean.
#[derive(Debug, Clone, Copy)]
pub enum Mode<'a, T> {
    Train(&'a Noise<T>),
    Eval,
}

/// One segment's share of a pass.
#[derive(Debug, Clone)]
pub struct SegmentPass<T> {
    pub trace: Trace<T>,
    /// The boundary head's hidden layer after ReLU, `steps*rows x hidden` (not for the last
    /// segment).
    pub head_b: Vec<T>,
    /// Boundary logits, `rows x steps` (not for the last segment).
    pub logits_b: Vec<T>,
    /// The boundary sample (soft in training, one-hot in evaluation), `rows x steps`.
    pub b: Vec<T>,
    pub readout: Vec<T>,
    pub head_z: Vec<T>,
    /// `rows x 2 latent`: mean, then log-variance.
    pub logits_z: Vec<T>,
    pub z: Vec<T>,
    pub decode_hidden: Vec<T>,
    /// The decoder's output, `rows x output width`, the same for every step of the segment.
    pub prediction: Vec<T>,
    /// The mask for the next segment, `exp(sum of log cumsums)` (not after the last).
    pub mask: Option<Vec<T>>,
}

/// A whole forward pass.
#[derive(Debug, Clone)]
pub struct Pass<T> {
    pub rows: usize,
    pub steps: usize,
    pub training: bool,
    /// The embedded inputs, `steps x rows x hidden`.
    pub x: Vec<T>,
    /// Their projection into the LSTM's gates, shared by every segment's pass.
    pub projected: Vec<T>,
    pub segments: Vec<SegmentPass<T>>,
}

/// `rows x steps` from `steps x rows`.
pub(crate) fn to_batch_major<T: Copy>(v: &[T], rows: usize, steps: usize) -> Vec<T> {
    let mut out = Vec::with_capacity(v.len());
    for r in 0..rows {
        for t in 0..steps {
            out.push(v[t * rows + r]);
        }
    }
    out
}

/// `steps x rows` from `rows x steps`.
pub(crate) fn to_step_major<T: Copy>(v: &[T], rows: usize, steps: usize) -> Vec<T> {
    to_batch_major(v, steps, rows)
}

/// `steps x rows x width` features from `rows x steps x width`.
pub(crate) fn step_major_features<T: Copy>(
    f: &[T],
    rows: usize,
    steps: usize,
    width: usize,
) -> Vec<T> {
    let mut out = Vec::with_capacity(f.len());
    for t in 0..steps {
        for r in 0..rows {
            let at = (r * steps + t) * width;
            out.extend_from_slice(&f[at..at + width]);
        }
    }
    out
}

/// The latent head's output split into mean and log-variance, `rows x latent` each.
pub(crate) fn split_latent<T: Copy>(logits_z: &[T], latent: usize) -> (Vec<T>, Vec<T>) {
    let mut mu = Vec::with_capacity(logits_z.len() / 2);
    let mut lv = Vec::with_capacity(logits_z.len() / 2);
    for row in logits_z.chunks(2 * latent) {
        mu.extend_from_slice(&row[..latent]);
        lv.extend_from_slice(&row[latent..]);
    }
    (mu, lv)
}

/// The index of the largest value (the first of equals).
pub(crate) fn argmax<T: Real>(row: &[T]) -> usize {
    let mut best = 0;
    for (k, v) in row.iter().enumerate() {
        if *v > row[best] {
            best = k;
        }
    }
    best
}

impl<T: Real> CompIle<T> {
    /// The embedded inputs, step-major.
    fn embed(&self, batch: &Batch<T>) -> Vec<T> {
        let (rows, steps) = (batch.rows, batch.steps);
        match (&self.embed, &batch.inputs) {
            (Embed::Tokens(e), Inputs::Tokens(symbols)) => {
                e.forward(&to_step_major(symbols, rows, steps))
            }
            (Embed::Features(l), Inputs::Features(f)) => {
                l.forward(&step_major_features(f, rows, steps, l.input), rows * steps)
            }
            _ => panic!("inputs do not match the model's encoding (Batch::check says so)"),
        }
    }

    /// A segment's latent from the latent head's output.
    fn latent_sample(&self, logits_z: &[T], mode: Mode<T>, seg: usize) -> Vec<T> {
        let l = self.config.latent;
        match (self.config.latent_dist, mode) {
            (Latent::Gaussian, Mode::Train(noise)) => {
                let (mu, log_var) = split_latent(logits_z, l);
                gaussian_sample(&mu, &log_var, &noise.latent[seg])
            }
            (Latent::Gaussian, Mode::Eval) => split_latent(logits_z, l).0,
            (Latent::Concrete { temp }, Mode::Train(noise)) => {
                gumbel_softmax(logits_z, &noise.latent[seg], l, T::from_f64(temp))
            }
            (Latent::Concrete { .. }, Mode::Eval) => {
                let mut z = vec![T::ZERO; logits_z.len()];
                for (r, row) in logits_z.chunks(l).enumerate() {
                    z[r * l + argmax(row)] = T::ONE;
                }
                z
            }
        }
    }

    /// Runs the model over `batch` (checked with [`Batch::check`] beforehand).
    pub fn forward(&self, batch: &Batch<T>, mode: Mode<T>) -> Pass<T> {
        let cfg = &self.config;
        let (rows, steps, h) = (batch.rows, batch.steps, cfg.hidden);
        let x = self.embed(batch);
        let projected = self.lstm.project(&x, steps * rows);
        let mut segments: Vec<SegmentPass<T>> = Vec::with_capacity(cfg.segments);
        let mut log_mask = vec![T::ZERO; rows * steps];
        for seg in 0..cfg.segments {
            let last = seg + 1 == cfg.segments;
            let prev_mask = segments.last().and_then(|s| s.mask.as_deref());
            let trace = self
                .lstm
                .forward_projected(&projected, steps, rows, prev_mask);
            let enc = &trace.h[rows * h..];
            let (head_b, logits_b, b) = if last {
                let mut b = vec![T::ZERO; rows * steps];
                for (r, &len) in batch.lengths.iter().enumerate() {
                    b[r * steps + len - 1] = T::ONE;
                }
                (Vec::new(), Vec::new(), b)
            } else {
                let mut hb = self.head_b1.forward(enc, steps * rows);
                relu(&mut hb);
                let mut logits =
                    to_batch_major(&self.head_b2.forward(&hb, steps * rows), rows, steps);
                for (r, &len) in batch.lengths.iter().enumerate() {
                    logits[r * steps] = T::from_f64(NEG_INF);
                    if cfg.mask_padding {
                        for l in &mut logits[r * steps + len..(r + 1) * steps] {
                            *l = T::from_f64(NEG_INF);
                        }
                    }
                }
                let b = match mode {
                    Mode::Train(noise) => {
                        gumbel_softmax(&logits, &noise.gumbel[seg], steps, T::from_f64(cfg.temp_b))
                    }
                    Mode::Eval => {
                        let mut b = vec![T::ZERO; rows * steps];
                        for (r, row) in logits.chunks(steps).enumerate() {
                            b[r * steps + argmax(row)] = T::ONE;
                        }
                        b
                    }
                };
                (hb, logits, b)
            };
            // The latent reads the encoding one step before the boundary.
            let mut readout = vec![T::ZERO; rows * h];
            for t in 0..steps - 1 {
                for r in 0..rows {
                    let w = b[r * steps + t + 1];
                    let e = &enc[(t * rows + r) * h..(t * rows + r + 1) * h];
                    for (o, v) in readout[r * h..(r + 1) * h].iter_mut().zip(e) {
                        *o += w * *v;
                    }
                }
            }
            let mut head_z = self.head_z1.forward(&readout, rows);
            relu(&mut head_z);
            let logits_z = self.head_z2.forward(&head_z, rows);
            let z = self.latent_sample(&logits_z, mode, seg);
            let mut decode_hidden = self.decode1.forward(&z, rows);
            relu(&mut decode_hidden);
            let prediction = self.decode2.forward(&decode_hidden, rows);
            let mask = (!last).then(|| {
                for (acc, v) in log_mask.iter_mut().zip(log_cumsum(&b, steps)) {
                    *acc += v;
                }
                log_mask.iter().map(|v| v.exp()).collect()
            });
            segments.push(SegmentPass {
                trace,
                head_b,
                logits_b,
                b,
                readout,
                head_z,
                logits_z,
                z,
                decode_hidden,
                prediction,
                mask,
            });
        }
        Pass {
            rows,
            steps,
            training: matches!(mode, Mode::Train(_)),
            x,
            projected,
            segments,
        }
    }
}
