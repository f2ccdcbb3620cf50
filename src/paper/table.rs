//! Table 1 of the paper (MODEL 4): the published experiments and other theories beside our
//! values, computed from the model and compared with their closed forms.

use std::fmt;

use serde::Serialize;

use crate::model::{constrained_onset, Branch, Closure, Material, ModelError, Result};

/// A published value or range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Published {
    /// as printed in the paper, e.g. `0.680` or `0.678-0.686`
    pub text: &'static str,
    /// lower end (the value itself when it is not a range)
    pub low: f64,
    /// upper end
    pub high: f64,
}

/// A closed form of a computed value, and of the stretch where it is reached.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClosedForm {
    /// the field, as a formula
    pub e_c: &'static str,
    /// its value
    pub e_c_value: f64,
    /// the stretch, as a formula (if the value is reached at a stretch found on a branch)
    pub lambda: Option<&'static str>,
    /// its value
    pub lambda_value: Option<f64>,
}

/// One cell of the table: who, what was published, what we compute for it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Entry {
    /// method (experiment, FEM, Hessian, catastrophic thinning)
    pub method: &'static str,
    /// where the published value comes from (the paper's citation key)
    pub source: &'static str,
    /// the value as published
    pub published: Published,
    /// our value from the model, where the method is one we implement
    pub e_c: Option<f64>,
    /// the loading stretch of our value
    pub lambda: Option<f64>,
    /// the closed form of our value
    pub closed_form: Option<ClosedForm>,
}

/// A column of the paper's table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Case {
    /// the case
    pub case: &'static str,
    /// film and loading
    pub setting: &'static str,
    /// experiments
    pub experiment: Entry,
    /// previous theory
    pub other_theory: Entry,
    /// this theory, E_c of (4.1)
    pub this_theory: Entry,
}

/// Table 1.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// its cases, creasing then pull-in
    pub cases: Vec<Case>,
}

/// Compute Table 1 from the model: creasing by [`constrained_onset`] at lambda1 = lambda2 = 1
/// (incompressible), pull-in by the onset of the neo-Hookean equibiaxial branch without dead load.
pub fn table_one() -> Result<Table> {
    let nh = Material::NeoHookean;
    Ok(Table {
        cases: vec![creasing(&nh)?, pullin(nh)?],
    })
}

/// A published value given as one number.
fn single(text: &'static str, v: f64) -> Published {
    Published { text, low: v, high: v }
}

/// The creasing case: a constrained film without pre-stretch.
fn creasing(nh: &Material) -> Result<Case> {
    let creasing = constrained_onset(nh, 1.0, 1.0, None)?;
    Ok(Case {
        case: "creasing, no pre-stretch",
        setting: "constrained film, neo-Hookean, lambda1 = lambda2 = 1",
        experiment: Entry {
            method: "measured",
            source: "[WaEE11], Fig. 3b",
            published: single("0.85", 0.85),
            e_c: None,
            lambda: None,
            closed_form: None,
        },
        other_theory: Entry {
            method: "FEM",
            source: "[WaEE11], Fig. 4b",
            published: single("1.03", 1.03),
            e_c: None,
            lambda: None,
            closed_form: None,
        },
        this_theory: Entry {
            method: "catastrophic thinning, eq. (4.1)",
            source: "the paper's eq. (2)",
            published: single("0.816", 0.816),
            e_c: Some(creasing.e_c),
            lambda: Some(1.0),
            closed_form: Some(ClosedForm {
                e_c: "sqrt(2/3)",
                e_c_value: (2.0f64 / 3.0).sqrt(),
                lambda: None,
                lambda_value: None,
            }),
        },
    })
}

