//! What the classical route makes of a shot: the 1-wave analysis of its gauge record (Eq. 8,
//! homogeneous, frictionless, inertia-free specimen) beside the fitted law, driven uniaxially
//! at the shot's measured plateau strain rate and initial temperature. The gap between the two
//! is the bias that fitting through the model removes.

use crate::calibrate::objective::curve_stress;
use crate::calibrate::{CalibrateError, Curve, CurveKind};
use crate::material::RateMeasure;
use crate::shpb::analysis::case_setup;
use crate::shpb::ModelError;
use crate::signal::{analyze, GaugeSignals, SignalError};

use super::target::Signal;
use super::ShotFit;

/// A shot's 1-wave curve and the fitted law at its conditions.
#[derive(Clone, Debug, PartialEq)]
pub struct OneWave {
    /// True strain of the loading branch of the 1-wave curve.
    pub strain_true: Vec<f64>,
    /// Its true stress, Pa.
    pub stress_true: Vec<f64>,
    /// The fitted law at those strains, Pa.
    pub law: Vec<f64>,
    /// The plateau's mean engineering strain rate, 1/s.
    pub strain_rate: f64,
    /// The specimen's initial temperature, K.
    pub temperature: f64,
}

/// Why a shot has no 1-wave curve.
#[derive(Debug, thiserror::Error)]
pub enum NoOneWave {
    /// A force target: the record has no gauge signals.
    #[error("the record has no gauge signals")]
    NoGauges,
    /// The shot's case gives no rig to analyse with.
    #[error(transparent)]
    Rig(#[from] ModelError),
    /// The analysis of the record failed (e.g. it finds no pulse).
    #[error(transparent)]
    Analysis(#[from] SignalError),
    /// The analysed curve or the law on it cannot be formed.
    #[error(transparent)]
    Curve(#[from] CalibrateError),
}

/// The 1-wave curve of `shot`'s record beside its fitted law, or why there is none (a force
/// target, or an analysis that finds no pulse).
pub fn one_wave(shot: &ShotFit) -> Result<OneWave, NoOneWave> {
    let column =
        |s: Signal| shot.target.signals.iter().find(|(k, _)| *k == s).map(|(_, v)| v.clone());
    let (Some(incident), Some(transmitted)) =
        (column(Signal::IncidentGauge), column(Signal::TransmittedGauge))
    else {
        return Err(NoOneWave::NoGauges);
    };
    let gauges = GaugeSignals { time: shot.target.time.clone(), incident, transmitted };
    let setup = case_setup(&shot.case)?;
    let analysis = analyze(&gauges, &setup)?;
    let strain_rate = analysis.summary().strain_rate_plateau;
    let r = &analysis.response;
    let mut strain_true = Vec::new();
    let mut stress_true = Vec::new();
    for (e, s) in r.strain_true.iter().zip(&r.stress_true) {
        if *e > strain_true.last().copied().unwrap_or(0.0) {
            strain_true.push(*e);
            stress_true.push(*s);
        }
    }
    let temperature = shot.case.material.initial_temperature;
    let curve = Curve::new(CurveKind::True, strain_true.clone(), vec![1.0; strain_true.len()])
        .and_then(|c| {
            Curve { rate_measure: RateMeasure::Engineering, ..c }
                .at(Some(strain_rate), Some(temperature))
        })?;
    let law = curve_stress(&shot.case.material, &curve)?;
    Ok(OneWave { strain_true, stress_true, law, strain_rate, temperature })
}

/// The curves a fit covered, for the range its material cards state: the campaign's
/// homogeneous tests and, per shot with gauge records, its 1-wave curve at the shot's plateau
/// strain rate and temperature (a shot without gauges covers no curve here).
pub fn covered_curves(fit: &super::ModelFit) -> Vec<Curve> {
    let mut curves: Vec<Curve> = fit.curves.iter().map(|(test, _, _)| test.curve.clone()).collect();
    for shot in &fit.shots {
        let Ok(w) = one_wave(shot) else { continue };
        let curve = Curve::new(CurveKind::True, w.strain_true, w.stress_true).and_then(|c| {
            Curve { rate_measure: RateMeasure::Engineering, ..c }
                .at(Some(w.strain_rate), Some(w.temperature))
        });
        curves.extend(curve.ok());
    }
    curves
}
