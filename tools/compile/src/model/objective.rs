//! The training objective of the authors' `get_losses`, with the paper's language term, and
//! its gradient by hand (reverse mode through the whole pass, checked against finite
//! differences in the tests).
//!
//! Per segment `i`, each step `t` (but the padded width's last column, the end marker of the
//! longest sequence, as the authors leave it out) is weighted by the soft segment membership
//! `(1 - cumsum(b_i))_t * mask_{i-1, t}` and costs the reconstruction of the step from the
//! segment's prediction (plus the language cluster's cross-entropy times its weight); the sum
//! over steps is averaged over sequences and summed over segments. Added: `beta_z` times the
//! latents' KL against N(0, I), and `beta_b` times M times the first boundary's KL against the
//! normalised Poisson(rate) prior over its position (first position left out), or, with
//! [`super::LengthPrior::Every`], every sampled boundary's KL against its own prior.

use super::forward::{Pass, split_latent, step_major_features, to_step_major};
use super::{Batch, CompIle, Embed, Inputs, Latent, Reconstruction, Targets};
use crate::distributions::{
    gumbel_softmax_backward, kl_categorical, kl_gaussian, log_cumsum_backward, poisson_log_prior,
    softmax,
};
use crate::gemm::Real;
use crate::layers::{Linear, LinearGradients, relu_backward, softmax_log_sum};

/// The loss and its parts, each averaged over the batch's sequences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Losses {
    /// What the optimiser minimises.
    pub total: f64,
    /// Negative log-likelihood (tokens) or squared error (continuous) of the reconstruction,
    /// weighted by segment membership: the authors' `nll`.
    pub reconstruction: f64,
    /// Cross-entropy of the language clusters (before its weight), 0 without the term.
    pub language: f64,
    pub kl_z: f64,
    pub kl_b: f64,
}

/// A segment's soft membership and its factors.
struct SegmentWeights<'p, T> {
    weights: Vec<T>,
    /// `1 - cumsum(b)`.
    remaining: Vec<T>,
    previous_mask: Option<&'p [T]>,
}