/// The pull-in case: an unconstrained equibiaxial film without dead load, its Hessian peak the
/// other theory's value.
fn pullin(nh: Material) -> Result<Case> {
    let pullin = Branch::new(nh, Closure::Equibiaxial { dead_load: 0.0 })?.onset()?;
    let (lambda_h, e_h) = match (pullin.lambda_hessian, pullin.e_hessian) {
        (Some(l), Some(e)) => (l, e),
        _ => {
            return Err(ModelError::NoRoot {
                what: "peak of E0",
                variable: "lambda",
                from: pullin.lambda_unloaded,
                to: f64::INFINITY,
            })
        }
    };
    Ok(Case {
        case: "pull-in, no dead load",
        setting: "unconstrained film, neo-Hookean, equibiaxial, s = 0",
        experiment: Entry {
            method: "measured",
            source: "[Pelr98]",
            published: Published {
                text: "0.678-0.686",
                low: 0.678,
                high: 0.686,
            },
            e_c: None,
            lambda: None,
            closed_form: None,
        },
        other_theory: Entry {
            method: "Hessian (peak of E0, snap-through)",
            source: "[Suo1]",
            published: single("0.687", 0.687),
            e_c: Some(e_h),
            lambda: Some(lambda_h),
            closed_form: Some(ClosedForm {
                e_c: "sqrt(3)/2 * 2^(-1/3)",
                e_c_value: 0.75f64.sqrt() * 2f64.powf(-1.0 / 3.0),
                lambda: Some("2^(1/3)"),
                lambda_value: Some(2f64.cbrt()),
            }),
        },
        this_theory: Entry {
            method: "catastrophic thinning, crossing of E0 with E_c (4.1)",
            source: "the paper's eq. (2)",
            published: single("0.680", 0.680),
            e_c: Some(pullin.e_c),
            lambda: Some(pullin.lambda_at_onset),
            closed_form: Some(ClosedForm {
                e_c: "sqrt(2)/3^(2/3)",
                e_c_value: 2f64.sqrt() / 3f64.powf(2.0 / 3.0),
                lambda: Some("3^(1/6)"),
                lambda_value: Some(3f64.powf(1.0 / 6.0)),
            }),
        },
    })
}

impl fmt::Display for Entry {
    /// e.g. `0.679883 catastrophic thinning ... at lambda = 1.200937; paper 0.680; closed form ...`,
    /// or the published value and its source where we compute nothing.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Some(e) = self.e_c else {
            return write!(f, "{:<12} {}, {}", self.published.text, self.method, self.source);
        };
        write!(f, "{e:<12.6} {}", self.method)?;
        if let Some(l) = self
            .lambda
            .filter(|_| self.closed_form.is_some_and(|c| c.lambda.is_some()))
        {
            write!(f, " at lambda = {l:.6}")?;
        }
        write!(f, "; paper {}", self.published.text)?;
        if let Some(c) = self.closed_form {
            write!(f, "; closed form {} = {:.6}", c.e_c, c.e_c_value)?;
            if let (Some(lf), Some(lv)) = (c.lambda, c.lambda_value) {
                write!(f, " at lambda = {lf} = {lv:.6}")?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "Table 1 (Zurlo et al.): critical field E_c = sqrt(eps/mu) V_c / h")?;
        writeln!(
            f,
            "experiment and other theory as published; our values computed from the model"
        )?;
        for c in &self.cases {
            writeln!(f)?;
            writeln!(f, "{} ({})", c.case, c.setting)?;
            writeln!(f, "  experiment    {}", c.experiment)?;
            writeln!(f, "  other theory  {}", c.other_theory)?;
            writeln!(f, "  this theory   {}", c.this_theory)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every computed value agrees with its closed form to 1e-9.
    #[test]
    fn computed_values_match_their_closed_forms() {
        let t = table_one().unwrap();
        assert_eq!(t.cases.len(), 2);
        for case in &t.cases {
            for entry in [case.other_theory, case.this_theory] {
                let (Some(e), Some(c)) = (entry.e_c, entry.closed_form) else {
                    continue;
                };
                assert!((e - c.e_c_value).abs() < 1e-9, "{}: {e} vs {}", case.case, c.e_c_value);
                if let (Some(l), Some(lv)) = (entry.lambda, c.lambda_value) {
                    assert!((l - lv).abs() < 1e-9, "{}: lambda {l} vs {lv}", case.case);
                }
                // and rounds to the published value
                assert!((e - entry.published.low).abs() < 5e-4, "{}: {e}", case.case);
            }
        }
    }
}
