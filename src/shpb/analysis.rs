//! How far the classical analysis misreads the material: a bar-loaded case analyses its own
//! gauge signals as `analyze` does (Savitzky–Golay, pulse alignment, 1-wave Eq. 8) and compares
//! the analysed true stress with the material's homogeneous uniaxial-stress curve (the `curve`
//! code path, [`uniaxial_curve`]) at the same true strain.
//!
//! The comparison runs over the plastic range: from [`COMPARE_FROM_TRUE_STRAIN`] (well past
//! the yield strain and the first ring-up of the specimen) to [`COMPARE_TO_FRACTION`] of the
//! largest analysed strain, which it first reaches (beyond, the pulse ends and the specimen
//! unloads elastically, which the monotonic curve does not describe). A rate-dependent law's
//! homogeneous curve is driven at the mean analysed true strain rate of that range, from the
//! material's initial temperature.

use super::case::Case;
use super::model::{built_material, check_within_bars, specimen_size, ModelError};
use crate::material::{uniaxial_curve, MaterialError, ParamError, PrincipalLaw, UniaxialLoading};
use crate::mpm::Particles;
use crate::output::plot::{scaled, Panel, Series};
use crate::signal::setup::Specimen;
use crate::signal::{Analysis, Setup, SpecimenResponse};

/// The comparison starts at this true strain.
pub const COMPARE_FROM_TRUE_STRAIN: f64 = 0.05;
/// The comparison ends where the analysed true strain first reaches this fraction of its
/// largest value.
pub const COMPARE_TO_FRACTION: f64 = 0.95;
/// Points of the homogeneous curve, evenly spaced in engineering strain.
const CURVE_POINTS: usize = 400;

/// The rig of `case` with the specimen as the model sees it: height `height0` (m) and the
/// diameter of its cross-section `V0 / l0` (`volume0` in m³); a mesh's polygonal section is a
/// little smaller than the nominal circle (1.6 % for B0), and a real experiment measures it.
pub fn analysis_setup(case: &Case, volume0: f64, height0: f64) -> Setup {
    let area0 = volume0 / height0;
    let diameter = (4.0 * area0 / std::f64::consts::PI).sqrt();
    Setup { specimen: Specimen { diameter, length: height0 }, ..case.rig() }
}

/// [`analysis_setup`] with the specimen of `case`'s mesh, built as a run builds it: the setup
/// `analyze --setup CASE` uses, so that it reads the case's signals.csv as the run did.
/// Refused, as a bar-loaded run is, if the mesh is wider than the bars
/// ([`check_within_bars`]).
pub fn case_setup(case: &Case) -> Result<Setup, ModelError> {
    let particles = case_particles(case)?;
    let [lo, hi] = particles.corner_bounds();
    check_within_bars(case, hi - lo)?;
    let (volume0, height0) = specimen_size(&particles);
    Ok(analysis_setup(case, volume0, height0))
}

/// The material points of `case`'s whole specimen, as a run builds them.
fn case_particles(case: &Case) -> Result<Particles, ModelError> {
    let s = &case.specimen;
    let mesh = crate::mesh::specimen_mesh(&s.mesh, s.diameter, s.height)?;
    Particles::from_mesh(&mesh, built_material(case)?.as_ref())
        .map_err(|(element, source)| ModelError::Domain { element, source })
}

/// The initial volume `V0` (m³) and height `l0` (m) of `case`'s specimen, from its material
/// points as a run builds them ([`specimen_size`]).
pub fn case_specimen_size(case: &Case) -> Result<(f64, f64), ModelError> {
    Ok(specimen_size(&case_particles(case)?))
}

/// The initial section `A0 = V0 / l0` (m²) and height `l0` (m) of `case`'s specimen, as Eq. 14
/// uses them: what the 1-wave analysis of its forces divides by.
pub fn initial_section(case: &Case) -> Result<(f64, f64), ModelError> {
    let (volume0, height0) = case_specimen_size(case)?;
    Ok((volume0 / height0, height0))
}

