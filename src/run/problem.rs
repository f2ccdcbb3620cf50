//! The problem a run solves, as a scene validates it: the film, the grid, the initial state,
//! the voltage protocol, the scheme and its steps, and the outputs.

use crate::engine::fft::Strategy;
use crate::engine::{lookup, takes_noise, Grid, SchemeError, SchemeInfo, StepSize};
use crate::io::units::Units;
use crate::model::Film;
use crate::protocol::Voltage;

/// The initial perturbation on top of the homogeneous state at E(0).
#[derive(Clone, Debug, PartialEq)]
pub struct Initial {
    /// amplitude of uniform noise in [-noise, noise] at every point
    pub noise: f64,
    /// seed of the noise (ChaCha8)
    pub seed: u64,
    /// (m1, m2, amplitude) of amplitude cos(2 pi (m1 X1/Lx + m2 X2/Ly))
    pub modes: Vec<(i64, i64, f64)>,
}

impl Initial {
    /// How far the initial field can lie from the homogeneous state: noise + sum of |amplitudes|
    /// (a bound; the field lies within lambda3^0 -/+ it, and the scene checks both ends).
    pub fn spread(&self) -> f64 {
        self.noise + self.modes.iter().map(|m| m.2.abs()).sum::<f64>()
    }
}

/// Thermal fluctuations of the flow ([`crate::engine::noise`]): none at temperature 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fluctuations {
    /// T of the Langevin equation (>= 0, in the units of psi times the area in h^2)
    pub temperature: f64,
    /// seed of the noise (ChaCha8 keyed with the seed and the accepted step's index)
    pub seed: u64,
}

/// A validated problem: film, grid, initial state, protocol, scheme and outputs. A scene
/// ([`crate::scene::Scene::parse`]) checks its sections once, and [`Problem::with_steps`] its
/// scheme against its steps; the run takes it as it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// scene name
    pub name: String,
    /// the film
    pub film: Film,
    /// beta of (3.1)
    pub beta: f64,
    /// the periodic grid
    pub grid: Grid,
    /// transform strategy forced by the scene (`grid.fft`); `None`: the fastest for the size
    pub fft: Option<Strategy>,
    /// initial perturbation
    pub initial: Initial,
    /// thermal fluctuations
    pub fluctuations: Fluctuations,
    /// E(t)
    pub voltage: Voltage,
    /// the scheme, a row of [`SCHEMES`](crate::engine::SCHEMES) that takes steps of kind `step`
    pub scheme: &'static SchemeInfo,
    /// fixed or adaptive steps (fixed with thermal fluctuations)
    pub step: StepSize,
    /// final time
    pub t_end: f64,
    /// stop when min lambda3 falls below this (default: 0.1 x the homogeneous value)
    pub runaway_lambda3: Option<f64>,
    /// the dielectric strength: stop at the first output whose true field E / min lambda3
    /// reaches it (scene key `film.breakdown_field`)
    pub breakdown_field: Option<f64>,
    /// simulated time between outputs
    pub every: f64,
    /// attempts (accepted + rejected steps) after which the run ends `failed`
    pub max_steps: u64,
    /// the physical units the scene was written in (`[units]`), in which the summary reports too
    pub units: Option<Units>,
}

/// Default of [`Problem::max_steps`] (scene key `time.max_steps`).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

impl Problem {
    /// The transform strategy of the flow: the scene's, or the fastest for the grid.
    pub fn fft_strategy(&self) -> Strategy {
        self.fft
            .unwrap_or_else(|| Strategy::fastest_for(self.grid.n[0], self.grid.n[1]))
    }

    /// The problem with the scheme named `scheme` taking steps `step`, checked as a scene's
    /// `[time]` and `[fluctuations]` sections are ([`Problem::check_steps`]).
    pub fn with_steps(&self, scheme: &str, step: StepSize) -> Result<Problem, SchemeError> {
        let problem = Problem {
            scheme: lookup(scheme)?,
            step,
            ..self.clone()
        };
        problem.check_steps()?;
        Ok(problem)
    }

    /// Does the scheme take the problem's steps ([`SchemeInfo::takes`]), and do they take its
    /// thermal fluctuations ([`takes_noise`])? A scene's problem does (the scene checks both);
    /// the run asks again of a problem built or edited by hand, on the typed row, so that an
    /// adaptive step never reaches a scheme without an error estimate.
    pub fn check_steps(&self) -> Result<(), SchemeError> {
        self.scheme.takes(&self.step)?;
        if self.fluctuations.temperature > 0.0 {
            takes_noise(&self.step)?;
        }
        Ok(())
    }
}
