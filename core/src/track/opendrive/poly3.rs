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
