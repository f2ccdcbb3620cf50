//! How the film failed: the failure events of a run read from its history of outputs, the first
//! of them, and the mechanism.
//!
//! The failure events are, at the output where each is first seen:
//! - a runaway and a dielectric breakdown (the run's own endings, handed in by [`Watch::ended`]);
//! - the fold being passed ([`Watch::see`]): the homogeneous lambda3^0, continued from the
//!   previous output, is gone (a neo-Hookean film past its Hessian peak: no branch beyond it)
//!   or has jumped by more than [`BRANCH_JUMP`] of its last value (onto a stiffened branch);
//!   the output's E is the summary's `e_fold`;
//! - localisation: (mean - min lambda3) / mean >= [`LOCAL_DEPTH`] or RMS(lambda3 - mean) / mean
//!   >= [`LOCALISED_BEYOND`]. A thin-thick coexistence is a failure even when the run completes.
//!
//! The first event sets `e_failure` and `t_failure`. The mechanism is `snap-through` when the
//! fold is passed at or before the first localisation or runaway output (a film that loses its
//! branch while uniform and collapses later, or whose coexistence of thin and thick follows a
//! fold, snapped), `localised-thinning` when localisation or a runaway comes first while the
//! branch still exists, `breakdown` when the true field reaches the breakdown field before
//! either (the film was uniform and on its branch), and `none` without an event.
//!
//! Two measures of localisation are needed because the RMS of a few collapsing spots is small
//! however deep they are: the default scene (creasing-spots) runs away with one spot at min
//! lambda3 = 0.09, a tenth of the mean, at RMS / mean = 0.04; a homogeneous film has both near
//! zero.

use serde::Serialize;

use super::Output;

/// RMS(lambda3 - mean) / mean at or above which the film has localised: 5% of the thickness.
pub const LOCALISED_BEYOND: f64 = 0.05;

/// (mean - min lambda3) / mean at or above which the film has localised whatever its RMS:
/// somewhere the film has thinned to half the mean.
pub const LOCAL_DEPTH: f64 = 0.5;

/// Relative change of the homogeneous lambda3^0 between two outputs beyond which the continued
/// state has jumped to another branch. Along one branch lambda3^0 moves by a few tenths of a
/// percent per output of the built-in ramps, and by a few percent in the last outputs before a
/// fold, where it varies like sqrt(E_fold - E); the stiffened branch past a fold lies tens of
/// percent below.
pub const BRANCH_JUMP: f64 = 0.2;

/// How the film failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mechanism {
    /// no failure event
    None,
    /// localisation or a runaway came first, while the homogeneous branch still existed
    LocalisedThinning,
    /// the fold was passed at or before the first localisation or runaway
    SnapThrough,
    /// the true field reached the breakdown field first, on the branch and uniform
    Breakdown,
}

impl std::fmt::Display for Mechanism {
    /// The serde name (as in the summary JSON).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        super::serde_name(self, f)
    }
}

/// The failure read from a run's history (the summary's keys `mechanism`, `e_failure`,
/// `t_failure`, `e_fold`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// none, localised-thinning, snap-through or breakdown
    pub mechanism: Mechanism,
    /// E at the first failure event (null for none)
    pub e_failure: Option<f64>,
    /// time of the first failure event (null for none)
    pub t_failure: Option<f64>,
    /// E at the first output past the fold of the homogeneous branch (null if the path passes none)
    pub e_fold: Option<f64>,
}

/// What a run ended by, as a failure event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// min lambda3 fell below the runaway threshold
    Runaway,
    /// the true field reached the breakdown field
    Breakdown,
}

/// Watches the outputs of a run for its failure events.
///
/// The fold test uses only the homogeneous solve, so it holds for every film and closure, with
/// or without a Hessian peak E_h, and for ramps in either direction.
#[derive(Debug, Default)]
pub struct Watch {
    /// lambda3^0 of the last output that had one
    branch: Option<f64>,
    /// outputs seen (the last seen has index seen - 1)
    seen: usize,
    /// (index, E) of the first output past the fold
    fold: Option<(usize, f64)>,
    /// the output index of the first failure event, and the event
    failure: Option<(usize, Failure)>,
}

