//! Small geometric helpers shared by the track, the drivers and the vehicle.

/// A point or vector in the world plane (metres, x east, y north).
pub type Vec2 = nalgebra::Vector2<f64>;

/// The angle folded into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let r = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if r <= -std::f64::consts::PI {
        r + std::f64::consts::TAU
    } else {
        r
    }
}

/// z component of the cross product of two plane vectors.
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Unit vector at `heading` radians from the x axis.
pub fn unit(heading: f64) -> Vec2 {
    let (s, c) = heading.sin_cos();
    Vec2::new(c, s)
}

/// Linear interpolation.
pub fn lerp(a: f64, b: f64, u: f64) -> f64 {
    a + (b - a) * u
}

/// Piecewise-linear lookup in a table of increasing `xs`, clamped at both ends.
pub fn interp_table(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (table[0], table[table.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let i = table.partition_point(|p| p.0 <= x);
    let (a, b) = (table[i - 1], table[i]);
    lerp(a.1, b.1, (x - a.0) / (b.0 - a.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_folds_into_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 + 4.0 * PI) - 0.5).abs() < 1e-12);
        assert!((wrap_angle(-0.5 - 2.0 * PI) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn table_interpolates_and_clamps() {
        let t = [(0.0, 1.0), (20.0, 0.9), (60.0, 0.8)];
        assert_eq!(interp_table(&t, -5.0), 1.0);
        assert!((interp_table(&t, 10.0) - 0.95).abs() < 1e-12);
        assert!((interp_table(&t, 40.0) - 0.85).abs() < 1e-12);
        assert_eq!(interp_table(&t, 100.0), 0.8);
    }
}
