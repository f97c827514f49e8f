//! What a model fit matches: the shots (a case and its measured record each) and the
//! homogeneous tests (curves) of a campaign, prepared for residuals.
//!
//! Residuals, shot after shot and signal after signal, then curve after curve:
//! `r = √w · (model − measured) / σ`, with `w` the record's weight and `σ` its noise level
//! (given, or estimated: [`super::noise`]). At the parameters that made the records, `r` is the
//! records' noise in units of itself, so the objective `½ mean(r²)` is near ½ and every record
//! weighs by how well it was measured.

use crate::calibrate::curve::{fit_warnings, TestConditions};
use crate::calibrate::objective::curve_stress;
use crate::calibrate::Curve;
use crate::material::MaterialParams;
use crate::shpb::Case;

use super::noise::{estimate, Noise, NoiseSource};
use super::target::{Align, Comparison, EvaluationFailure, ModelCurves, Signal, Target, Window};
use super::ModelFitError;

/// One shot: the case that models it and the record it is fitted to.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    /// A name for outputs (a folder name: letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// The case of the shot (rig, striker, specimen, temperature, law, contact).
    pub case: Case,
    /// The measured record.
    pub target: Target,
    /// Residual window; `None`: the whole record.
    pub window: Option<Window>,
    /// How model and record are put on one time axis (before a fitted delay).
    pub align: Align,
    /// Weight of the shot's residuals (> 0).
    pub weight: f64,
    /// Fit a trigger delay between record and model.
    pub time_offset: bool,
    /// The record's noise level in the signals' unit; `None`: estimated per signal.
    pub noise: Option<f64>,
}

/// One homogeneous test (a quasi-static machine's curve, say), fitted through the uniaxial
/// driver of the law.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveTest {
    /// A name for outputs.
    pub name: String,
    /// The curve with its strain rate and temperature.
    pub curve: Curve,
    /// Weight of its residuals (> 0).
    pub weight: f64,
    /// Its stress noise, Pa; `None`: estimated.
    pub noise: Option<f64>,
}

/// The records of one fit.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Campaign {
    /// The shots (at least one).
    pub shots: Vec<Shot>,
    /// The homogeneous tests.
    pub curves: Vec<CurveTest>,
}

impl Campaign {
    /// The [`fit_warnings`] of its shots (their cases' initial temperatures) and curves, over
    /// the first shot's material (the law every record is fitted with).
    pub fn warnings(&self) -> Vec<String> {
        let Some(base) = self.shots.first().map(|s| &s.case.material) else { return Vec::new() };
        let shots = self.shots.iter().map(|s| TestConditions {
            name: format!("shot `{}`", s.name),
            strain_rate: None,
            temperature: s.case.material.initial_temperature,
        });
        let curves = self
            .curves
            .iter()
            .map(|c| c.curve.test_conditions(&format!("curve `{}`", c.name), base));
        fit_warnings(&shots.chain(curves).collect::<Vec<_>>(), base)
    }
}

/// A shot prepared for residuals.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedShot {
    /// The comparison of the record with a run.
    pub comparison: Comparison,
    /// Noise per signal.
    pub noise: Vec<Noise>,
    weight: f64,
}

/// A curve prepared for residuals.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedCurve {
    /// Its noise.
    pub noise: Noise,
    weight: f64,
}

/// The campaign prepared for residuals: comparisons and noise levels.
#[derive(Clone, Debug, PartialEq)]
pub struct Prepared {
    /// Per shot.
    pub shots: Vec<PreparedShot>,
    /// Per curve.
    pub curves: Vec<PreparedCurve>,
}

impl Prepared {
    /// Prepare `campaign` for a fit of `parameters` unknowns.
    pub fn new(campaign: &Campaign, parameters: usize) -> Result<Self, ModelFitError> {
        let shots = campaign
            .shots
            .iter()
            .map(|shot| {
                let comparison =
                    Comparison::new(shot.target.clone(), shot.window, shot.align, parameters)
                        .map_err(|e| in_shot(&shot.name, e))?;
                let noise = shot
                    .target
                    .signals
                    .iter()
                    .map(|(_, values)| noise_of(values, shot.noise))
                    .collect();
                Ok(PreparedShot { comparison, noise, weight: shot.weight })
            })
            .collect::<Result<Vec<_>, ModelFitError>>()?;
        let curves = campaign
            .curves
            .iter()
            .map(|c| PreparedCurve { noise: noise_of(&c.curve.stress, c.noise), weight: c.weight })
            .collect();
        Ok(Self { shots, curves })
    }

    /// Number of residuals.
    pub fn len(&self, campaign: &Campaign) -> usize {
        let shots: usize = self.shots.iter().map(|s| s.comparison.len()).sum();
        shots + campaign.curves.iter().map(|c| c.curve.len()).sum::<usize>()
    }

    /// The residuals of the shots' models `shots` and the curves' model stresses `curves`.
    pub fn residuals(
        &self,
        campaign: &Campaign,
        shots: &[ModelCurves],
        curves: &[Vec<f64>],
    ) -> Vec<f64> {
        let mut r = Vec::with_capacity(self.len(campaign));
        for (prepared, model) in self.shots.iter().zip(shots) {
            let sigmas: Vec<f64> = prepared.noise.iter().map(|n| n.sigma).collect();
            r.extend(prepared.comparison.weighted_residuals(model, &sigmas, prepared.weight));
        }
        for ((prepared, test), stress) in self.curves.iter().zip(&campaign.curves).zip(curves) {
            let factor = prepared.weight.sqrt() / prepared.noise.sigma;
            r.extend(stress.iter().zip(&test.curve.stress).map(|(m, y)| factor * (m - y)));
        }
        r
    }
}

/// The model stress of every curve of `campaign` for `material`, or why the driver failed.
pub fn curve_models(
    campaign: &Campaign,
    material: &MaterialParams,
) -> Result<Vec<Vec<f64>>, EvaluationFailure> {
    let stress = |c: &CurveTest| {
        curve_stress(material, &c.curve)
            .map_err(|source| EvaluationFailure::Curve { name: c.name.clone(), source })
    };
    campaign.curves.iter().map(stress).collect()
}

/// The noise of one record: given, or estimated.
fn noise_of(values: &[f64], given: Option<f64>) -> Noise {
    match given {
        Some(sigma) => Noise { sigma, source: NoiseSource::Given, samples: 0 },
        None => estimate(values),
    }
}

/// `e` with the shot's name in front.
fn in_shot(name: &str, e: ModelFitError) -> ModelFitError {
    match e {
        ModelFitError::Target(m) => ModelFitError::Target(format!("shot {name}: {m}")),
        other => other,
    }
}

/// The signals every shot of `campaign` fits, in the first shot's order.
pub fn signal_names(campaign: &Campaign) -> Vec<Signal> {
    let mut signals: Vec<Signal> = Vec::new();
    for shot in &campaign.shots {
        for s in shot.target.signal_list() {
            if !signals.contains(&s) {
                signals.push(s);
            }
        }
    }
    signals
}
