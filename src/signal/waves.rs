//! One-, two- and three-wave analysis of the aligned pulses (Eq. 8), compression positive.
//!
//! With tension-positive gauge strains, the front face moves at `c0 (ε_R − ε_I)` and the back
//! face at `−c0 ε_T`; with ε_I = ε_T − ε_R (equilibrium) the compressive strain rate is
//! `2 c0 ε_R / l0` and the stress `−E (A/A0) ε_T` (Eq. 8, the 1-wave stress). Without assuming
//! equilibrium: the 2-wave stress `−E (A/A0)(ε_I + ε_R)` from the front face, the 3-wave stress
//! their mean, the 3-wave strain rate `c0 (ε_R − ε_I + ε_T) / l0`.

use super::pulses::FacePulses;
use super::setup::Setup;

/// The specimen response on the face time base, compression positive, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecimenResponse {
    /// Time since the incident pulse reached the front face, s.
    pub time: Vec<f64>,
    /// Engineering strain rate 2 c0 ε_R / l0 (Eq. 8), 1/s.
    pub strain_rate: Vec<f64>,
    /// Engineering strain, the time integral of the strain rate (Eq. 8).
    pub strain_eng: Vec<f64>,
    /// Engineering stress −E (A/A0) ε_T (Eq. 8), Pa.
    pub stress_eng: Vec<f64>,
    /// True (logarithmic) strain −ln(1 − ε_eng).
    pub strain_true: Vec<f64>,
    /// True stress σ_eng (1 − ε_eng) (constant volume), Pa.
    pub stress_true: Vec<f64>,
    /// Force on the front face −E A (ε_I + ε_R) (2-wave), N.
    pub force_front: Vec<f64>,
    /// Force on the back face −E A ε_T (1-wave), N.
    pub force_back: Vec<f64>,
    /// Equilibrium ratio 2 (F_front − F_back) / (F_front + F_back); NaN where the mean force is
    /// below 5 % of its peak (the ratio is meaningless there).
    pub equilibrium_ratio: Vec<f64>,
    /// 2-wave engineering stress −E (A/A0)(ε_I + ε_R) = F_front / A0 (front face), Pa.
    pub stress_2wave: Vec<f64>,
    /// 3-wave engineering stress (F_front + F_back) / (2 A0) (mean of the faces), Pa.
    pub stress_3wave: Vec<f64>,
    /// 3-wave engineering strain rate c0 (ε_R − ε_I + ε_T) / l0 (face velocities), 1/s.
    pub strain_rate_3wave: Vec<f64>,
}

/// Column names of stress_strain.csv, the values of [`SpecimenResponse::columns`] (compression
/// positive, units in the names).
pub const STRESS_STRAIN_COLUMNS: [&str; 12] = [
    "time_s",
    "strain_rate_1_s",
    "strain_eng",
    "stress_eng_Pa",
    "strain_true",
    "stress_true_Pa",
    "force_front_N",
    "force_back_N",
    "equilibrium_ratio",
    "stress_2wave_Pa",
    "stress_3wave_Pa",
    "strain_rate_3wave_1_s",
];

impl SpecimenResponse {
    /// The columns of stress_strain.csv, in the order of [`STRESS_STRAIN_COLUMNS`].
    pub fn columns(&self) -> [&[f64]; 12] {
        [
            &self.time,
            &self.strain_rate,
            &self.strain_eng,
            &self.stress_eng,
            &self.strain_true,
            &self.stress_true,
            &self.force_front,
            &self.force_back,
            &self.equilibrium_ratio,
            &self.stress_2wave,
            &self.stress_3wave,
            &self.strain_rate_3wave,
        ]
    }
}

/// Fraction of the peak mean force below which the equilibrium ratio is not reported.
const EQUILIBRIUM_FLOOR: f64 = 0.05;

/// Fraction of the peak mean force above which a sample belongs to the loaded plateau
/// ([`SpecimenResponse::plateau`]: not the rise and fall of the pulse).
pub const PLATEAU: f64 = 0.5;

