//! How a run chooses its steps: a fixed dt, or adaptive steps under a tolerance. The schemes'
//! table ([`super::scheme`]) checks that a scheme can take the kind asked for; the stepper
//! ([`super::stepper`]) takes the steps.

/// Fixed step or adaptive with a tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepSize {
    /// constant dt
    Fixed(f64),
    /// PI control on the scheme's embedded estimate, starting from `initial`
    Adaptive {
        /// tolerance on the RMS local error of lambda3
        tolerance: f64,
        /// first trial step
        initial: f64,
    },
}
