//! The unknowns of a model fit and their coordinates.
//!
//! Unknowns: the parameters of the case's material laws (hardening, rate and thermal factors)
//! and the Coulomb friction coefficient μ, shared by every shot of a campaign; per shot, on
//! request, its own friction and a trigger delay between record and model.
//!
//! Coordinates are scaled and linear, `p = p0 + s · u` (`u = 0` at the start), with `s` the
//! start value for the law's parameters (so a unit of `u` is a change of 100 %), [`FRICTION_SCALE`]
//! for μ and [`TIME_OFFSET_SCALE`] for a delay. Every unknown has a box: the case-file range of
//! its key (docs/limits.md), μ in [0, 2], a delay within ±[`MAX_TIME_OFFSET`]. The optimiser
//! only evaluates points inside the box ([`Coordinates::project`]), so a parameter can end
//! exactly on a bound, and [`Coordinates::bound_of`] says so.

use crate::limits::{self, Range};
use crate::shpb::Case;

use super::super::objective::Param;
pub use super::super::stats::Bound;
use super::ModelFitError;

/// Change of μ per unit of its coordinate.
pub const FRICTION_SCALE: f64 = 0.1;
/// Change of a trigger delay per unit of its coordinate, s.
pub const TIME_OFFSET_SCALE: f64 = 1e-6;
/// Largest trigger delay a fit may find, s (either sign): a trigger is off by microseconds; a
/// larger shift would match a different part of the pulse.
pub const MAX_TIME_OFFSET: f64 = 50e-6;
/// Scale of a law parameter that starts at 0, in its unit (1 for dimensionless ones), so that a
/// unit of `u` is still a large change.
const ZERO_START_SCALE_PA: f64 = 1e8;
/// An open lower bound (`n > 0`, `m > 0`) is kept this fraction of the scale above its end.
const OPEN_BOUND_GAP: f64 = 1e-6;
/// A coordinate within this distance of a bound (in units of `u`) is on it.
const ON_BOUND: f64 = 1e-9;

/// One parameter of the SHPB model shared by the shots of a fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelParam {
    /// A parameter of the material's laws (`[material]`).
    Law(Param),
    /// The Coulomb friction coefficient μ of the contact (`contact.friction`), dimensionless.
    Friction,
}

impl ModelParam {
    /// Every parameter, in the order `y0, y_inf, h, eta, B, n, C, D, p, m, friction`.
    pub const ALL: [ModelParam; 11] = [
        Self::Law(Param::YieldStress),
        Self::Law(Param::SaturationStress),
        Self::Law(Param::LinearHardening),
        Self::Law(Param::HardeningExponent),
        Self::Law(Param::PowerLawModulus),
        Self::Law(Param::PowerLawExponent),
        Self::Law(Param::RateSensitivity),
        Self::Law(Param::CowperSymondsRate),
        Self::Law(Param::CowperSymondsExponent),
        Self::Law(Param::ThermalSofteningExponent),
        Self::Friction,
    ];

    /// The parameters of Eq. 10, the default of a model fit.
    pub const EQ10: [ModelParam; 4] = [
        Self::Law(Param::YieldStress),
        Self::Law(Param::SaturationStress),
        Self::Law(Param::LinearHardening),
        Self::Law(Param::HardeningExponent),
    ];

