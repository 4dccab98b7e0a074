//! Subnormal floats flushed to zero while training. CompILE's masks are `exp` of sums of
//! `ln(EPS)` (EPS = 1e-17), so the states they switch off are ~1e-34 to 1e-38 in f32, and
//! products of those are subnormal: x86 processors take a slow path for every operation on
//! one, which made some seeds' training steps twice as slow. Flushing them to zero (the FTZ
//! and DAZ bits of MXCSR, which ML libraries set for the same reason) changes values only
//! below 1.2e-38. MXCSR is per thread, so each worker sets it; a guard restores it.

/// Runs `f` with subnormal results and inputs treated as zero on this thread.
pub fn flushed<R>(f: impl FnOnce() -> R) -> R {
    let _guard = Guard::set();
    f()
}

struct Guard {
    #[cfg(target_arch = "x86_64")]
    previous: u32,
}

#[cfg(target_arch = "x86_64")]
const FTZ_DAZ: u32 = (1 << 15) | (1 << 6);

impl Guard {
    #[cfg(target_arch = "x86_64")]
    fn set() -> Self {
        let mut previous = 0u32;
        // SAFETY: stmxcsr/ldmxcsr read and write the thread's SSE control register through a
        // valid pointer; setting FTZ and DAZ only changes how subnormals are rounded.
        unsafe {
            std::arch::asm!("stmxcsr [{}]", in(reg) &mut previous, options(nostack));
            let flushed = previous | FTZ_DAZ;
            std::arch::asm!("ldmxcsr [{}]", in(reg) &flushed, options(nostack));
        }
        Guard { previous }
    }

    #[cfg(not(target_arch = "x86_64"))]
    fn set() -> Self {
        Guard {}
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: restores the value read in `set`.
        unsafe {
            std::arch::asm!("ldmxcsr [{}]", in(reg) &self.previous, options(nostack));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subnormals_are_zero_inside_and_back_outside() {
        let tiny = std::hint::black_box(1e-38f32);
        let half = std::hint::black_box(0.5f32);
        let inside = flushed(|| std::hint::black_box(tiny) * half);
        let outside = tiny * half;
        #[cfg(target_arch = "x86_64")]
        assert_eq!(inside, 0.0);
        assert!(
            outside > 0.0 && outside < f32::MIN_POSITIVE,
            "subnormal again"
        );
        let _ = inside;
    }
}
