//! The model of docs/model.md sections 1-4 and 5.2: materials, film energies, thresholds
//! and the linear theory of a homogeneous state.
//! Everything here is pure: no printing, no files.

pub mod error;
pub mod film;
pub mod jet;
pub mod long_wave;
pub mod material;
pub mod pointwise;
pub mod roots;
pub mod stability;
pub mod table;
pub mod threshold;

pub use error::{ModelError, ModelWarning, Result};
pub use film::{Closure, Density, Film};
pub use jet::Jet;
pub use material::Material;
pub use pointwise::{Pointwise, Roots, Visit};
pub use stability::{Linearisation, Precursor, Shape};
pub use threshold::{
    constrained_onset, ec_incompressible, ec_uniaxial_creasing, Branch, ConstrainedOnset, Direction, Mechanism,
    UnconstrainedOnset,
};