impl<T: Real> CompIle<T> {
    /// Each sequence's soft membership of segment `seg` (`rows x steps`): `(1 - cumsum b) *
    /// previous mask`, with its first factor (which the gradient needs) and the mask.
    fn segment_weights<'p>(&self, pass: &'p Pass<T>, seg: usize) -> SegmentWeights<'p, T> {
        let s = pass.steps;
        let mut weights = Vec::with_capacity(pass.rows * s);
        let mut remaining = Vec::with_capacity(pass.rows * s);
        let b = &pass.segments[seg].b;
        let previous_mask = seg
            .checked_sub(1)
            .and_then(|p| pass.segments[p].mask.as_deref());
        for r in 0..pass.rows {
            let mut cum = T::ZERO;
            for t in 0..s {
                cum += b[r * s + t];
                let m = previous_mask.map_or(T::ONE, |m| m[r * s + t]);
                remaining.push(T::ONE - cum);
                weights.push((T::ONE - cum) * m);
            }
        }
        SegmentWeights {
            weights,
            remaining,
            previous_mask,
        }
    }

    /// The costs of step `t` of sequence `r` under the prediction `pred`: (reconstruction,
    /// language cross-entropy). With `grad = Some((g, scale))`, adds `scale` times the
    /// gradient of `reconstruction + weight * language` with respect to `pred` into `g`.
    fn step_costs(
        &self,
        batch: &Batch<T>,
        r: usize,
        t: usize,
        pred: &[T],
        scratch: &mut [T],
        grad: Option<(&mut [T], T)>,
    ) -> (T, T) {
        let at = r * batch.steps + t;
        let rec_width = self.config.reconstruction.width();
        let mut grad = grad;
        let rec = match (&batch.targets, self.config.reconstruction) {
            (Targets::Tokens(tokens), Reconstruction::Tokens { classes }) => {
                let target = tokens[at] as usize;
                let lse = softmax_log_sum(&pred[..classes], &mut scratch[..classes]);
                if let Some((g, scale)) = grad.as_mut() {
                    for k in 0..classes {
                        let one = if k == target { T::ONE } else { T::ZERO };
                        g[k] += *scale * (scratch[k] - one);
                    }
                }
                lse - pred[target]
            }
            (
                Targets::Continuous { actions, states },
                Reconstruction::Continuous {
                    actions: a,
                    states: s,
                    beta_s,
                },
            ) => {
                let beta_s = T::from_f64(beta_s);
                let two = T::from_f64(2.0);
                let mut cost = T::ZERO;
                for k in 0..a {
                    let d = pred[k] - actions[at * a + k];
                    cost += d * d;
                    if let Some((g, scale)) = grad.as_mut() {
                        g[k] += *scale * two * d;
                    }
                }
                for k in 0..s {
                    let d = pred[a + k] - states[at * s + k];
                    cost += beta_s * d * d;
                    if let Some((g, scale)) = grad.as_mut() {
                        g[a + k] += *scale * two * beta_s * d;
                    }
                }
                cost
            }
            _ => panic!("targets do not match the model's reconstruction (Batch::check)"),
        };
        let lang = match (&batch.labels, self.config.language) {
            (Some(labels), Some(language)) => {
                let n = language.clusters;
                let label = labels[at] as usize;
                let logits = &pred[rec_width..rec_width + n];
                let lse = softmax_log_sum(logits, &mut scratch[..n]);
                if let Some((g, scale)) = grad.as_mut() {
                    let s = *scale * T::from_f64(language.weight);
                    for k in 0..n {
                        let one = if k == label { T::ONE } else { T::ZERO };
                        g[rec_width + k] += s * (scratch[k] - one);
                    }
                }
                lse - logits[label]
            }
            _ => T::ZERO,
        };
        (rec, lang)
    }

    /// A boundary's KL against a Poisson(rate) prior over its position, summed over
    /// sequences, and its gradient in that segment's boundary logits.
    fn boundary_kl(&self, pass: &Pass<T>, seg: usize, rate: f64) -> (f64, Vec<T>) {
        let s = pass.steps;
        let logits = &pass.segments[seg].logits_b;
        let p = softmax(logits, s);
        let prior: Vec<T> = poisson_log_prior(s, rate)
            .into_iter()
            .map(T::from_f64)
            .collect();
        let mut total = 0.0;
        let mut dp = vec![T::ZERO; p.len()];
        for r in 0..pass.rows {
            let row = &p[r * s + 1..(r + 1) * s];
            let (kl, g) = kl_categorical(row, &prior[1..], s - 1);
            total += kl[0].to_f64();
            dp[r * s + 1..(r + 1) * s].copy_from_slice(&g);
        }
        (total, gumbel_softmax_backward(&p, &dp, s, T::ONE))
    }

    /// The loss of a pass (training or evaluation).
    pub fn losses(&self, batch: &Batch<T>, pass: &Pass<T>) -> Losses {
        let cfg = &self.config;
        let (rows, steps) = (pass.rows, pass.steps);
        let mut scratch = vec![T::ZERO; cfg.output_width()];
        let (mut rec, mut lang, mut kl_z) = (0.0, 0.0, 0.0);
        let width = cfg.output_width();
        for (seg, sp) in pass.segments.iter().enumerate() {
            let w = self.segment_weights(pass, seg).weights;
            for r in 0..rows {
                let pred = &sp.prediction[r * width..(r + 1) * width];
                for t in 0..steps - 1 {
                    let (c, l) = self.step_costs(batch, r, t, pred, &mut scratch, None);
                    rec += (w[r * steps + t] * c).to_f64();
                    lang += (w[r * steps + t] * l).to_f64();
                }
            }
            kl_z += self.latent_kl(sp).0.iter().map(|v| v.to_f64()).sum::<f64>();
        }
        let kl_b = cfg
            .boundary_priors()
            .into_iter()
            .map(|p| p.weight * self.boundary_kl(pass, p.segment, p.rate).0)
            .sum();
        self.assemble(rows, rec, lang, kl_z, kl_b)
    }

    /// The losses from their sums over the batch's `rows` sequences.
    fn assemble(&self, rows: usize, rec: f64, lang: f64, kl_z: f64, kl_b: f64) -> Losses {
        let cfg = &self.config;
        let n = rows as f64;
        let (rec, lang, kl_z, kl_b) = (rec / n, lang / n, kl_z / n, kl_b / n);
        Losses {
            total: rec
                + cfg.language.map_or(0.0, |l| l.weight) * lang
                + cfg.beta_z * kl_z
                + cfg.beta_b * kl_b,
            reconstruction: rec,
            language: lang,
            kl_z,
            kl_b,
        }
    }

    /// The KL of a segment's latents against their prior, per sequence, and its gradient in
    /// the latent head's output (`rows x latent_logits`). Concrete latents: the authors'
    /// `kl_categorical_uniform` (the constant ln K left out).
    fn latent_kl(&self, sp: &super::forward::SegmentPass<T>) -> (Vec<T>, Vec<T>) {
        let l = self.config.latent;
        match self.config.latent_dist {
            Latent::Gaussian => {
                let (mu, lv) = split_latent(&sp.logits_z, l);
                let (kl, d_mu, d_lv) = kl_gaussian(&mu, &lv, l);
                let mut d = Vec::with_capacity(sp.logits_z.len());
                for (m, v) in d_mu.chunks(l).zip(d_lv.chunks(l)) {
                    d.extend_from_slice(m);
                    d.extend_from_slice(v);
                }
                (kl, d)
            }
            Latent::Concrete { .. } => {
                let p = softmax(&sp.logits_z, l);
                let zero = vec![T::ZERO; l];
                let (kl, dp) = kl_categorical(&p, &zero, l);
                (kl, gumbel_softmax_backward(&p, &dp, l, T::ONE))
            }
        }
    }

    /// The loss of a training pass and its gradient with respect to every parameter.
    pub fn gradients(&self, batch: &Batch<T>, pass: &Pass<T>) -> (Losses, CompIle<T>) {
        assert!(pass.training, "gradients of a training pass");
        let cfg = &self.config;
        let (rows, steps, h, l) = (pass.rows, pass.steps, cfg.hidden, cfg.latent);
        let m = cfg.segments;
        let width = cfg.output_width();
        let inv_rows = T::from_f64(1.0 / rows as f64);
        let priors = cfg.boundary_priors();
        let mut g = self.zeros_like();
        let mut dz_sum = vec![T::ZERO; pass.projected.len()];
        // The gradient of each mask (after segment k), filled by the later segments.
        let mut d_mask: Vec<Vec<T>> = (0..m.saturating_sub(1))
            .map(|_| vec![T::ZERO; rows * steps])
            .collect();
        // Running sum over k >= seg of the gradients of the masks' logs.
        let mut d_log_mask_sum = vec![T::ZERO; rows * steps];
        let mut scratch = vec![T::ZERO; width];
        // The loss's sums, gathered on the way (`losses` gives the same).
        let (mut rec, mut lang, mut kl_z, mut kl_b) = (0.0, 0.0, 0.0, 0.0);
        for seg in (0..m).rev() {
            let sp = &pass.segments[seg];
            let last = seg + 1 == m;
            let sw = self.segment_weights(pass, seg);
            let w = &sw.weights;
            // The reconstruction: the prediction's gradient and each weight's.
            let mut d_pred = vec![T::ZERO; rows * width];
            let mut d_w = vec![T::ZERO; rows * steps];
            let lang_weight = T::from_f64(cfg.language.map_or(0.0, |l| l.weight));
            for r in 0..rows {
                let pred = &sp.prediction[r * width..(r + 1) * width];
                for t in 0..steps - 1 {
                    let k = r * steps + t;
                    let (c, lg) = self.step_costs(
                        batch,
                        r,
                        t,
                        pred,
                        &mut scratch,
                        Some((&mut d_pred[r * width..(r + 1) * width], w[k] * inv_rows)),
                    );
                    d_w[k] = (c + lang_weight * lg) * inv_rows;
                    rec += (w[k] * c).to_f64();
                    lang += (w[k] * lg).to_f64();
                }
            }
            // Decoder, then the latent's sample and KL, then the latent head.
            let d2 = self.decode2.backward(&sp.decode_hidden, &d_pred, rows);
            accumulate(&mut g.decode2, &d2);
            let mut d_hidden = d2.x;
            relu_backward(&sp.decode_hidden, &mut d_hidden);
            let d1 = self.decode1.backward(&sp.z, &d_hidden, rows);
            accumulate(&mut g.decode1, &d1);
            let (kl, kl_grad) = self.latent_kl(sp);
            kl_z += kl.iter().map(|v| v.to_f64()).sum::<f64>();
            let beta_z = T::from_f64(cfg.beta_z) * inv_rows;
            let mut d_logits_z: Vec<T> = match cfg.latent_dist {
                Latent::Gaussian => {
                    let (mu, _) = split_latent(&sp.logits_z, l);
                    let half = T::from_f64(0.5);
                    let mut d = vec![T::ZERO; rows * 2 * l];
                    for r in 0..rows {
                        for k in 0..l {
                            let dz = d1.x[r * l + k];
                            // z = mu + exp(lv / 2) eps, so dz/dlv = (z - mu) / 2.
                            d[r * 2 * l + k] = dz;
                            d[r * 2 * l + l + k] = dz * half * (sp.z[r * l + k] - mu[r * l + k]);
                        }
                    }
                    d
                }
                Latent::Concrete { temp } => {
                    gumbel_softmax_backward(&sp.z, &d1.x, l, T::from_f64(temp))
                }
            };
            for (d, k) in d_logits_z.iter_mut().zip(&kl_grad) {
                *d += beta_z * *k;
            }
            let dz2 = self.head_z2.backward(&sp.head_z, &d_logits_z, rows);
            accumulate(&mut g.head_z2, &dz2);
            let mut d_head_z = dz2.x;
            relu_backward(&sp.head_z, &mut d_head_z);
            let dz1 = self.head_z1.backward(&sp.readout, &d_head_z, rows);
            accumulate(&mut g.head_z1, &dz1);
            let d_readout = dz1.x;
            // The read-out: into the encodings and (but for the last) the boundary.
            let enc = &sp.trace.h[rows * h..];
            let mut d_enc = vec![T::ZERO; steps * rows * h];
            let mut d_b = vec![T::ZERO; rows * steps];
            for t in 0..steps - 1 {
                for r in 0..rows {
                    let at = (t * rows + r) * h;
                    let bw = sp.b[r * steps + t + 1];
                    let dr = &d_readout[r * h..(r + 1) * h];
                    let mut dot = T::ZERO;
                    for ((de, e), d) in d_enc[at..at + h].iter_mut().zip(&enc[at..at + h]).zip(dr) {
                        *de += bw * *d;
                        dot += *e * *d;
                    }
                    d_b[r * steps + t + 1] += dot;
                }
            }
            // The segment weights (1 - cumsum b) * previous mask.
            for r in 0..rows {
                let mut acc = T::ZERO;
                for k in (r * steps..(r + 1) * steps).rev() {
                    let pm = sw.previous_mask.map_or(T::ONE, |m| m[k]);
                    acc += -(d_w[k] * pm);
                    d_b[k] += acc;
                    if seg > 0 {
                        d_mask[seg - 1][k] += d_w[k] * sw.remaining[k];
                    }
                }
            }
            if !last {
                // Through the masks of this and the later segments.
                let mask = sp
                    .mask
                    .as_ref()
                    .expect("a mask after every segment but the last");
                for ((acc, dm), mv) in d_log_mask_sum.iter_mut().zip(&d_mask[seg]).zip(mask) {
                    *acc += *dm * *mv;
                }
                for (db, v) in
                    d_b.iter_mut()
                        .zip(log_cumsum_backward(&sp.b, &d_log_mask_sum, steps))
                {
                    *db += v;
                }
                let mut d_logits =
                    gumbel_softmax_backward(&sp.b, &d_b, steps, T::from_f64(cfg.temp_b));
                if let Some(p) = priors.iter().find(|p| p.segment == seg) {
                    let scale = T::from_f64(cfg.beta_b * p.weight) * inv_rows;
                    let (kl, grad) = self.boundary_kl(pass, seg, p.rate);
                    kl_b += p.weight * kl;
                    for (d, k) in d_logits.iter_mut().zip(grad) {
                        *d += scale * k;
                    }
                }
                for (r, &len) in batch.lengths.iter().enumerate() {
                    d_logits[r * steps] = T::ZERO;
                    if cfg.mask_padding {
                        d_logits[r * steps + len..(r + 1) * steps].fill(T::ZERO);
                    }
                }
                let d_logits = to_step_major(&d_logits, rows, steps);
                let db2 = self.head_b2.backward(&sp.head_b, &d_logits, steps * rows);
                accumulate(&mut g.head_b2, &db2);
                let mut d_head_b = db2.x;
                relu_backward(&sp.head_b, &mut d_head_b);
                let db1 = self.head_b1.backward(enc, &d_head_b, steps * rows);
                accumulate(&mut g.head_b1, &db1);
                for (de, v) in d_enc.iter_mut().zip(&db1.x) {
                    *de += *v;
                }
            }
            // The encoder pass (its input projection's gradient summed over passes first).
            let lg = self.lstm.backward_recurrent(&sp.trace, &d_enc);
            for (x, y) in g.lstm.w_h.iter_mut().zip(&lg.w_h) {
                *x += *y;
            }
            for (x, y) in dz_sum.iter_mut().zip(&lg.dz) {
                *x += *y;
            }
            if let Some(dm) = lg.mask {
                for (a, b) in d_mask[seg - 1].iter_mut().zip(dm) {
                    *a += b;
                }
            }
        }
        let proj = self
            .lstm
            .projection_backward(&pass.x, &dz_sum, steps * rows);
        g.lstm.w_x = proj.w_x;
        g.lstm.b = proj.b;
        let dx = proj.x;
        // The input layer.
        match (&self.embed, &mut g.embed, &batch.inputs) {
            (Embed::Tokens(e), Embed::Tokens(ge), Inputs::Tokens(symbols)) => {
                ge.table = e.backward(&to_step_major(symbols, rows, steps), &dx);
            }
            (Embed::Features(lin), Embed::Features(gl), Inputs::Features(f)) => {
                let step_major = step_major_features(f, rows, steps, lin.input);
                let d = lin.backward(&step_major, &dx, rows * steps);
                accumulate(gl, &d);
            }
            _ => panic!("inputs do not match the model's encoding (Batch::check)"),
        }
        (self.assemble(rows, rec, lang, kl_z, kl_b), g)
    }
}

fn accumulate<T: Real>(into: &mut Linear<T>, g: &LinearGradients<T>) {
    for (a, b) in into.w.iter_mut().zip(&g.w) {
        *a += *b;
    }
    for (a, b) in into.b.iter_mut().zip(&g.b) {
        *a += *b;
    }
}
