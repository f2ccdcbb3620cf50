//! The paper's data, computed from the model (docs/model.md sections 4 and 5.2) and kept as plain
//! structs, so that writing them ([`crate::io::csv`]) and drawing them ([`crate::io::plot`])
//! never touch the physics:
//!
//! - [`table`]: the paper's Table 1, our values beside the published ones and their closed forms;
//! - [`figures`]: the data behind Fig. 4, Fig. 5 and the supplementary figure;
//! - [`theory`]: the linear theory's figures: the precursor and its dispersion relation (Figs. 2
//!   and 3b), the energy landscape (Fig. 6), the threshold map of a constrained film and the
//!   failure map of an unconstrained one;
//! - [`units`]: the factors that draw them in kV and kPa.
//!
//! Pure like the model: nothing here prints or writes files.

pub mod figures;
pub mod table;
pub mod theory;
pub mod units;
