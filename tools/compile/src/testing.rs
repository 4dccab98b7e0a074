//! What the gradient tests share: seeded test data, and the comparison of an analytic
//! gradient with central finite differences.

/// A seeded sequence (xorshift) in [0, 1).
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.max(1);
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A seeded sequence in [-1, 1).
pub fn signed(seed: u64) -> impl FnMut() -> f64 {
    let mut u = uniform(seed);
    move || 2.0 * u() - 1.0
}

/// Checks `analytic`, the gradient of the scalar `f` at `v`, element by element against
/// central differences (step 1e-6): relative error below `tolerance` (absolute below 1e-3).
pub fn assert_gradient(
    name: &str,
    v: &[f64],
    analytic: &[f64],
    tolerance: f64,
    f: impl Fn(&[f64]) -> f64,
) {
    assert_eq!(v.len(), analytic.len(), "{name}: a gradient per value");
    let eps = 1e-6;
    for k in 0..v.len() {
        let (mut up, mut down) = (v.to_vec(), v.to_vec());
        up[k] += eps;
        down[k] -= eps;
        let numeric = (f(&up) - f(&down)) / (2.0 * eps);
        let scale = analytic[k].abs().max(numeric.abs()).max(1e-3);
        assert!(
            (analytic[k] - numeric).abs() / scale < tolerance,
            "{name}[{k}]: analytic {}, numeric {numeric}",
            analytic[k]
        );
    }
}
