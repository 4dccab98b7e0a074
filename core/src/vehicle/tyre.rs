//! Tyre forces: Pacejka's magic formula for the lateral force, combined with the longitudinal
//! force through the friction circle.

/// Lateral force of one axle (N) at slip angle `alpha` (rad), given the force budget left
/// after the longitudinal demand (`peak`, N). Opposes the slip: positive alpha gives a
/// negative force.
pub fn lateral_force(alpha: f64, peak: f64, (b, c, e): (f64, f64, f64)) -> f64 {
    let x = b * alpha;
    -peak * (c * (x - e * (x - x.atan())).atan()).sin()
}

/// Share of an axle's friction an ideal anti-lock / traction control lets the longitudinal
/// force use: it holds the tyre near peak slip, where a real tyre still corners.
pub const LONGITUDINAL_SHARE: f64 = 0.9;

/// Combines an axle's longitudinal demand with its pure lateral force inside the friction
/// circle `mu * fz`: the longitudinal force is limited to `LONGITUDINAL_SHARE` of the circle,
/// and the lateral force to what the circle leaves, so a braking axle keeps some grip sideways.
pub fn friction_circle(demand_x: f64, lateral: f64, mu_fz: f64) -> (f64, f64) {
    let cap = LONGITUDINAL_SHARE * mu_fz;
    let fx = demand_x.clamp(-cap, cap);
    let budget = (mu_fz * mu_fz - fx * fx).max(0.0).sqrt();
    (fx, lateral.clamp(-budget, budget))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHAPE: (f64, f64, f64) = (10.0, 1.9, 0.97);

    #[test]
    fn lateral_force_is_odd_and_bounded_by_its_peak() {
        let mut max: f64 = 0.0;
        for k in -300..=300 {
            let a = k as f64 * 0.002;
            let f = lateral_force(a, 5000.0, SHAPE);
            assert!((f + lateral_force(-a, 5000.0, SHAPE)).abs() < 1e-9);
            assert!(f.abs() <= 5000.0 + 1e-9);
            max = max.max(f.abs());
        }
        assert!(max > 4990.0, "the curve reaches its peak, got {max}");
        // Cornering stiffness B*C*D at small slip.
        let k = -lateral_force(1e-6, 5000.0, SHAPE) / 1e-6;
        assert!((k - 10.0 * 1.9 * 5000.0).abs() / k < 1e-4);
    }

    #[test]
    fn friction_circle_keeps_the_total_within_mu_fz() {
        // Inside the circle nothing changes.
        assert_eq!(friction_circle(3000.0, 2000.0, 5000.0), (3000.0, 2000.0));
        // The lateral force gets what the longitudinal one leaves.
        let (fx, fy) = friction_circle(3000.0, 4500.0, 5000.0);
        assert!((fx.hypot(fy) - 5000.0).abs() < 1e-9 && fx == 3000.0);
        // Full braking is capped below the circle, so some cornering force remains.
        let (fx, fy) = friction_circle(-9000.0, 3000.0, 5000.0);
        assert_eq!(fx, -4500.0);
        assert!(fy > 2000.0 && fx.hypot(fy) <= 5000.0 + 1e-9);
    }
}
