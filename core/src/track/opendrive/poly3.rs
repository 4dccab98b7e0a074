//! The cubic `a + b ds + c ds^2 + d ds^3` records OpenDRIVE uses for elevation, lane offset and
//! lane width, each valid from its start `s` until the next record.

/// One cubic record, valid from `s0` on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poly3 {
    pub s0: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

impl Poly3 {
    pub fn value(&self, s: f64) -> f64 {
        let ds = s - self.s0;
        self.a + ds * (self.b + ds * (self.c + ds * self.d))
    }

    pub fn slope(&self, s: f64) -> f64 {
        let ds = s - self.s0;
        self.b + ds * (2.0 * self.c + 3.0 * ds * self.d)
    }

    /// The largest |value| over `s0 ..= s0 + len`: at an end or where the slope is zero.
    pub fn max_abs_value(&self, len: f64) -> f64 {
        let stationary = quadratic_roots(3.0 * self.d, 2.0 * self.c, self.b);
        self.max_abs(len, stationary, |p, s| p.value(s))
    }

    /// The largest |slope| over `s0 ..= s0 + len`: at an end or where the curvature is zero.
    pub fn max_abs_slope(&self, len: f64) -> f64 {
        let inflection = (self.d != 0.0).then(|| -self.c / (3.0 * self.d));
        self.max_abs(len, inflection.into_iter(), |p, s| p.slope(s))
    }

    fn max_abs(
        &self,
        len: f64,
        inner: impl Iterator<Item = f64>,
        f: impl Fn(&Self, f64) -> f64,
    ) -> f64 {
        let len = len.max(0.0);
        [0.0, len]
            .into_iter()
            .chain(inner.filter(|ds| (0.0..=len).contains(ds)))
            .map(|ds| f(self, self.s0 + ds).abs())
            // A NaN (an overflow) is the worst value, not one that max() skips.
            .fold(
                0.0,
                |m, v| if v.is_nan() { f64::INFINITY } else { m.max(v) },
            )
    }
}

/// The real roots of `a x^2 + b x + c`.
fn quadratic_roots(a: f64, b: f64, c: f64) -> impl Iterator<Item = f64> {
    let roots = if a == 0.0 {
        [(b != 0.0).then(|| -c / b), None]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            [None, None]
        } else {
            let r = disc.sqrt();
            [Some((-b - r) / (2.0 * a)), Some((-b + r) / (2.0 * a))]
        }
    };
    roots.into_iter().flatten()
}

/// A sequence of records sorted by start; an empty sequence is the zero function.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Poly3Series(pub Vec<Poly3>);

impl Poly3Series {
    fn record_at(&self, s: f64) -> Option<&Poly3> {
        let after = self.0.partition_point(|p| p.s0 <= s);
        self.0.get(after.saturating_sub(1))
    }

    pub fn value(&self, s: f64) -> f64 {
        self.record_at(s).map_or(0.0, |p| p.value(s))
    }

    pub fn slope(&self, s: f64) -> f64 {
        self.record_at(s).map_or(0.0, |p| p.slope(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_value_and_slope_over_a_span_are_found() {
        // 3 ds - 3 ds^2 + ds^3 / 3: flat at ds = 3 -+ sqrt(6), steepest at ds = 3.
        let p = Poly3 {
            s0: 10.0,
            a: 0.0,
            b: 3.0,
            c: -3.0,
            d: 1.0 / 3.0,
        };
        let grid = |f: &dyn Fn(f64) -> f64| {
            (0..=600_000)
                .map(|i| f(10.0 + i as f64 * 1e-5).abs())
                .fold(0.0, f64::max)
        };
        let (value, slope) = (grid(&|s| p.value(s)), grid(&|s| p.slope(s)));
        assert!((p.max_abs_value(6.0) - value).abs() < 1e-6);
        assert!(
            p.max_abs_value(6.0) > p.value(16.0).abs(),
            "an inner extreme"
        );
        assert!((p.max_abs_slope(6.0) - slope).abs() < 1e-6);
        assert!((p.max_abs_slope(6.0) - 6.0).abs() < 1e-12);
        let wide = Poly3 {
            s0: 0.0,
            a: 1e100,
            b: 0.0,
            c: 0.0,
            d: 0.0,
        };
        assert_eq!(wide.max_abs_value(5.0), 1e100);
        let overflow = Poly3 { d: 1e300, ..wide };
        assert_eq!(overflow.max_abs_value(1e10), f64::INFINITY);
    }

    #[test]
    fn series_switches_record_at_its_start() {
        let series = Poly3Series(vec![
            Poly3 {
                s0: 0.0,
                a: 1.0,
                b: 0.0,
                c: 0.0,
                d: 0.0,
            },
            Poly3 {
                s0: 10.0,
                a: 2.0,
                b: 1.0,
                c: 0.0,
                d: 0.0,
            },
        ]);
        assert_eq!(series.value(9.999), 1.0);
        assert_eq!(series.value(10.0), 2.0);
        assert_eq!(series.value(12.0), 4.0);
        assert_eq!(series.slope(12.0), 1.0);
        assert_eq!(Poly3Series::default().value(3.0), 0.0);
    }

    #[test]
    fn cubic_value_and_slope() {
        let p = Poly3 {
            s0: 2.0,
            a: 1.0,
            b: 2.0,
            c: 3.0,
            d: 4.0,
        };
        // ds = 1: 1 + 2 + 3 + 4
        assert_eq!(p.value(3.0), 10.0);
        // 2 + 6 + 12
        assert_eq!(p.slope(3.0), 20.0);
    }
}