    /// Short name used by `--fit` (`y0`, …, `m`, `friction`).
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Law(p) => p.symbol(),
            Self::Friction => "friction",
        }
    }

    /// Dotted path in a case file (`material.yield_stress`, `contact.friction`, …).
    pub fn case_path(self) -> String {
        match self {
            Self::Law(p) => format!("material.{}", p.case_name()),
            Self::Friction => "contact.friction".into(),
        }
    }

    /// Unit of the parameter (`Pa`, `1/s`, or `1` for dimensionless ones).
    pub fn unit(self) -> &'static str {
        match self {
            Self::Law(p) => p.unit(),
            Self::Friction => "1",
        }
    }

    /// The case-file range of the parameter's key.
    pub fn range(self) -> &'static Range {
        match self {
            Self::Law(p) => p.range(),
            Self::Friction => &limits::FRICTION,
        }
    }

    /// The parameter's value in `case`.
    pub fn get(self, case: &Case) -> f64 {
        match self {
            Self::Law(p) => p.get(&case.material),
            Self::Friction => case.contact.friction,
        }
    }

    /// Set the parameter in `case`.
    pub fn set(self, case: &mut Case, value: f64) {
        match self {
            Self::Law(p) => p.set(&mut case.material, value),
            Self::Friction => case.contact.friction = value,
        }
    }

    /// Parse a comma-separated list such as `y0,y_inf,h,eta,C,friction` (no repeats, at least
    /// one).
    pub fn parse_list(list: &str) -> Result<Vec<ModelParam>, ModelFitError> {
        let mut fit = Vec::new();
        for name in list.split(',').map(str::trim) {
            let param = Self::ALL.into_iter().find(|p| p.symbol() == name).ok_or_else(|| {
                ModelFitError::BadOption(format!(
                    "--fit: unknown parameter `{name}`: use y0, y_inf, h, eta (Eq. 10), B, n \
                     (Johnson–Cook hardening), C (Johnson–Cook rate), D, p (Cowper–Symonds), \
                     m (thermal softening), friction"
                ))
            })?;
            if fit.contains(&param) {
                return Err(ModelFitError::BadOption(format!("--fit: `{name}` is listed twice")));
            }
            fit.push(param);
        }
        Ok(fit)
    }
}

/// What one coordinate of a fit stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// A parameter shared by every shot.
    Shared(ModelParam),
    /// The friction coefficient of one shot (by index).
    ShotFriction(usize),
    /// The trigger delay of one shot (by index), s: the model is compared `delay` later.
    TimeOffset(usize),
}

/// One coordinate: `value = start + scale · u`, `u` in `[lower, upper]`.
#[derive(Clone, Debug, PartialEq)]
struct Coordinate {
    unknown: Unknown,
    start: f64,
    scale: f64,
    lower: f64,
    upper: f64,
}

/// The map between the fit's coordinates `u` (0 at the start) and the unknowns' values.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinates {
    entries: Vec<Coordinate>,
    shots: Vec<String>,
}

impl Coordinates {
    /// Coordinates of `unknowns` around `start` (one value each, inside its range); `shots`
    /// names the shots the per-shot unknowns refer to.
    pub fn new(
        unknowns: &[Unknown],
        start: &[f64],
        shots: &[String],
    ) -> Result<Self, ModelFitError> {
        if unknowns.is_empty() || unknowns.len() != start.len() {
            return Err(ModelFitError::BadOption(
                "--fit: give at least one parameter, each with a start value".into(),
            ));
        }
        let mut entries = Vec::with_capacity(unknowns.len());
        for (&unknown, &s) in unknowns.iter().zip(start) {
            entries.push(coordinate(unknown, s, shots)?);
        }
        Ok(Self { entries, shots: shots.to_vec() })
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True if there are none (never, for constructed coordinates).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The unknowns, in order.
    pub fn unknowns(&self) -> Vec<Unknown> {
        self.entries.iter().map(|e| e.unknown).collect()
    }

    /// The start values (`u = 0`).
    pub fn start(&self) -> Vec<f64> {
        self.entries.iter().map(|e| e.start).collect()
    }

    /// Values of the unknowns at coordinates `u`.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.entries.iter().zip(u).map(|(e, u)| e.start + e.scale * u).collect()
    }

    /// `dp_k / du_k` (the chain-rule factor from `u` to the unknown's unit).
    pub fn derivative(&self, k: usize) -> f64 {
        self.entries[k].scale
    }

    /// The box of coordinate `k`, `(lower, upper)` in `u`.
    pub fn bounds(&self, k: usize) -> (f64, f64) {
        (self.entries[k].lower, self.entries[k].upper)
    }

    /// `u` moved into the box.
    pub fn project(&self, u: &[f64]) -> Vec<f64> {
        self.entries.iter().zip(u).map(|(e, u)| u.clamp(e.lower, e.upper)).collect()
    }

    /// True if `u` is inside the box.
    pub fn contains(&self, u: &[f64]) -> bool {
        self.entries.iter().zip(u).all(|(e, u)| (e.lower..=e.upper).contains(u))
    }

    /// The bound coordinate `k` sits on at `u`, if any.
    pub fn bound_of(&self, k: usize, u: &[f64]) -> Option<Bound> {
        let e = &self.entries[k];
        if u[k] <= e.lower + ON_BOUND {
            Some(Bound::Lower)
        } else if u[k] >= e.upper - ON_BOUND {
            Some(Bound::Upper)
        } else {
            None
        }
    }