impl SpecimenResponse {
    /// The samples of the loaded plateau: where the mean face force (F_front + F_back) / 2 is
    /// at least `PLATEAU` of its peak.
    pub fn plateau(&self) -> Vec<usize> {
        let mean = |i: usize| 0.5 * (self.force_front[i] + self.force_back[i]);
        let n = self.force_front.len();
        let floor = PLATEAU * (0..n).fold(0.0_f64, |m, i| m.max(mean(i).abs()));
        (0..n).filter(|&i| floor > 0.0 && mean(i).abs() >= floor).collect()
    }

    /// The equilibrium check in one number: the RMS of the ratio 2 (F_front − F_back) /
    /// (F_front + F_back) over the [`SpecimenResponse::plateau`] (NaN if it is empty). Below a
    /// few % the specimen is in equilibrium and the 1-wave curve is valid.
    pub fn equilibrium_rms(&self) -> f64 {
        let plateau = self.plateau();
        let ratio = |i: usize| {
            let (f, b) = (self.force_front[i], self.force_back[i]);
            2.0 * (f - b) / (f + b)
        };
        let sum: f64 = plateau.iter().map(|&i| ratio(i).powi(2)).sum();
        (sum / plateau.len() as f64).sqrt()
    }
}

/// Evaluate Eq. 8 and the face forces for aligned pulses.
pub fn analyze_waves(pulses: &FacePulses, setup: &Setup) -> SpecimenResponse {
    let (e, c0, l0) = (setup.bars.youngs_modulus, setup.wave_speed(), setup.specimen.length);
    let (area, area0) = (setup.bar_area(), setup.specimen_area());
    let dt = pulses.dt;
    let time: Vec<f64> = (0..pulses.reflected.len()).map(|i| i as f64 * dt).collect();
    let strain_rate: Vec<f64> = pulses.reflected.iter().map(|r| 2.0 * c0 * r / l0).collect();
    let strain_eng = cumulative_trapezoid(&strain_rate, dt);
    let stress_eng: Vec<f64> = pulses.transmitted.iter().map(|t| -e * area / area0 * t).collect();
    let strain_true = strain_eng.iter().map(|s| -(1.0 - s).ln()).collect();
    let stress_true = stress_eng.iter().zip(&strain_eng).map(|(s, eps)| s * (1.0 - eps)).collect();
    let force_front: Vec<f64> =
        pulses.incident.iter().zip(&pulses.reflected).map(|(i, r)| -e * area * (i + r)).collect();
    let force_back: Vec<f64> = pulses.transmitted.iter().map(|t| -e * area * t).collect();
    let equilibrium_ratio = equilibrium(&force_front, &force_back);
    let stress_2wave = force_front.iter().map(|f| f / area0).collect();
    let stress_3wave =
        force_front.iter().zip(&force_back).map(|(f, b)| 0.5 * (f + b) / area0).collect();
    let strain_rate_3wave = (0..time.len())
        .map(|i| c0 * (pulses.reflected[i] - pulses.incident[i] + pulses.transmitted[i]) / l0)
        .collect();
    SpecimenResponse {
        time,
        strain_rate,
        strain_eng,
        stress_eng,
        strain_true,
        stress_true,
        force_front,
        force_back,
        equilibrium_ratio,
        stress_2wave,
        stress_3wave,
        strain_rate_3wave,
    }
}

/// Running trapezoidal integral of `rate` with step `dt`, starting at 0.
fn cumulative_trapezoid(rate: &[f64], dt: f64) -> Vec<f64> {
    let mut total = 0.0;
    let mut out = Vec::with_capacity(rate.len());
    out.push(0.0);
    for w in rate.windows(2) {
        total += 0.5 * (w[0] + w[1]) * dt;
        out.push(total);
    }
    out.truncate(rate.len());
    out
}

/// 2 (F_front − F_back) / (F_front + F_back), NaN where the mean force is small.
fn equilibrium(front: &[f64], back: &[f64]) -> Vec<f64> {
    let mean: Vec<f64> = front.iter().zip(back).map(|(f, b)| 0.5 * (f + b)).collect();
    let floor = EQUILIBRIUM_FLOOR * mean.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    front
        .iter()
        .zip(back)
        .zip(&mean)
        .map(|((f, b), m)| if m.abs() > floor { (f - b) / m } else { f64::NAN })
        .collect()
}
