//! The stochastic parts of CompILE, as the authors' code defines them, each with its analytic
//! gradient: Gumbel-softmax (concrete) samples for the boundaries, reparameterised Gaussian
//! samples for the latents, the KL terms against the priors (standard normal; a Poisson over
//! segment lengths, normalised over the sequence), and the log cumulative sum that turns
//! boundary samples into the next segment's mask. Rows of `n` values, row-major. The noise is
//! an input, so that a seeded generator makes training reproducible and the gradients can be
//! checked with the noise held fixed.

use crate::gemm::Real;

/// The authors' `EPS`, guarding the logarithms.
pub const EPS: f64 = 1e-17;
/// The authors' `NEG_INF`, masking a logit out.
pub const NEG_INF: f64 = -1e30;

/// Gumbel(0, 1) noise from uniform draws in [0, 1): `-ln(EPS - ln(u + EPS))`.
pub fn gumbel_noise(uniform: &[f64]) -> Vec<f64> {
    uniform
        .iter()
        .map(|u| -(EPS - (u + EPS).ln()).ln())
        .collect()
}

/// `softmax((logits + noise) / temp)` per row of `n`.
pub fn gumbel_softmax<T: Real>(logits: &[T], noise: &[T], n: usize, temp: T) -> Vec<T> {
    let shifted: Vec<T> = logits
        .iter()
        .zip(noise)
        .map(|(l, g)| (*l + *g) / temp)
        .collect();
    softmax(&shifted, n)
}

/// Softmax per row of `n`.
pub fn softmax<T: Real>(x: &[T], n: usize) -> Vec<T> {
    let mut out = vec![T::ZERO; x.len()];
    for (row, o) in x.chunks(n).zip(out.chunks_mut(n)) {
        let max = row
            .iter()
            .copied()
            .fold(row[0], |m, v| if v > m { v } else { m });
        let mut sum = T::ZERO;
        for (oi, &v) in o.iter_mut().zip(row) {
            *oi = (v - max).exp();
            sum += *oi;
        }
        for oi in o.iter_mut() {
            *oi = *oi / sum;
        }
    }
    out
}

/// The logits' gradient of a [`gumbel_softmax`] whose output `p` received `dp`:
/// `p (dp - <p, dp>) / temp` per row.
pub fn gumbel_softmax_backward<T: Real>(p: &[T], dp: &[T], n: usize, temp: T) -> Vec<T> {
    let mut out = vec![T::ZERO; p.len()];
    for ((pr, dr), o) in p.chunks(n).zip(dp.chunks(n)).zip(out.chunks_mut(n)) {
        let mut dot = T::ZERO;
        for (a, b) in pr.iter().zip(dr) {
            dot += *a * *b;
        }
        for ((oi, a), b) in o.iter_mut().zip(pr).zip(dr) {
            *oi = *a * (*b - dot) / temp;
        }
    }
    out
}

/// `z = mu + exp(log_var / 2) * noise`, and the gradients of `mu` and `log_var` from `dz`.
pub fn gaussian_sample<T: Real>(mu: &[T], log_var: &[T], noise: &[T]) -> Vec<T> {
    let half = T::from_f64(0.5);
    mu.iter()
        .zip(log_var)
        .zip(noise)
        .map(|((m, lv), e)| *m + (*lv * half).exp() * *e)
        .collect()
}

pub fn gaussian_sample_backward<T: Real>(log_var: &[T], noise: &[T], dz: &[T]) -> (Vec<T>, Vec<T>) {
    let half = T::from_f64(0.5);
    let d_log_var = log_var
        .iter()
        .zip(noise)
        .zip(dz)
        .map(|((lv, e), d)| *d * half * (*lv * half).exp() * *e)
        .collect();
    (dz.to_vec(), d_log_var)
}

/// `KL(N(mu, exp(log_var)) || N(0, 1))` per row of `n`, and its gradients (`mu`, `log_var`).
pub fn kl_gaussian<T: Real>(mu: &[T], log_var: &[T], n: usize) -> (Vec<T>, Vec<T>, Vec<T>) {
    let half = T::from_f64(0.5);
    let kl = mu
        .chunks(n)
        .zip(log_var.chunks(n))
        .map(|(m, lv)| {
            let mut s = T::ZERO;
            for (mi, li) in m.iter().zip(lv) {
                s += T::ONE + *li - *mi * *mi - li.exp();
            }
            -half * s
        })
        .collect();
    let d_mu = mu.to_vec();
    let d_log_var = log_var.iter().map(|l| half * (l.exp() - T::ONE)).collect();
    (kl, d_mu, d_log_var)
}

/// `KL(p || prior) = sum p (ln(p + EPS) - log_prior)` per row of `n` (`log_prior` is one row),
/// and its gradient in `p`.
pub fn kl_categorical<T: Real>(p: &[T], log_prior: &[T], n: usize) -> (Vec<T>, Vec<T>) {
    let eps = T::from_f64(EPS);
    let mut kl = Vec::with_capacity(p.len() / n);
    let mut grad = vec![T::ZERO; p.len()];
    for (pr, g) in p.chunks(n).zip(grad.chunks_mut(n)) {
        let mut s = T::ZERO;
        for ((pi, lp), gi) in pr.iter().zip(log_prior).zip(g.iter_mut()) {
            let l = (*pi + eps).ln();
            s += *pi * (l - *lp);
            *gi = l - *lp + *pi / (*pi + eps);
        }
        kl.push(s);
    }
    (kl, grad)
}

