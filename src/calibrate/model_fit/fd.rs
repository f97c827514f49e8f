//! Finite-difference Jacobian of the scaled residuals with respect to the coordinates `u`, with
//! the runs of one Jacobian (n + 1 forward, 2n + 1 central) evaluated as one parallel batch.
//!
//! The step: with the run's noise level ε (RMS of the scaled residuals' round-off, see
//! [`super::evaluate::Evaluator::noise`]) and curvatures of order 1 in `u` (a unit of `u` is a
//! relative change of order 1 of a force of scaled size 1), the steps that balance truncation
//! and noise errors are `h = 2 √ε` (forward) and `h = ε^(1/3)` (central) (Gill, Murray & Wright,
//! Practical Optimization, 1981, section 8.6), clamped to [[`MIN_STEP`], [`MAX_STEP`]]: the
//! reordering noise is a lower bound on the noise a parameter change causes.

use std::rc::Rc;

use nalgebra::{DMatrix, DVector};

use super::evaluate::{Evaluator, Outcome};
use super::ModelFitError;

/// Smallest step chosen from a noise level.
pub const MIN_STEP: f64 = 1e-6;
/// Largest step chosen from a noise level (and largest a user may give,
/// [`crate::limits::FD_STEP`]).
pub const MAX_STEP: f64 = crate::limits::FD_STEP.max;

/// Forward or central differences.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scheme {
    /// `(r(u + h e_k) − r(u)) / h`: n + 1 runs per Jacobian.
    #[default]
    Forward,
    /// `(r(u + h e_k) − r(u − h e_k)) / 2h`: 2n + 1 runs per Jacobian.
    Central,
}

impl Scheme {
    /// `forward` or `central`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Central => "central",
        }
    }

    /// The step for noise level `noise` (see the module docs).
    pub fn step_for_noise(self, noise: f64) -> f64 {
        let h = match self {
            Self::Forward => 2.0 * noise.sqrt(),
            Self::Central => noise.cbrt(),
        };
        h.clamp(MIN_STEP, MAX_STEP)
    }
}

impl std::str::FromStr for Scheme {
    type Err = ModelFitError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "forward" => Ok(Self::Forward),
            "central" => Ok(Self::Central),
            other => Err(ModelFitError::BadOption(format!("--fd {other}: use forward or central"))),
        }
    }
}

/// The residuals and their Jacobian at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The point, in coordinates `u`.
    pub u: Vec<f64>,
    /// Scaled residuals there.
    pub residuals: Vec<f64>,
    /// Objective `½ mean(r²)` there.
    pub cost: f64,
    /// `∂r_j / ∂u_k`, residuals × parameters.
    pub jacobian: DMatrix<f64>,
}

impl Linearization {
    /// Gradient of the objective with respect to `u`: `Jᵀ r / N`.
    pub fn gradient(&self) -> Vec<f64> {
        let n = self.residuals.len() as f64;
        (0..self.jacobian.ncols())
            .map(|k| {
                self.jacobian.column(k).iter().zip(&self.residuals).map(|(j, r)| j * r).sum::<f64>()
                    / n
            })
            .collect()
    }
}

