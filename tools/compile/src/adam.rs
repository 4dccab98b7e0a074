//! Adam (Kingma and Ba, 2015), the optimiser of the reference training: per-parameter first
//! and second moment estimates with bias correction. The reference's settings: learning rate
//! 1e-2, beta1 0.9, beta2 0.999, epsilon 1e-8 (PyTorch's defaults).

use crate::gemm::Real;

#[derive(Debug, Clone)]
pub struct Adam<T> {
    pub learning_rate: T,
    pub beta1: T,
    pub beta2: T,
    pub epsilon: T,
    step: i32,
    /// Moments per parameter tensor, in the order `update` receives them.
    moments: Vec<(Vec<T>, Vec<T>)>,
}

impl<T: Real> Adam<T> {
    pub fn new(learning_rate: f64) -> Self {
        Adam {
            learning_rate: T::from_f64(learning_rate),
            beta1: T::from_f64(0.9),
            beta2: T::from_f64(0.999),
            epsilon: T::from_f64(1e-8),
            step: 0,
            moments: Vec::new(),
        }
    }

    /// One step over all parameter tensors with their gradients (same order every step).
    pub fn update(&mut self, params: &mut [(&mut [T], &[T])]) {
        self.step += 1;
        if self.moments.is_empty() {
            self.moments = params
                .iter()
                .map(|(p, _)| (vec![T::ZERO; p.len()], vec![T::ZERO; p.len()]))
                .collect();
        }
        assert_eq!(
            self.moments.len(),
            params.len(),
            "the same tensors every step"
        );
        let c1 = T::ONE - T::from_f64(self.beta1.to_f64().powi(self.step));
        let c2 = T::ONE - T::from_f64(self.beta2.to_f64().powi(self.step));
        for ((p, g), (m, v)) in params.iter_mut().zip(&mut self.moments) {
            assert_eq!(p.len(), g.len(), "a gradient per parameter");
            for k in 0..p.len() {
                m[k] = self.beta1 * m[k] + (T::ONE - self.beta1) * g[k];
                v[k] = self.beta2 * v[k] + (T::ONE - self.beta2) * g[k] * g[k];
                let m_hat = m[k] / c1;
                let v_hat = v[k] / c2;
                p[k] = p[k] - self.learning_rate * m_hat / (v_hat.sqrt() + self.epsilon);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_step_moves_each_parameter_by_the_learning_rate_and_it_converges() {
        // Bias correction makes the first step exactly lr * sign(g) (up to epsilon).
        let mut opt = Adam::<f64>::new(0.1);
        let mut p = vec![1.0, -2.0];
        let g = vec![3.0, -0.001];
        opt.update(&mut [(&mut p, &g)]);
        assert!(
            (p[0] - 0.9).abs() < 1e-6 && (p[1] + 1.9).abs() < 1e-4,
            "{p:?}"
        );
        // Minimising (x - 3)^2 + 10 (y + 1)^2 from the origin.
        let mut opt = Adam::<f64>::new(0.05);
        let mut q = vec![0.0, 0.0];
        for _ in 0..2000 {
            let g = vec![2.0 * (q[0] - 3.0), 20.0 * (q[1] + 1.0)];
            opt.update(&mut [(&mut q, &g)]);
        }
        assert!(
            (q[0] - 3.0).abs() < 1e-3 && (q[1] + 1.0).abs() < 1e-3,
            "{q:?}"
        );
    }
}