/// The Poisson(`rate`) log-probabilities of lengths `1..=length`, normalised over them (the
/// authors' `poisson_categorical_log_prior`).
pub fn poisson_log_prior(length: usize, rate: f64) -> Vec<f64> {
    let unnormalised: Vec<f64> = (1..=length)
        .map(|k| {
            let k = k as f64;
            rate.ln() * k - rate - ln_gamma(k + 1.0)
        })
        .collect();
    let max = unnormalised
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let log_sum = unnormalised
        .iter()
        .map(|v| (v - max).exp())
        .sum::<f64>()
        .ln()
        + max;
    unnormalised.iter().map(|v| v - log_sum).collect()
}

/// `ln Gamma(x)` for integers `x >= 1`: `ln((x - 1)!)`, summed exactly enough for a prior.
fn ln_gamma(x: f64) -> f64 {
    (2..x as usize).map(|k| (k as f64).ln()).sum()
}

/// `ln(cumsum(p) + EPS)` per row of `n`, the authors' `log_cumsum`.
pub fn log_cumsum<T: Real>(p: &[T], n: usize) -> Vec<T> {
    let eps = T::from_f64(EPS);
    let mut out = vec![T::ZERO; p.len()];
    for (pr, o) in p.chunks(n).zip(out.chunks_mut(n)) {
        let mut c = T::ZERO;
        for (oi, pi) in o.iter_mut().zip(pr) {
            c += *pi;
            *oi = (c + eps).ln();
        }
    }
    out
}

/// The gradient of [`log_cumsum`] in `p` from `d`: `dp_j = sum_{i >= j} d_i / (cumsum_i + EPS)`.
pub fn log_cumsum_backward<T: Real>(p: &[T], d: &[T], n: usize) -> Vec<T> {
    let eps = T::from_f64(EPS);
    let mut out = vec![T::ZERO; p.len()];
    for ((pr, dr), o) in p.chunks(n).zip(d.chunks(n)).zip(out.chunks_mut(n)) {
        let mut cums = Vec::with_capacity(n);
        let mut c = T::ZERO;
        for pi in pr {
            c += *pi;
            cums.push(c);
        }
        let mut acc = T::ZERO;
        for j in (0..n).rev() {
            acc += dr[j] / (cums[j] + eps);
            o[j] = acc;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_gradient, uniform as noise};

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn every_gradient_agrees_with_finite_differences() {
        let mut u = noise(3);
        let n = 5;
        let logits: Vec<f64> = (0..2 * n).map(|_| 2.0 * u() - 1.0).collect();
        let g = gumbel_noise(&(0..2 * n).map(|_| u()).collect::<Vec<_>>());
        let w: Vec<f64> = (0..2 * n).map(|_| u() - 0.5).collect();
        let temp = 0.7;
        let p = gumbel_softmax(&logits, &g, n, temp);
        let dl = gumbel_softmax_backward(&p, &w, n, temp);
        assert_gradient("gumbel", &logits, &dl, 1e-5, |l| {
            dot(&gumbel_softmax(l, &g, n, temp), &w)
        });

        let mu: Vec<f64> = (0..2 * n).map(|_| u() - 0.5).collect();
        let lv: Vec<f64> = (0..2 * n).map(|_| u() - 0.5).collect();
        let e: Vec<f64> = (0..2 * n).map(|_| u() - 0.5).collect();
        let (dmu, dlv) = gaussian_sample_backward(&lv, &e, &w);
        assert_gradient("gauss mu", &mu, &dmu, 1e-5, |m| {
            dot(&gaussian_sample(m, &lv, &e), &w)
        });
        assert_gradient("gauss log_var", &lv, &dlv, 1e-5, |l| {
            dot(&gaussian_sample(&mu, l, &e), &w)
        });

        let (_, dmu, dlv) = kl_gaussian(&mu, &lv, n);
        assert_gradient("kl mu", &mu, &dmu, 1e-5, |m| {
            kl_gaussian(m, &lv, n).0.iter().sum()
        });
        assert_gradient("kl log_var", &lv, &dlv, 1e-5, |l| {
            kl_gaussian(&mu, l, n).0.iter().sum()
        });

        let prior = poisson_log_prior(n, 3.0);
        let (_, dp) = kl_categorical(&p, &prior, n);
        assert_gradient("kl categorical", &p, &dp, 1e-5, |q| {
            kl_categorical(q, &prior, n).0.iter().sum()
        });

        let d = log_cumsum_backward(&p, &w, n);
        assert_gradient("log cumsum", &p, &d, 1e-5, |q| dot(&log_cumsum(q, n), &w));
    }

    #[test]
    fn distributions_have_their_defining_values() {
        // The Poisson prior is normalised and peaks at the rate.
        let prior = poisson_log_prior(12, 3.0);
        let total: f64 = prior.iter().map(|v| v.exp()).sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert!(
            prior[2] > prior[0] && (prior[2] - prior[1]).abs() < 1e-12,
            "P(3) = P(2) at rate 3"
        );
        // KL of the standard normal against itself is zero, and of N(1, 1) is 1/2.
        let (kl, _, _) = kl_gaussian(&[0.0f64, 1.0], &[0.0, 0.0], 1);
        assert_eq!(kl[0], 0.0);
        assert!((kl[1] - 0.5).abs() < 1e-12);
        // A Gumbel-softmax row sums to 1; a very low temperature is one-hot at the argmax of
        // logits + noise.
        let p = gumbel_softmax(&[0.0, 5.0, 1.0], &[0.0, 0.0, 0.0], 3, 0.01);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12 && p[1] > 0.999);
        // log cumsum of a one-hot boundary at position 2: -inf-ish before, 0 from it on.
        let lc = log_cumsum(&[0.0, 0.0, 1.0, 0.0], 4);
        assert!(lc[1] < -30.0 && lc[2] == 0.0 && lc[3] == 0.0);
        assert!(gumbel_noise(&[0.5])[0].is_finite());
    }
}
