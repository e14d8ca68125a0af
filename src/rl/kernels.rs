//! Elementwise kernels of the learners' hot loops (activations, Adam, sums
//! of squares), written as plain loops the compiler vectorises, compiled
//! twice: for AVX2 + FMA where the CPU has it (chosen at run time) and for
//! the baseline x86-64 target. Rust never fuses a multiply and an add on
//! its own, so both builds give the same bits; the choice only sets speed.

/// Runs `$body` in a function compiled with AVX2 + FMA when the CPU has
/// them, else in the baseline build.
macro_rules! dispatch {
    ($(#[$meta:meta])* fn $name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)? $body:block) => {
        $(#[$meta])*
        pub fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn wide($($arg: $ty),*) $(-> $ret)? { body($($arg),*) }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: the CPU was just checked for the features.
                    return unsafe { wide($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

/// exp(x) in f32 from a degree-7 Taylor polynomial on
/// [-ln2/2, ln2/2] (truncation error below 6e-9, under f32's epsilon) and
/// an exact power of two; inputs clamped to [-87, 88] (no inf, no
/// denormals). Branch-free, so loops over it vectorise.
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 * 2^23: adding it rounds to an integer
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let n_int = t.to_bits().wrapping_sub(MAGIC.to_bits()) as i32;
    // r = x - n ln2, in two parts for accuracy (Cody-Waite).
    let r = (x - n * 0.693_145_75) - n * 1.428_606_8e-6;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0
                    + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r / 5040.0))))));
    p * f32::from_bits(((n_int + 127) as u32) << 23)
}

/// tanh(x) in f32: the odd Taylor series below |x| = 0.125 (error under
/// 1e-10), 1 - 2 / (exp(2x) + 1) above, both computed and one selected so
/// that the loop stays branch-free. Within 4e-7 of libm's tanh (tested).
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    let x2 = x * x;
    let series = x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 + x2 * (-17.0 / 315.0))));
    let a = x.abs();
    let big = 1.0 - 2.0 / (exp_f32(2.0 * a) + 1.0);
    if a < 0.125 {
        series
    } else {
        big.copysign(x)
    }
}

dispatch! {
    fn tanh_in_place(v: &mut [f32]) {
        for x in v.iter_mut() {
            *x = tanh_f32(*x);
        }
    }
}

dispatch! {
    fn relu_in_place(v: &mut [f32]) {
        for x in v.iter_mut() {
            *x = x.max(0.0);
        }
    }
}

dispatch! {
    fn elu_in_place(v: &mut [f32]) {
        for x in v.iter_mut() {
            let neg = exp_f32(*x) - 1.0;
            *x = if *x > 0.0 { *x } else { neg };
        }
    }
}

dispatch! {
    /// grad *= tanh'(.) given the tanh outputs y: 1 - y^2.
    fn tanh_backward(grad: &mut [f32], y: &[f32]) {
        for (g, &y) in grad.iter_mut().zip(y) {
            *g *= 1.0 - y * y;
        }
    }
}

dispatch! {
    /// grad *= relu'(.) given the relu outputs y.
    fn relu_backward(grad: &mut [f32], y: &[f32]) {
        for (g, &y) in grad.iter_mut().zip(y) {
            *g = if y > 0.0 { *g } else { 0.0 };
        }
    }
}

dispatch! {
    /// grad *= elu'(.) given the elu outputs y: 1 above 0, y + 1 below.
    fn elu_backward(grad: &mut [f32], y: &[f32]) {
        for (g, &y) in grad.iter_mut().zip(y) {
            *g *= if y > 0.0 { 1.0 } else { y + 1.0 };
        }
    }
}

dispatch! {
    /// The sum of squares, in 16 fixed lanes (the order never depends on
    /// the CPU or thread count), added up in f64.
    fn sum_squares(v: &[f32]) -> f64 {
        let mut lanes = [0f32; 16];
        let chunks = v.chunks_exact(16);
        let rest = chunks.remainder();
        for c in chunks {
            for k in 0..16 {
                lanes[k] += c[k] * c[k];
            }
        }
        let mut total: f64 = lanes.iter().map(|&x| x as f64).sum();
        for &x in rest {
            total += (x as f64) * (x as f64);
        }
        total
    }
}

dispatch! {
    /// Adam's moment and parameter update on flat buffers (PyTorch's
    /// formula: p -= lr * m_hat / (sqrt(v_hat) + eps)).
    fn adam_update(
        p: &mut [f32],
        g: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        k: AdamConstants
    ) {
        for i in 0..p.len() {
            let gi = g[i] * k.grad_scale;
            m[i] = m[i] * k.beta1 + gi * (1.0 - k.beta1);
            v[i] = v[i] * k.beta2 + gi * gi * (1.0 - k.beta2);
            let m_hat = m[i] / k.bias_correction1;
            let v_hat = v[i] / k.bias_correction2;
            p[i] -= k.lr * m_hat / (v_hat.sqrt() + k.eps);
        }
    }
}

dispatch! {
    /// dst = tau * src + (1 - tau) * dst (Polyak averaging of targets).
    fn polyak(dst: &mut [f32], src: &[f32], tau: f32) {
        for (d, &s) in dst.iter_mut().zip(src) {
            *d = tau * s + (1.0 - tau) * *d;
        }
    }
}

/// The constants of one Adam step, in f32.
#[derive(Debug, Clone, Copy)]
pub struct AdamConstants {
    pub lr: f32,
    pub beta1: f32,
    pub beta2: f32,
    pub eps: f32,
    pub bias_correction1: f32,
    pub bias_correction2: f32,
    /// Gradient-norm clipping's factor (1 when not clipped).
    pub grad_scale: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_and_tanh_are_close_to_libm() {
        let mut worst_exp = 0f32;
        let mut worst_tanh = 0f32;
        let mut x = -20.0f32;
        while x < 20.0 {
            let rel = (exp_f32(x) - x.exp()).abs() / x.exp();
            worst_exp = worst_exp.max(rel);
            worst_tanh = worst_tanh.max((tanh_f32(x) - x.tanh()).abs());
            x += 0.000_37;
        }
        assert!(worst_exp < 4e-7, "exp relative error {worst_exp}");
        assert!(worst_tanh < 4e-7, "tanh absolute error {worst_tanh}");
        assert_eq!(tanh_f32(0.0), 0.0);
        assert_eq!(tanh_f32(50.0), 1.0);
        assert_eq!(tanh_f32(-50.0), -1.0);
        assert!(tanh_f32(f32::NAN).is_nan(), "a NaN stays NaN");
    }

    #[test]
    fn both_builds_give_the_same_bits() {
        let v: Vec<f32> = (0..1000).map(|i| (i as f32 * 0.0137).sin() * 9.0).collect();
        let mut a = v.clone();
        tanh_in_place(&mut a);
        let b: Vec<f32> = v.iter().map(|&x| tanh_f32(x)).collect();
        assert_eq!(a, b);
        let direct: f64 = {
            let mut lanes = [0f32; 16];
            for c in v.chunks_exact(16) {
                for k in 0..16 {
                    lanes[k] += c[k] * c[k];
                }
            }
            let mut total: f64 = lanes.iter().map(|&x| x as f64).sum();
            for &x in &v[v.len() / 16 * 16..] {
                total += (x as f64) * (x as f64);
            }
            total
        };
        assert_eq!(sum_squares(&v), direct);
    }
}
