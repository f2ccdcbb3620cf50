//! The time-dependent engine: spectral grid and transforms, the flow (5.1), the stabilised
//! linear operator, the schemes and the stepper (docs/model.md sections 5-6; equation numbers
//! are that document's).

pub mod bounds;
pub mod control;
pub mod fft;
pub mod flow;
pub mod grid;
pub mod memory;
pub mod noise;
pub mod operator;
pub mod pass;
pub mod scheme;
pub mod step_size;
pub mod stepper;

pub use bounds::Bounds;
pub use flow::{Evaluation, Flow, Skips};
pub use grid::{Grid, GridError};
pub use noise::Noise;
pub use pass::Lanes;
pub use scheme::{default_for, lookup, lookup_for, takes_noise, Buffers, Scheme, SchemeError, SchemeInfo, SCHEMES};
pub use step_size::StepSize;
pub use stepper::{Advance, Limits, Stepper, DT_MIN};