impl Watch {
    /// See one output, whose field has mean lambda3 `mean`: the fold and localisation.
    pub fn see(&mut self, output: &Output, mean: f64) {
        self.seen += 1;
        let now = output.lambda3_homogeneous;
        let jumped = self
            .branch
            .is_some_and(|last| now.is_none_or(|l3| (l3 - last).abs() > BRANCH_JUMP * last));
        self.branch = now.or(self.branch);
        if jumped && self.fold.is_none() {
            self.fold = Some((self.seen - 1, output.diagnostics.e));
            self.record(output, Mechanism::SnapThrough);
        }
        if localised(output, mean) {
            self.record(output, Mechanism::LocalisedThinning);
        }
    }

    /// The run ended at the output just seen ([`Watch::see`]) by `ending`: an event there, unless one came before.
    pub fn ended(&mut self, output: &Output, ending: Ending) {
        self.record(
            output,
            match ending {
                Ending::Runaway => Mechanism::LocalisedThinning,
                Ending::Breakdown => Mechanism::Breakdown,
            },
        );
    }

    /// lambda3^0 of the last output seen that had one (past a fold there is none).
    pub fn branch(&self) -> Option<f64> {
        self.branch
    }

    /// The index of the first output past the fold (in the order seen, from 0), if any.
    pub fn fold_index(&self) -> Option<usize> {
        self.fold.map(|f| f.0)
    }

    /// The index of the output of the first failure event, if any.
    pub fn failure_index(&self) -> Option<usize> {
        self.failure.map(|f| f.0)
    }

    /// The failure read from the outputs seen.
    pub fn failure(&self) -> Failure {
        let e_fold = self.fold.map(|f| f.1);
        match self.failure {
            Some((_, f)) => Failure { e_fold, ..f },
            None => Failure {
                mechanism: Mechanism::None,
                e_failure: None,
                t_failure: None,
                e_fold,
            },
        }
    }

    /// An event of `mechanism` at `output`, unless one came before.
    fn record(&mut self, output: &Output, mechanism: Mechanism) {
        let d = &output.diagnostics;
        self.failure.get_or_insert((
            self.seen.saturating_sub(1),
            Failure {
                mechanism,
                e_failure: Some(d.e),
                t_failure: Some(d.t),
                e_fold: None,
            },
        ));
    }
}