/// The residuals at `u` and their Jacobian by `scheme` with step `h`. A difference point that
/// would leave the box of the coordinates, or whose run fails (unstable, or outside the model),
/// is replaced by the point on the other side (a one-sided difference); the Jacobian fails only
/// if both sides of a parameter fail or the centre does.
pub fn linearize(
    eval: &Evaluator,
    u: &[f64],
    scheme: Scheme,
    h: f64,
) -> Result<Linearization, ModelFitError> {
    let n = u.len();
    let coordinates = eval.coordinates();
    let shifted = |k: usize, sign: f64| {
        let mut v = u.to_vec();
        v[k] += sign * h;
        coordinates.contains(&v).then_some(v)
    };
    // First the centre and each parameter's preferred sides, then the other side where a
    // preferred one is missing or failed.
    let sides: Vec<Vec<f64>> = match scheme {
        Scheme::Forward => vec![1.0],
        Scheme::Central => vec![1.0, -1.0],
    }
    .into_iter()
    .map(|sign| vec![sign; n])
    .collect();
    let mut points = vec![u.to_vec()];
    let mut asked: Vec<(usize, f64)> = Vec::new();
    for signs in &sides {
        for (k, &sign) in signs.iter().enumerate() {
            if let Some(v) = shifted(k, sign) {
                points.push(v);
                asked.push((k, sign));
            }
        }
    }
    let outcomes = eval.evaluate(&points)?;
    let centre = match outcomes[0].as_ref() {
        Outcome::Ok(e) => e,
        Outcome::Failed(why) => {
            return Err(ModelFitError::Gradient(format!("the run at the centre failed: {why}")))
        }
    };
    let mut plus: Vec<Option<Rc<Outcome>>> = vec![None; n];
    let mut minus: Vec<Option<Rc<Outcome>>> = vec![None; n];
    for (&(k, sign), outcome) in asked.iter().zip(&outcomes[1..]) {
        let slot = if sign > 0.0 { &mut plus[k] } else { &mut minus[k] };
        *slot = Some(Rc::clone(outcome));
    }
    let ok = |o: &Option<Rc<Outcome>>| matches!(o.as_deref(), Some(Outcome::Ok(_)));
    let missing: Vec<(usize, f64)> = (0..n)
        .filter(|&k| !ok(&plus[k]) && !ok(&minus[k]))
        .map(|k| (k, if plus[k].is_none() && minus[k].is_some() { 1.0 } else { -1.0 }))
        .filter(|&(k, sign)| shifted(k, sign).is_some())
        .collect();
    if !missing.is_empty() {
        let other: Vec<Vec<f64>> =
            missing.iter().filter_map(|&(k, sign)| shifted(k, sign)).collect();
        for (&(k, sign), outcome) in missing.iter().zip(eval.evaluate(&other)?) {
            let slot = if sign > 0.0 { &mut plus[k] } else { &mut minus[k] };
            *slot = Some(outcome);
        }
    }
    let mut jacobian = DMatrix::zeros(centre.residuals.len(), n);
    for k in 0..n {
        let c = &centre.residuals;
        let column = match (plus[k].as_deref(), minus[k].as_deref()) {
            (Some(Outcome::Ok(p)), Some(Outcome::Ok(m))) => {
                difference(&p.residuals, &m.residuals, 2.0 * h)
            }
            (Some(Outcome::Ok(p)), _) => difference(&p.residuals, c, h),
            (_, Some(Outcome::Ok(m))) => difference(c, &m.residuals, h),
            (failed, other) => {
                let why = [failed, other]
                    .into_iter()
                    .find_map(|o| match o {
                        Some(Outcome::Failed(why)) => Some(why.clone()),
                        _ => None,
                    })
                    .unwrap_or_else(|| "both sides are outside its range".into());
                return Err(ModelFitError::Gradient(format!(
                    "both difference runs of {} failed: {why}",
                    coordinates.name(k)
                )));
            }
        };
        jacobian.set_column(k, &DVector::from_vec(column));
    }
    Ok(Linearization {
        u: u.to_vec(),
        residuals: centre.residuals.clone(),
        cost: centre.cost,
        jacobian,
    })
}

/// `(a − b) / width`, element by element.
fn difference(a: &[f64], b: &[f64], width: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(a, b)| (a - b) / width).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_balance_truncation_and_noise_within_their_clamps() {
        assert!((Scheme::Forward.step_for_noise(1e-8) - 2e-4).abs() < 1e-15);
        assert!((Scheme::Central.step_for_noise(1e-9) - 1e-3).abs() < 1e-15);
        assert_eq!(Scheme::Forward.step_for_noise(0.0), MIN_STEP);
        assert_eq!(Scheme::Central.step_for_noise(1.0), MAX_STEP);
        assert!("backward".parse::<Scheme>().unwrap_err().to_string().contains("--fd backward"));
    }
}