    /// Name of coordinate `k`: the parameter's symbol, or `friction@SHOT`, `time_offset@SHOT`.
    pub fn name(&self, k: usize) -> String {
        name_of(self.entries[k].unknown, &self.shots)
    }

    /// Where coordinate `k` lives: the case-file path of a shared parameter, or
    /// `shot.SHOT.friction`, `shot.SHOT.time_offset`.
    pub fn path(&self, k: usize) -> String {
        match self.entries[k].unknown {
            Unknown::Shared(p) => p.case_path(),
            Unknown::ShotFriction(s) => format!("shot.{}.friction", self.shots[s]),
            Unknown::TimeOffset(s) => format!("shot.{}.time_offset", self.shots[s]),
        }
    }

    /// Unit of coordinate `k`'s value.
    pub fn unit(&self, k: usize) -> &'static str {
        match self.entries[k].unknown {
            Unknown::Shared(p) => p.unit(),
            Unknown::ShotFriction(_) => "1",
            Unknown::TimeOffset(_) => "s",
        }
    }

    /// Column name of coordinate `k` in iterations.csv (its name with its unit unless
    /// dimensionless: `yield_stress_Pa`, `friction`, `time_offset_s@SHOT`).
    pub fn column(&self, k: usize) -> String {
        let unit = self.unit(k).replace('/', "_");
        let base = match self.entries[k].unknown {
            Unknown::Shared(ModelParam::Law(p)) => p.case_name().to_string(),
            Unknown::Shared(ModelParam::Friction) => "friction".into(),
            Unknown::ShotFriction(s) => format!("friction@{}", self.shots[s]),
            Unknown::TimeOffset(s) => format!("time_offset@{}", self.shots[s]),
        };
        match (unit.as_str(), base.split_once('@')) {
            ("1", _) => base,
            (_, Some((name, shot))) => format!("{name}_{unit}@{shot}"),
            (_, None) => format!("{base}_{unit}"),
        }
    }

    /// `base` (the case of shot `shot`) with the shared parameters and the shot's own friction
    /// set to their values at `u`.
    pub fn case(&self, shot: usize, base: &Case, u: &[f64]) -> Case {
        let mut case = base.clone();
        for (e, value) in self.entries.iter().zip(self.values(u)) {
            match e.unknown {
                Unknown::Shared(p) => p.set(&mut case, value),
                Unknown::ShotFriction(s) if s == shot => case.contact.friction = value,
                _ => {}
            }
        }
        case
    }

    /// The trigger delay of shot `shot` at `u`, s (0 if it is not fitted).
    pub fn time_offset(&self, shot: usize, u: &[f64]) -> f64 {
        self.entries
            .iter()
            .zip(u)
            .find(|(e, _)| e.unknown == Unknown::TimeOffset(shot))
            .map_or(0.0, |(e, u)| e.start + e.scale * u)
    }
}

/// The coordinate of `unknown` (of the shots `shots`) around `start`, or the start value with
/// its allowed range if it is outside.
fn coordinate(unknown: Unknown, start: f64, shots: &[String]) -> Result<Coordinate, ModelFitError> {
    let (scale, min, max, open) = match unknown {
        Unknown::Shared(ModelParam::Law(p)) => {
            let r = p.range();
            let zero = if p.unit() == "Pa" { ZERO_START_SCALE_PA } else { 1.0 };
            let scale = if start > 0.0 { start } else { zero };
            (scale, r.min, r.max, r.min_open)
        }
        Unknown::Shared(ModelParam::Friction) | Unknown::ShotFriction(_) => {
            (FRICTION_SCALE, limits::FRICTION.min, limits::FRICTION.max, false)
        }
        Unknown::TimeOffset(_) => (TIME_OFFSET_SCALE, -MAX_TIME_OFFSET, MAX_TIME_OFFSET, false),
    };
    let lowest = if open { min + OPEN_BOUND_GAP * scale } else { min };
    if !(start.is_finite() && start >= lowest && start <= max) {
        let open_sign = if open { ">" } else { ">=" };
        return Err(ModelFitError::BadOption(format!(
            "start value {} = {}: must be {open_sign} {} and <= {}",
            name_of(unknown, shots),
            limits::number(start),
            limits::number(min),
            limits::number(max)
        )));
    }
    Ok(Coordinate {
        unknown,
        start,
        scale,
        lower: (lowest - start) / scale,
        upper: (max - start) / scale,
    })
}