/// The analysed curve against the homogeneous one over the plastic range.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// True strain where the comparison starts.
    pub from_strain: f64,
    /// True strain where it ends.
    pub to_strain: f64,
    /// The analysed samples compared: true strain.
    pub strain_true: Vec<f64>,
    /// Their analysed true stress (1-wave, Eq. 8), Pa.
    pub analysed_pa: Vec<f64>,
    /// The homogeneous curve's true stress at their strain, Pa.
    pub homogeneous_pa: Vec<f64>,
    /// The homogeneous curve up to the largest analysed strain: (true strain, true stress Pa).
    pub curve: (Vec<f64>, Vec<f64>),
    /// Largest |σ_analysed / σ_homogeneous − 1|.
    pub max_rel: f64,
    /// Mean of σ_analysed / σ_homogeneous − 1 (positive: the analysis reads the material
    /// stronger than it is).
    pub mean_rel: f64,
    /// Root mean square of σ_analysed − σ_homogeneous, Pa.
    pub rms_pa: f64,
    /// Mean |equilibrium ratio| 2 (F_front − F_back) / (F_front + F_back) over the range.
    pub equilibrium_mean_abs: f64,
    /// Mean engineering strain rate over the range, 1/s.
    pub mean_strain_rate: f64,
}

/// Why the analysed curve could not be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComparisonError {
    /// The analysed strain does not get far enough.
    #[error("the analysed true strain reaches only {reached:.4}: fewer than 2 samples between {from} and {COMPARE_TO_FRACTION} of it")]
    TooLittleStrain {
        /// Largest analysed true strain.
        reached: f64,
        /// Where the comparison would start.
        from: f64,
    },
    /// The material law failed on the homogeneous path.
    #[error("the homogeneous curve: {0}")]
    Material(#[from] MaterialError),
    /// The case's material parameters give no law.
    #[error(transparent)]
    Law(#[from] ParamError),
}

/// Compare the analysed `response` with the homogeneous curve of `law` over the plastic range,
/// the curve from `initial_temperature` (K) at the mean analysed strain rate of that range.
pub fn compare(
    response: &SpecimenResponse,
    law: &PrincipalLaw<f64>,
    initial_temperature: f64,
) -> Result<Comparison, ComparisonError> {
    let strain = &response.strain_true;
    let reached = strain.iter().copied().fold(0.0, f64::max);
    let to = COMPARE_TO_FRACTION * reached;
    let end = strain.iter().position(|&e| e >= to).unwrap_or(strain.len());
    let range: Vec<usize> =
        (0..end.min(strain.len())).filter(|&i| strain[i] >= COMPARE_FROM_TRUE_STRAIN).collect();
    let from = COMPARE_FROM_TRUE_STRAIN;
    if range.len() < 2 {
        return Err(ComparisonError::TooLittleStrain { reached, from });
    }
    let last = (1.0 - (-reached).exp()).max(0.0);
    let strains: Vec<f64> =
        (0..CURVE_POINTS).map(|k| last * k as f64 / (CURVE_POINTS - 1) as f64).collect();
    let n = range.len() as f64;
    let mean_strain_rate = range.iter().map(|&i| response.strain_rate[i]).sum::<f64>() / n;
    let loading = UniaxialLoading {
        strain_rate: law.rate.is_some().then_some(mean_strain_rate),
        initial_temperature,
        ..UniaxialLoading::default()
    };
    let points = uniaxial_curve(law, &strains, &loading)?;
    let curve: (Vec<f64>, Vec<f64>) = points.iter().map(|p| (p.strain_true, p.stress_true)).unzip();
    let strain_true: Vec<f64> = range.iter().map(|&i| strain[i]).collect();
    let analysed: Vec<f64> = range.iter().map(|&i| response.stress_true[i]).collect();
    let homogeneous: Vec<f64> =
        strain_true.iter().map(|&e| interpolate(&curve.0, &curve.1, e)).collect();
    let rel: Vec<f64> = analysed.iter().zip(&homogeneous).map(|(a, h)| a / h - 1.0).collect();
    let squares: f64 = analysed.iter().zip(&homogeneous).map(|(a, h)| (a - h).powi(2)).sum();
    let ratios: Vec<f64> = range
        .iter()
        .map(|&i| response.equilibrium_ratio[i].abs())
        .filter(|r| r.is_finite())
        .collect();
    Ok(Comparison {
        from_strain: from,
        to_strain: strain_true.last().copied().unwrap_or(from),
        max_rel: rel.iter().fold(0.0, |m: f64, r| m.max(r.abs())),
        mean_rel: rel.iter().sum::<f64>() / n,
        rms_pa: (squares / n).sqrt(),
        equilibrium_mean_abs: ratios.iter().sum::<f64>() / ratios.len().max(1) as f64,
        mean_strain_rate,
        strain_true,
        analysed_pa: analysed,
        homogeneous_pa: homogeneous,
        curve,
    })
}

/// Linear interpolation of `(x, y)` (x increasing) at `t`, clamped to the ends.
fn interpolate(x: &[f64], y: &[f64], t: f64) -> f64 {
    let i = x.partition_point(|&xi| xi <= t).clamp(1, x.len().max(2) - 1);
    let f = ((t - x[i - 1]) / (x[i] - x[i - 1])).clamp(0.0, 1.0);
    y[i - 1] + f * (y[i] - y[i - 1])
}

/// The panels of an analysis, in display units: the gauge signals with the three pulse windows,
/// the face forces, the 1-/2-/3-wave stress–strain curves (with the material's homogeneous curve
/// when a `comparison` is given) and the strain rate.
pub fn analysis_panels(analysis: &Analysis, comparison: Option<&Comparison>) -> [Panel; 4] {
    let (raw, r) = (&analysis.smoothed, &analysis.response);
    let gauge_time = scaled(&raw.time, 1e6);
    let face_time = scaled(&r.time, 1e6);
    let peak = raw.incident.iter().chain(&raw.transmitted).fold(0.0_f64, |m, v| m.max(v.abs()));
    let boxed = |label: &str, [start, end]: [f64; 2]| {
        let (s, e, h) = (start * 1e6, end * 1e6, 1.05e6 * peak);
        Series::new(label, vec![s, s, e, e, s], vec![-h, h, h, -h, -h])
    };
    let w = &analysis.windows;
    [
        Panel {
            title: "Gauge signals (smoothed, tension positive) and windows".into(),
            x_label: "time (µs)".into(),
            y_label: "strain (µm/m)".into(),
            series: vec![
                Series::new("incident bar", gauge_time.clone(), scaled(&raw.incident, 1e6)),
                Series::new("transmitter bar", gauge_time, scaled(&raw.transmitted, 1e6)),
                boxed("incident window", w.incident),
                boxed("reflected window", w.reflected),
                boxed("transmitted window", w.transmitted),
            ],
            ..Panel::default()
        },
        Panel {
            title: "Specimen face forces".into(),
            x_label: "time at specimen (µs)".into(),
            y_label: "force (kN)".into(),
            series: vec![
                Series::new(
                    "front −E A (ε_I + ε_R)",
                    face_time.clone(),
                    scaled(&r.force_front, 1e-3),
                ),
                Series::new("back −E A ε_T", face_time.clone(), scaled(&r.force_back, 1e-3)),
            ],
            ..Panel::default()
        },
        Panel {
            title: "Stress–strain (compression positive)".into(),
            x_label: "engineering strain (1)".into(),
            y_label: "stress (MPa)".into(),
            series: vec![
                Series::new("1-wave (Eq. 8)", r.strain_eng.clone(), scaled(&r.stress_eng, 1e-6)),
                Series::new("2-wave (front)", r.strain_eng.clone(), scaled(&r.stress_2wave, 1e-6)),
                Series::new("3-wave (mean)", r.strain_eng.clone(), scaled(&r.stress_3wave, 1e-6)),
                Series::new("true (1-wave)", r.strain_true.clone(), scaled(&r.stress_true, 1e-6)),
            ]
            .into_iter()
            .chain(comparison.map(|c| {
                let (strain, stress) = &c.curve;
                Series::new("material, homogeneous (true)", strain.clone(), scaled(stress, 1e-6))
            }))
            .collect(),
            ..Panel::default()
        },
        Panel {
            title: "Strain rate".into(),
            x_label: "time at specimen (µs)".into(),
            y_label: "strain rate (1/s)".into(),
            series: vec![
                Series::new("1-wave 2 c0 ε_R / l0", face_time.clone(), r.strain_rate.clone()),
                Series::new("3-wave", face_time, r.strain_rate_3wave.clone()),
            ],
            ..Panel::default()
        },
    ]
}
