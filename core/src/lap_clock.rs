//! How a lap time reads on a timer: the live dashboard and the supervisor's status line.

/// `m:ss.s`, as lap timers show it.
pub fn lap_clock(seconds: f64) -> String {
    // Rounded to the tenth first, so that 119.96 s reads 2:00.0, not 1:60.0.
    let tenths = (seconds.max(0.0) * 10.0).round() as u64;
    format!("{}:{:02}.{}", tenths / 600, tenths % 600 / 10, tenths % 10)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lap_clock_reads_like_a_timer() {
        assert_eq!(lap_clock(0.0), "0:00.0");
        assert_eq!(lap_clock(83.44), "1:23.4");
        assert_eq!(lap_clock(119.96), "2:00.0");
        assert_eq!(lap_clock(-1.0), "0:00.0");
    }
}
