//! PI step-size control on an embedded error estimate (Gustafsson 1991; Hairer & Wanner,
//! Solving ODEs II, IV.2): with err the estimate over the tolerance and k = (order of the
//! estimate) + 1, accept when err <= 1 and propose
//! dt_new = dt * clamp(0.9 err^(-0.7/k) err_prev^(0.4/k), 0.2, 5); on rejection
//! dt_new = dt * max(0.2, 0.9 err^(-1/k)).

/// State of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    /// tolerance on the RMS local error (lambda3 units)
    pub tolerance: f64,
    /// k = order of the embedded estimate + 1
    k: f64,
    err_prev: f64,
}

/// The controller's verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// keep the step; next dt
    Accept(f64),
    /// redo the step with this dt
    Reject(f64),
}

impl Controller {
    /// A controller for an estimate of local order `estimate_order + 1`.
    pub fn new(tolerance: f64, estimate_order: u32) -> Self {
        Self {
            tolerance,
            k: estimate_order as f64 + 1.0,
            err_prev: 1.0,
        }
    }

    /// Judge a step of size `dt` with error estimate `estimate`.
    pub fn judge(&mut self, dt: f64, estimate: f64) -> Verdict {
        let err = (estimate / self.tolerance).max(1e-10);
        if err > 1.0 {
            return Verdict::Reject(dt * (0.9 * err.powf(-1.0 / self.k)).max(0.2));
        }
        let fac = 0.9 * err.powf(-0.7 / self.k) * self.err_prev.powf(0.4 / self.k);
        self.err_prev = err;
        Verdict::Accept(dt * fac.clamp(0.2, 5.0))
    }
}