/// The name of `unknown` as printed: the symbol, or `friction@SHOT`, `time_offset@SHOT`.
fn name_of(unknown: Unknown, shots: &[String]) -> String {
    let shot = |s: usize| shots.get(s).map_or("?", String::as_str).to_string();
    match unknown {
        Unknown::Shared(p) => p.symbol().into(),
        Unknown::ShotFriction(s) => format!("friction@{}", shot(s)),
        Unknown::TimeOffset(s) => format!("time_offset@{}", shot(s)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared(params: &[ModelParam]) -> Vec<Unknown> {
        params.iter().map(|&p| Unknown::Shared(p)).collect()
    }

    #[test]
    fn coordinates_are_zero_at_the_start_linear_and_boxed_by_the_key_ranges() {
        let unknowns = [
            Unknown::Shared(ModelParam::Law(Param::SaturationStress)),
            Unknown::Shared(ModelParam::Friction),
            Unknown::TimeOffset(0),
        ];
        let c = Coordinates::new(&unknowns, &[1e9, 0.1, 0.0], &["a".into()]).unwrap();
        assert_eq!(c.values(&[0.0; 3]), vec![1e9, 0.1, 0.0]);
        assert_eq!(c.values(&[0.5, -1.0, 2.0]), vec![1.5e9, 0.0, 2e-6]);
        assert_eq!(c.derivative(0), 1e9);
        // Boxes: y_inf in [1e3, 1e11] Pa, μ in [0, 2], delay within ±50 µs.
        let (lower, upper) = c.bounds(1);
        assert!(lower == -1.0 && (upper - 19.0).abs() < 1e-12, "{lower} {upper}");
        let projected = c.project(&[-5.0, -5.0, 80.0]);
        let expected = [(1e3 - 1e9) / 1e9, -1.0, 50.0];
        assert!(
            projected.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12),
            "{projected:?}"
        );
        assert_eq!(c.bound_of(1, &[0.0, -1.0, 0.0]), Some(Bound::Lower));
        assert_eq!(c.bound_of(2, &[0.0, 0.0, 50.0]), Some(Bound::Upper));
        assert_eq!(c.bound_of(0, &[0.0; 3]), None);
        assert_eq!(c.time_offset(0, &[0.0, 0.0, 3.0]), 3e-6);
        assert_eq!(c.column(0), "saturation_stress_Pa");
        assert_eq!(c.column(2), "time_offset_s@a");
        let case = c.case(0, &Case::default(), &[0.3, 0.5, 0.0]);
        assert_eq!(case.material.saturation_stress, 1.3e9);
        assert!((case.contact.friction - 0.15).abs() < 1e-15);
    }

    #[test]
    fn lists_and_starts_are_checked() {
        let all = ModelParam::parse_list("y0, y_inf,h,eta,B,n,C,D,p,m,friction").unwrap();
        assert_eq!(all, ModelParam::ALL.to_vec());
        let e = ModelParam::parse_list("y0,mu").unwrap_err().to_string();
        assert!(e.contains("unknown parameter `mu`"), "{e}");
        assert!(ModelParam::parse_list("h,h").unwrap_err().to_string().contains("twice"));
        let h = shared(&[ModelParam::Law(Param::LinearHardening)]);
        let zero = Coordinates::new(&h, &[0.0], &[]).unwrap();
        assert_eq!(zero.derivative(0), ZERO_START_SCALE_PA);
        let e = Coordinates::new(&h, &[-1.0], &[]).unwrap_err().to_string();
        assert!(e.contains("h = -1") && e.contains(">= 0"), "{e}");
        let mu = shared(&[ModelParam::Friction]);
        let e = Coordinates::new(&mu, &[2.5], &[]).unwrap_err().to_string();
        assert!(e.contains("friction") && e.contains("<= 2"), "{e}");
        let n = shared(&[ModelParam::Law(Param::PowerLawExponent)]);
        let e = Coordinates::new(&n, &[0.0], &[]).unwrap_err().to_string();
        assert!(e.contains("n = 0") && e.contains(">= 0.01"), "{e}");
    }
}
