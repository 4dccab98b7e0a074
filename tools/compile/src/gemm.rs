//! Matrix products for the layers, on `matrixmultiply`'s packed kernels, with the shapes
//! checked against the slices (row-major matrices; either operand may be read transposed).

/// The element type of a model: `f32` for training, `f64` for gradient checks.
pub trait Real:
    Copy
    + Default
    + PartialOrd
    + std::fmt::Debug
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::AddAssign
    + Send
    + Sync
    + 'static
{
    const ZERO: Self;
    const ONE: Self;
    fn exp(self) -> Self;
    fn tanh(self) -> Self;
    fn ln(self) -> Self;
    fn sqrt(self) -> Self;
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
    /// `c = alpha * a b + beta * c` with strides (rows, columns) for each matrix.
    ///
    /// # Safety
    /// The strides and sizes must address only elements inside the three buffers.
    #[allow(clippy::too_many_arguments)]
    unsafe fn gemm_raw(
        m: usize,
        k: usize,
        n: usize,
        alpha: Self,
        a: *const Self,
        rsa: isize,
        csa: isize,
        b: *const Self,
        rsb: isize,
        csb: isize,
        beta: Self,
        c: *mut Self,
        rsc: isize,
        csc: isize,
    );
}

macro_rules! real {
    ($t:ty, $gemm:path, $exp:path, $tanh:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                $tanh(self)
            }
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            fn to_f64(self) -> f64 {
                self as f64
            }
            unsafe fn gemm_raw(
                m: usize,
                k: usize,
                n: usize,
                alpha: Self,
                a: *const Self,
                rsa: isize,
                csa: isize,
                b: *const Self,
                rsb: isize,
                csb: isize,
                beta: Self,
                c: *mut Self,
                rsc: isize,
                csc: isize,
            ) {
                // SAFETY: forwarded; the caller guarantees the addressing.
                unsafe { $gemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc) }
            }
        }
    };
}
// f64 (gradient checks) uses the platform's exact functions; f32 (training) the branch-free
// ones below, which the compiler vectorises inside the layers' element-wise loops.
real!(f32, matrixmultiply::sgemm, exp_f32, tanh_f32);
real!(f64, matrixmultiply::dgemm, f64::exp, f64::tanh);

/// `e^x` for f32 without branches: `x = n ln 2 + r` with `|r| <= ln 2 / 2`, `e^r` by the
/// degree-6 minimax polynomial of Cephes' `expf`, `2^n` assembled in the exponent bits.
/// Within 2 ulp of `f32::exp` on [-87, 88] (tested); saturates outside.
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    // Round to nearest by adding and removing 1.5 * 2^23 (exact in IEEE arithmetic for
    // |y| < 2^22; no libm call, so the loop stays vectorised).
    const SHIFTER: f32 = 12_582_912.0;
    let shifted = x * std::f32::consts::LOG2_E + SHIFTER;
    let n = shifted - SHIFTER;
    // The same integer from the bits: `shifted` lies in [2^23, 2^24), where the mantissa
    // holds it exactly. (A float-to-int cast would saturate and check for NaN, which keeps
    // the loops scalar.)
    let n_int = (shifted.to_bits() as i32).wrapping_sub(SHIFTER.to_bits() as i32);
    // ln 2 in two parts, so that x - n ln 2 keeps its precision.
    let r = x - n * 0.693_359_4 + n * 2.121_944_4e-4;
    let p = 1.987_569_1e-4_f32;
    let p = p * r + 1.398_199_9e-3;
    let p = p * r + 8.333_452e-3;
    let p = p * r + 4.166_579_6e-2;
    let p = p * r + 1.666_666_5e-1;
    let p = p * r + 0.5;
    let e = p * r * r + r + 1.0;
    let scale = f32::from_bits(((n_int + 127) as u32) << 23);
    e * scale
}

/// `tanh x = 1 - 2 / (e^{2x} + 1)` on [`exp_f32`]; within 1e-6 of `f32::tanh` (tested).
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    1.0 - 2.0 / (exp_f32(2.0 * x) + 1.0)
}

/// A row-major operand: `rows x cols` stored in `data`, read as is or transposed.
#[derive(Clone, Copy)]
pub struct Op<'a, T> {
    pub data: &'a [T],
    pub rows: usize,
    pub cols: usize,
    pub transposed: bool,
}

impl<'a, T> Op<'a, T> {
    pub fn new(data: &'a [T], rows: usize, cols: usize) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix of {rows} x {cols}");
        Op {
            data,
            rows,
            cols,
            transposed: false,
        }
    }

    pub fn t(self) -> Self {
        Op {
            transposed: !self.transposed,
            ..self
        }
    }

    /// Shape as read.
    fn shape(&self) -> (usize, usize) {
        if self.transposed {
            (self.cols, self.rows)
        } else {
            (self.rows, self.cols)
        }
    }

    /// Strides (row, column) as read.
    fn strides(&self) -> (isize, isize) {
        if self.transposed {
            (1, self.cols as isize)
        } else {
            (self.cols as isize, 1)
        }
    }
}

/// `c = a b + beta c`, `c` row-major `m x n`.
pub fn gemm<T: Real>(a: Op<T>, b: Op<T>, beta: T, c: &mut [T]) {
    let (m, k) = a.shape();
    let (k2, n) = b.shape();
    assert_eq!(k, k2, "inner dimensions");
    assert_eq!(c.len(), m * n, "output of {m} x {n}");
    let (rsa, csa) = a.strides();
    let (rsb, csb) = b.strides();
    // SAFETY: the shapes were checked against the slices just above, and the strides of a
    // row-major (or transposed row-major) matrix address exactly its elements.
    unsafe {
        T::gemm_raw(
            m,
            k,
            n,
            T::ONE,
            a.data.as_ptr(),
            rsa,
            csa,
            b.data.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_f32_functions_are_close_to_the_platforms() {
        let mut worst_ulp = 0u32;
        let mut x = -87.0f32;
        while x < 88.0 {
            let (a, b) = (exp_f32(x), x.exp());
            worst_ulp = worst_ulp.max(a.to_bits().abs_diff(b.to_bits()));
            let t = tanh_f32(x / 8.0);
            assert!((t - (x / 8.0).tanh()).abs() < 1e-6, "tanh({})", x / 8.0);
            x += 0.0137;
        }
        assert!(worst_ulp <= 2, "exp within 2 ulp, worst {worst_ulp}");
        assert_eq!(exp_f32(0.0), 1.0);
        assert!(exp_f32(-200.0) < 1e-37 && exp_f32(200.0).is_finite());
        assert_eq!(tanh_f32(30.0), 1.0);
        assert_eq!(tanh_f32(-30.0), -1.0);
    }

    #[test]
    fn products_and_transposes_match_the_definition() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; // 2 x 3
        let b = [1.0, 0.0, 2.0, 1.0, 0.0, 3.0]; // 3 x 2
        let mut c = [0.0f64; 4];
        gemm(Op::new(&a, 2, 3), Op::new(&b, 3, 2), 0.0, &mut c);
        assert_eq!(c, [5.0, 11.0, 14.0, 23.0]);
        // a^T (3 x 2) times a (2 x 3), accumulated onto ones.
        let mut d = [1.0f64; 9];
        gemm(Op::new(&a, 2, 3).t(), Op::new(&a, 2, 3), 1.0, &mut d);
        assert_eq!(d, [18.0, 23.0, 28.0, 23.0, 30.0, 37.0, 28.0, 37.0, 46.0]);
    }
}