/// Whether the film of `output` (mean lambda3 `mean`) has localised: its thinnest point at
/// half the mean or less, or its RMS at [`LOCALISED_BEYOND`] of the mean or more.
pub fn localised(output: &Output, mean: f64) -> bool {
    let d = &output.diagnostics;
    d.amplitude >= LOCALISED_BEYOND * mean || mean - d.min_lambda3 >= LOCAL_DEPTH * mean
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An output at time `t` (E = t) with homogeneous state `l3`, amplitude `amplitude` and its
    /// thinnest point at `min`.
    fn at(t: f64, l3: Option<f64>, amplitude: f64, min: f64) -> Output {
        let mut o = Output::default();
        o.diagnostics.t = t;
        o.diagnostics.e = t;
        o.diagnostics.amplitude = amplitude;
        o.diagnostics.min_lambda3 = min;
        o.lambda3_homogeneous = l3;
        o
    }

    /// Localisation at the boundaries: depth half the mean (0.449 of 0.9 localises, 0.46 does
    /// not) and RMS 5% of the mean (0.0451 of 0.9 localises, 0.0449 does not).
    #[test]
    fn localisation_is_half_the_mean_deep_or_five_percent_rms() {
        let verdict = |amplitude: f64, min: f64| {
            let mut w = Watch::default();
            w.see(&at(1.0, Some(0.9), amplitude, min), 0.9);
            w.failure().mechanism
        };
        assert_eq!(verdict(0.027, 0.09), Mechanism::LocalisedThinning);
        assert_eq!(verdict(0.027, 0.449), Mechanism::LocalisedThinning);
        assert_eq!(verdict(0.027, 0.46), Mechanism::None);
        assert_eq!(verdict(0.0451, 0.8), Mechanism::LocalisedThinning);
        assert_eq!(verdict(0.0449, 0.8), Mechanism::None);
    }

    /// A branch lost while the film is uniform is a snap-through at that output, and a later
    /// collapse (a runaway) leaves it so; e_fold is the output's E.
    #[test]
    fn a_branch_lost_while_uniform_then_a_collapse_is_a_snap_through_at_the_fold() {
        let mut w = Watch::default();
        w.see(&at(0.0, Some(0.62), 1e-6, 0.62), 0.62);
        w.see(&at(1.0, Some(0.60), 1e-6, 0.60), 0.60);
        w.see(&at(2.0, None, 1e-6, 0.59), 0.59);
        w.see(&at(3.0, None, 0.1, 0.01), 0.3);
        w.ended(&at(3.0, None, 0.1, 0.01), Ending::Runaway);
        let f = w.failure();
        assert_eq!(
            (f.mechanism, f.e_failure, f.t_failure, f.e_fold),
            (Mechanism::SnapThrough, Some(2.0), Some(2.0), Some(2.0))
        );
        assert_eq!(w.fold_index(), Some(2));
    }

    /// A jump onto a stiffened branch (0.6 -> 0.3) with a coexistence of thin and thick after
    /// it is a snap-through at the jump, though the run completes and the mean does not fall.
    #[test]
    fn a_coexistence_after_a_jump_is_a_snap_through() {
        let mut w = Watch::default();
        w.see(&at(0.0, Some(0.62), 1e-6, 0.62), 0.62);
        w.see(&at(1.0, Some(0.60), 1e-6, 0.60), 0.60);
        w.see(&at(2.0, Some(0.021), 1e-3, 0.58), 0.61);
        w.see(&at(3.0, Some(0.021), 0.2, 0.022), 0.7);
        let f = w.failure();
        assert_eq!(
            (f.mechanism, f.e_failure, f.e_fold),
            (Mechanism::SnapThrough, Some(2.0), Some(2.0))
        );
    }

    /// Localisation on the branch comes first: localised thinning, and a fold passed later
    /// is still reported as e_fold.
    #[test]
    fn localisation_before_the_fold_is_localised_thinning() {
        let mut w = Watch::default();
        w.see(&at(0.0, Some(0.65), 1e-6, 0.65), 0.65);
        w.see(&at(1.0, Some(0.64), 0.04, 0.3), 0.64);
        w.see(&at(2.0, None, 0.2, 0.1), 0.6);
        let f = w.failure();
        assert_eq!(
            (f.mechanism, f.e_failure, f.e_fold),
            (Mechanism::LocalisedThinning, Some(1.0), Some(2.0))
        );
    }

    /// A breakdown of a uniform film on its branch is its own mechanism; a runaway is localised
    /// thinning; neither overrides an earlier event; no event is none.
    #[test]
    fn the_run_ends_are_events_unless_one_came_before() {
        let o = at(1.0, Some(0.9), 1e-6, 0.9);
        let ended = |ending: Ending| {
            let mut w = Watch::default();
            w.see(&o, 0.9);
            w.ended(&o, ending);
            w.failure().mechanism
        };
        assert_eq!(ended(Ending::Breakdown), Mechanism::Breakdown);
        assert_eq!(ended(Ending::Runaway), Mechanism::LocalisedThinning);
        let mut w = Watch::default();
        w.see(&o, 0.9);
        assert_eq!(w.failure().mechanism, Mechanism::None);
        w.see(&at(2.0, None, 1e-6, 0.8), 0.8);
        w.ended(&at(2.0, None, 1e-6, 0.8), Ending::Breakdown);
        assert_eq!(w.failure().mechanism, Mechanism::SnapThrough);
    }
}
