//! The model of `../shared/MODEL.md` sections 1-4 and 5.2: materials, film energies, thresholds
//! and the linear theory of a homogeneous state.
//! Everything here is pure: no printing, no files.

pub mod error;
pub mod film;
pub mod jet;
pub mod linear;
pub mod material;
pub mod pointwise;
pub mod roots;
pub mod threshold;

pub use error::{ModelError, Result};
pub use film::{Closure, Density, Film};
pub use jet::Jet;
pub use linear::{Linearisation, Precursor, Shape};
pub use material::Material;
pub use pointwise::{Pointwise, Roots, Visit};
pub use threshold::{
    constrained_onset, ec_incompressible, ec_uniaxial_creasing, Branch, ConstrainedOnset, Direction, Mechanism,
    UnconstrainedOnset,
};
