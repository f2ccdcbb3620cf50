//! The kernels of the pair as one table, [`KERNELS`]: each kernel's name, what it does, the
//! layout of the spectrum it writes (and so whether the solver can use it), its default block,
//! the blocks the transform benchmark compares, and how its plan is made. Parsing, the names in
//! messages, the planning of [`super::Fft2`] and the benchmark's subjects take their lists from it.

use super::transpose::BLOCK;
use super::{complex, natural, packed, rows, strided, transposed, Pair};

/// The algorithm of a pair; what it is called and does is its row of [`KERNELS`]
/// ([`Kernel::info`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// `transposed`
    Transposed,
    /// `strided`
    Strided,
    /// `packed`
    Packed,
    /// `natural`
    Natural,
    /// `complex`
    Complex,
}

impl Kernel {
    /// Its row of [`KERNELS`].
    pub fn info(self) -> &'static KernelInfo {
        KERNELS
            .iter()
            .find(|k| k.kernel == self)
            .expect("every kernel has a row")
    }

    /// Name in strategy strings.
    pub fn name(self) -> &'static str {
        self.info().name
    }
}

/// Layout of a kernel's spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// half spectrum `[nc, ny]`, the solver's layout
    Transposed,
    /// half spectrum `[ny, nc]`
    Natural,
    /// full spectrum `[nx, ny]`
    Full,
}

/// The plan of a kernel for an `nx x ny` grid with block `block`, parallel or not.
pub(super) type Plan = fn(usize, usize, usize, bool) -> Box<dyn Pair>;

/// One row of the table.
pub struct KernelInfo {
    /// the kernel
    pub kernel: Kernel,
    /// its name in strategy strings (`grid.fft`, `--strategies`)
    pub name: &'static str,
    /// what it does, in one line
    pub description: &'static str,
    /// the layout of the spectrum it writes: the solver takes [`Layout::Transposed`] only
    pub layout: Layout,
    /// the block of [`super::Strategy::new`]: tile edge or band width
    pub block: usize,
    /// the blocks `thinning bench fft` times by default
    pub compared_blocks: &'static [usize],
    /// makes the plan
    pub(super) plan: Plan,
}

impl KernelInfo {
    /// Can the solver use it (does it write the transposed half spectrum)?
    pub fn for_solver(&self) -> bool {
        self.layout == Layout::Transposed
    }
}

/// Default band width of the `strided` and `packed` kernels (see [`super::Strategy::fastest_for`]).
const STRIDED_BAND: usize = 8;

/// On a one-dimensional grid (ny = 1) the row transforms only, else `plan()`.
fn rows_or(nx: usize, ny: usize, parallel: bool, plan: impl FnOnce() -> Box<dyn Pair>) -> Box<dyn Pair> {
    if ny == 1 {
        Box::new(rows::RowsOnly::new(nx, parallel))
    } else {
        plan()
    }
}

/// Every kernel, solver kernels first.
pub static KERNELS: [KernelInfo; 5] = [
    KernelInfo {
        kernel: Kernel::Transposed,
        name: "transposed",
        description: "realfft rows, blocked transpose, in-place column FFTs on the transposed rows",
        layout: Layout::Transposed,
        block: BLOCK,
        compared_blocks: &[8, 16, 32],
        plan: |nx, ny, b, par| rows_or(nx, ny, par, || Box::new(transposed::Transposed::new(nx, ny, b, par))),
    },
    KernelInfo {
        kernel: Kernel::Strided,
        name: "strided",
        description: "realfft rows, column bands gathered into out-of-place FFTs (transposes folded in)",
        layout: Layout::Transposed,
        block: STRIDED_BAND,
        compared_blocks: &[4, 8, 16, 32],
        plan: |nx, ny, b, par| rows_or(nx, ny, par, || Box::new(strided::Strided::new(nx, ny, b, par))),
    },
    KernelInfo {
        kernel: Kernel::Packed,
        name: "packed",
        description: "the field as a complex field of half the width: complex 2D FFT, then one split pass \
                      (odd nx: as strided)",
        layout: Layout::Transposed,
        block: STRIDED_BAND,
        compared_blocks: &[8, 16, 32],
        plan: |nx, ny, b, par| {
            rows_or(nx, ny, par, || {
                if nx.is_multiple_of(2) {
                    Box::new(packed::Packed::new(nx, ny, b, par))
                } else {
                    Box::new(strided::Strided::new(nx, ny, b, par))
                }
            })
        },
    },
    KernelInfo {
        kernel: Kernel::Natural,
        name: "natural",
        description: "reference: four transposes, natural layout (benchmark only)",
        layout: Layout::Natural,
        block: BLOCK,
        compared_blocks: &[BLOCK],
        plan: |nx, ny, b, par| rows_or(nx, ny, par, || Box::new(natural::Natural::new(nx, ny, b, par))),
    },
    KernelInfo {
        kernel: Kernel::Complex,
        name: "complex",
        description: "reference: full complex 2D FFT of the real data (benchmark only)",
        layout: Layout::Full,
        block: BLOCK,
        compared_blocks: &[BLOCK],
        plan: |nx, ny, b, par| Box::new(complex::Complex::new(nx, ny, b, par)),
    },
];

/// The names of the kernels that satisfy `keep`, comma-separated.
pub fn names(keep: impl Fn(&KernelInfo) -> bool) -> String {
    let names: Vec<&str> = KERNELS.iter().filter(|k| keep(k)).map(|k| k.name).collect();
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kernel_has_one_row() {
        for (i, row) in KERNELS.iter().enumerate() {
            assert!(std::ptr::eq(row.kernel.info(), row));
            assert!(KERNELS[..i]
                .iter()
                .all(|k| k.kernel != row.kernel && k.name != row.name));
        }
        assert_eq!(names(KernelInfo::for_solver), "transposed, strided, packed");
    }
}
