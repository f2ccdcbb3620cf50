//! Reference kernel `natural` (benchmark only): the straightforward pair with four transposes,
//! the spectrum in the natural row-major layout `[ny, nc]`. Forward: the `transposed` kernel,
//! then one more blocked transpose back; inverse: a transpose, then the `transposed` inverse.

use rustfft::num_complex::Complex64;

use super::transpose::transpose;
use super::transposed::Transposed;
use super::Pair;

/// The `transposed` kernel and a spectrum-sized buffer in its layout.
pub(super) struct Natural {
    ny: usize,
    nc: usize,
    block: usize,
    parallel: bool,
    inner: Transposed,
    /// the spectrum in the transposed layout `[nc, ny]`
    t: Vec<Complex64>,
}

impl Natural {
    pub(super) fn new(nx: usize, ny: usize, block: usize, parallel: bool) -> Self {
        let nc = nx / 2 + 1;
        Self {
            ny,
            nc,
            block,
            parallel: super::split::parts(parallel) > 1,
            inner: Transposed::new(nx, ny, block, parallel),
            t: vec![Complex64::default(); nc * ny],
        }
    }
}

impl Pair for Natural {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        self.inner.forward(real, &mut self.t);
        transpose(&self.t, spec, self.nc, self.ny, self.block, self.parallel);
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        transpose(spec, &mut self.t, self.ny, self.nc, self.block, self.parallel);
        self.inner.inverse(&mut self.t, real);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_against_naive;
    use super::super::{Kernel, Strategy};

    #[test]
    fn natural_matches_naive_dft() {
        for parallel in [false, true] {
            check_against_naive(Strategy {
                kernel: Kernel::Natural,
                block: 16,
                parallel,
            });
        }
    }
}
