//! FFTW 3 (Debian's libfftw3-dev, with libfftw3_threads) as the bar to beat, behind the cargo
//! feature `fftw`: 2D r2c and c2r plans made with FFTW_MEASURE on `threads` threads, on
//! buffers from `fftw_malloc` (SIMD-aligned), natural layout `[ny, nx/2 + 1]`, unnormalised like
//! ours. Raw FFI to the system library: a handful of functions, no binding crate needed.
//! Planning is not thread-safe in FFTW, so it is serialised here; execution is.

use std::ffi::{c_int, c_uint, c_void};
use std::sync::{Mutex, Once};

use rustfft::num_complex::Complex64;

type Plan = *mut c_void;

#[link(name = "fftw3_threads")]
#[link(name = "fftw3")]
extern "C" {
    fn fftw_init_threads() -> c_int;
    fn fftw_plan_with_nthreads(nthreads: c_int);
    fn fftw_plan_dft_r2c_2d(n0: c_int, n1: c_int, input: *mut f64, output: *mut Complex64, flags: c_uint) -> Plan;
    fn fftw_plan_dft_c2r_2d(n0: c_int, n1: c_int, input: *mut Complex64, output: *mut f64, flags: c_uint) -> Plan;
    fn fftw_execute(plan: Plan);
    fn fftw_destroy_plan(plan: Plan);
    fn fftw_malloc(n: usize) -> *mut c_void;
    fn fftw_free(p: *mut c_void);
}

/// FFTW_MEASURE (fftw3.h).
const FFTW_MEASURE: c_uint = 0;

static INIT: Once = Once::new();
static PLANNER: Mutex<()> = Mutex::new(());

/// A planned FFTW pair with its own buffers.
pub struct FftwPair {
    len: usize,
    spec_len: usize,
    real: *mut f64,
    spec: *mut Complex64,
    input: Vec<f64>,
    forward: Plan,
    inverse: Plan,
}

// SAFETY: the plans and buffers are owned by this value and used through `&mut self` only;
// FFTW's execute functions are thread-safe for distinct plans.
unsafe impl Send for FftwPair {}
unsafe impl Sync for FftwPair {}

impl FftwPair {
    /// Plans for an `nx x ny` grid on `threads` threads (FFTW_MEASURE: planning takes a while);
    /// `input` (`[ny, nx]`) is what [`FftwPair::reset`] restores.
    pub fn new(nx: usize, ny: usize, threads: usize, input: &[f64]) -> Self {
        assert_eq!(input.len(), nx * ny, "input length");
        let (len, spec_len) = (nx * ny, (nx / 2 + 1) * ny);
        let _guard = PLANNER.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: FFI calls with buffers of the sizes FFTW is told, allocated here and freed in
        // Drop; planning is serialised by PLANNER.
        unsafe {
            INIT.call_once(|| {
                fftw_init_threads();
            });
            fftw_plan_with_nthreads(threads as c_int);
            let real = fftw_malloc(len * 8) as *mut f64;
            let spec = fftw_malloc(spec_len * 16) as *mut Complex64;
            assert!(!real.is_null() && !spec.is_null(), "fftw_malloc");
            let forward = fftw_plan_dft_r2c_2d(ny as c_int, nx as c_int, real, spec, FFTW_MEASURE);
            let inverse = fftw_plan_dft_c2r_2d(ny as c_int, nx as c_int, spec, real, FFTW_MEASURE);
            assert!(!forward.is_null() && !inverse.is_null(), "FFTW planning failed");
            let mut p = Self {
                len,
                spec_len,
                real,
                spec,
                input: input.to_vec(),
                forward,
                inverse,
            };
            p.reset();
            p
        }
    }

    /// Restore the input field (planning with FFTW_MEASURE overwrites the buffers).
    pub fn reset(&mut self) {
        // SAFETY: `real` holds `len` f64 for the life of self.
        unsafe { std::slice::from_raw_parts_mut(self.real, self.len) }.copy_from_slice(&self.input);
    }

    /// One forward and one inverse transform.
    pub fn pair(&mut self) {
        // SAFETY: plans made on these buffers, which live as long as self.
        unsafe {
            fftw_execute(self.forward);
            fftw_execute(self.inverse);
        }
    }

    /// Forward transform of the current field; the spectrum `[ny, nx/2 + 1]`.
    pub fn forward(&mut self) -> &[Complex64] {
        // SAFETY: as in `pair`; `spec` holds `spec_len` values.
        unsafe {
            fftw_execute(self.forward);
            std::slice::from_raw_parts(self.spec, self.spec_len)
        }
    }
}

impl Drop for FftwPair {
    fn drop(&mut self) {
        let _guard = PLANNER.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: made in `new`, destroyed once.
        unsafe {
            fftw_destroy_plan(self.forward);
            fftw_destroy_plan(self.inverse);
            fftw_free(self.real as *mut c_void);
            fftw_free(self.spec as *mut c_void);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Fft2, Kernel, Strategy};
    use super::*;

    /// FFTW's natural-layout spectrum is our transposed one, to round-off.
    #[test]
    fn fftw_agrees_with_the_strided_kernel() {
        let (nx, ny) = (48, 20);
        let f: Vec<f64> = (0..nx * ny).map(|i| ((i * 7919) % 101) as f64 / 101.0).collect();
        let mut w = FftwPair::new(nx, ny, 2, &f);
        let theirs = w.forward().to_vec();
        let mut ours = Fft2::with_strategy(nx, ny, Strategy::new(Kernel::Strided));
        let mut spec = vec![Complex64::default(); ours.spectral_len()];
        ours.forward(&mut f.clone(), &mut spec);
        let nc = nx / 2 + 1;
        for m1 in 0..nc {
            for m2 in 0..ny {
                assert!((spec[m1 * ny + m2] - theirs[m2 * nc + m1]).norm() < 1e-11);
            }
        }
    }
}
