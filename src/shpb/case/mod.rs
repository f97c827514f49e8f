//! The case file: one SHPB simulation, TOML or YAML with the same schema.
//!
//! Every field has a default equal to the seed paper's reference case, so an empty file is the
//! B5/G4 case with μ = 0.1, v = 10.6476 m/s, 150 µs and dt = 5e-9 s.

mod check;
mod error;
mod parse;

pub(crate) use check::{check_folder_name, check_grid, is_mesh_preset};
pub use error::CaseError;
pub(crate) use parse::parse_text_seed;
pub use parse::{parse_text, Format};

use crate::material::MaterialParams;
use crate::mesh::Symmetry;
use crate::mpm::ContactPoints;
use crate::output::vtu::VtuFormat;
use crate::signal::setup::{Bars, Filter, Gauges, PulseDetection, Striker};
use serde::{Deserialize, Serialize};

/// Either the keyword `"auto"` or an explicit value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AutoOr<T> {
    /// An explicit value.
    Value(T),
    /// The keyword `"auto"`: derive the value.
    Auto(AutoKeyword),
}

/// The literal string `"auto"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AutoKeyword {
    /// `"auto"`.
    #[serde(rename = "auto")]
    Auto,
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for AutoOr<T> {
    /// A value of `T`, or the string `"auto"`; anything else is named in the error.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw<T> {
            Value(T),
            Text(String),
        }
        match Raw::<T>::deserialize(d) {
            Ok(Raw::Value(v)) => Ok(AutoOr::Value(v)),
            Ok(Raw::Text(text)) if text == "auto" => Ok(AutoOr::Auto(AutoKeyword::Auto)),
            Ok(Raw::Text(text)) => Err(D::Error::custom(format!(
                "{:?} is neither a number nor \"auto\" (lower case)",
                crate::limits::shorten(&text)
            ))),
            Err(_) => Err(D::Error::custom("must be a number or \"auto\"")),
        }
    }
}

impl<T: Copy> AutoOr<T> {
    /// The explicit value, or `None` for `"auto"`.
    pub fn value(&self) -> Option<T> {
        match self {
            AutoOr::Value(v) => Some(*v),
            AutoOr::Auto(_) => None,
        }
    }
}

/// A complete SHPB case (section 3.3 of the seed paper).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Case {
    /// A label for outputs.
    pub name: String,
    /// The cylindrical specimen.
    pub specimen: SpecimenSpec,
    /// The background grid.
    pub grid: GridSpec,
    /// The J2 material (Table 1 defaults).
    pub material: MaterialParams,
    /// The motion of the incident surface s_i.
    pub loading: LoadingSpec,
    /// Penalty contact with Coulomb friction.
    pub contact: ContactSpec,
    /// Time stepping.
    pub time: TimeSpec,
    /// What to record.
    pub output: OutputSpec,
    /// The elastic bars of a bar-loaded case (`loading.kind = "bars"`), the `[bars]` table of
    /// `analyze --setup`.
    pub bars: Bars,
    /// The strain gauges on the bars (`[gauges]` of `analyze --setup`).
    pub gauges: Gauges,
    /// The striker that makes the incident pulse of a bar-loaded case.
    pub striker: Striker,
    /// The Savitzky–Golay filter with which a bar-loaded case analyses its own signals.
    pub filter: Filter,
    /// The pulse detection of that analysis.
    pub pulse: PulseDetection,
}

impl Default for Case {
    fn default() -> Self {
        Self {
            name: "paper".into(),
            specimen: SpecimenSpec::default(),
            grid: GridSpec::default(),
            material: MaterialParams::default(),
            loading: LoadingSpec::default(),
            contact: ContactSpec::default(),
            time: TimeSpec::default(),
            output: OutputSpec::default(),
            bars: Bars::default(),
            gauges: Gauges::default(),
            striker: Striker::default(),
            filter: Filter::default(),
            pulse: PulseDetection::default(),
        }
    }
}

/// The specimen: a cylinder with its axis along y, faces at y = 0 and y = height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpecimenSpec {
    /// Diameter, m.
    pub diameter: f64,
    /// Height, m.
    pub height: f64,
    /// Mesh preset `"B0"`…`"B6"` (Table 2) or a path to a Gmsh .msh 4.1 file (used as it stands,
    /// axis along y). A relative path is relative to the case file.
    pub mesh: String,
    /// Mirror planes through the axis: `"none"` (the whole specimen, the paper's model),
    /// `"half"` (x ≥ 0, mirrored at x = 0) or `"quarter"` (x ≥ 0, z ≥ 0, mirrored at x = 0 and
    /// z = 0): the same motion with a half or a quarter of the points; forces and energies
    /// are reported for the whole specimen, snapshots show it (the part and its mirror images).
    #[serde(skip_serializing_if = "Symmetry::is_none")]
    pub symmetry: Symmetry,
}

impl Default for SpecimenSpec {
    fn default() -> Self {
        Self { diameter: 4e-3, height: 4e-3, mesh: "B5".into(), symmetry: Symmetry::None }
    }
}

/// The regular background grid: a preset of Table 2 or explicit spacings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridSpec {
    /// Grid preset `"G0"`…`"G5"` (Table 2); ignored when `spacing` is given.
    pub preset: String,
    /// Explicit spacings `[dx, dy, dz]`, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing: Option<[f64; 3]>,
}

impl Default for GridSpec {
    fn default() -> Self {
        Self { preset: "G4".into(), spacing: None }
    }
}

/// How the specimen is loaded (case key `loading.kind`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadingKind {
    /// The paper's model: s_i moves at `loading.velocity` towards the fixed s_t.
    #[default]
    Velocity,
    /// A virtual SHPB: s_i and s_t are the ends of elastic bars (`[bars]`), the incident wave
    /// comes from the striker (`[striker]`) or a measured pulse (`loading.incident_pulse`),
    /// and the gauges (`[gauges]`) record signals.csv (see `shpb::bars`).
    Bars,
}

/// Loading: s_i moves at constant velocity towards the fixed s_t, or the bars load both faces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadingSpec {
    /// `"velocity"` (default, the paper) or `"bars"`.
    pub kind: LoadingKind,
    /// Speed of s_i towards s_t, m/s (kind = "velocity").
    pub velocity: f64,
    /// Simulated time, s.
    pub end_time: f64,
    /// A measured incident pulse instead of the striker (kind = "bars"): a CSV file with the
    /// columns `time_s` (s, increasing) and `strain` (the incident gauge's strain, tension
    /// positive: the pulse is negative), holding the incident pulse only (cut before its
    /// reflection arrives). Relative to the case file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub incident_pulse: Option<String>,
}

impl Default for LoadingSpec {
    fn default() -> Self {
        Self {
            kind: LoadingKind::Velocity,
            velocity: 10.6476,
            end_time: 150e-6,
            incident_pulse: None,
        }
    }
}

/// Penalty contact of the material points against the rigid planes (section 2.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSpec {
    /// Coulomb friction coefficient μ, dimensionless, ≥ 0.
    pub friction: f64,
    /// Penalty stiffness κ per material point, N/m, or `"auto"` (see `shpb::model`).
    pub penalty: AutoOr<f64>,
    /// `"faces"` (the default: contact of the centres of each domain's faces, so the planes act
    /// on the specimen's surface, f_i = σA, and a face may tilt about its centre; within 1 % of
    /// the CalculiX referee at every μ), `"corners"` (the 8 CPDI corners of each domain: the same
    /// without friction, but a tilted face presses with its leading corners, 4–6 % too strong
    /// once friction barrels the rim) or `"material_points"` (the paper: contact of the domain
    /// centroids, with a mesh-dependent onset and f_i = σV/H).
    pub points: ContactPoints,
    /// What bounds the automatic time step besides the grid: `"nodal"` (the default) the
    /// contact springs on the lumped nodal masses they load, with the grid's own frequency (a
    /// Gershgorin bound, `crate::mpm::stability`; for `points = "material_points"` the point
    /// limit below, or where the ends in contact at the start are not flat); `"points"` the
    /// lightest contact point's spring limit 2√(m_c/κ_c) (conservative: 1.4–2.3 × as many
    /// steps on B3–B6, since the springs act on nodes that carry several points' mass). An
    /// explicit `penalty` bounds the step as well. The values `"grid"` and `"matched"` are
    /// refused with the reason ([`PenaltyBound::refusal`]).
    pub penalty_bound: PenaltyBound,
}

/// What bounds the automatic time step besides the grid (case key `contact.penalty_bound`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PenaltyBound {
    /// The contact springs on the lumped nodal masses (the default).
    #[default]
    Nodal,
    /// The lightest contact point on its own spring (conservative).
    Points,
}

impl PenaltyBound {
    /// The accepted values, as a case file writes them.
    pub const NAMES: [&'static str; 2] = ["nodal", "points"];

    /// The value named `name`, if it is accepted.
    pub fn from_name(name: &str) -> Option<PenaltyBound> {
        match name {
            "nodal" => Some(PenaltyBound::Nodal),
            "points" => Some(PenaltyBound::Points),
            _ => None,
        }
    }

    /// Why a value of `contact.penalty_bound` is refused: for the values that only gave a
    /// faster step with a wrong answer, the measured error and what to use instead.
    pub fn refusal(name: &str) -> String {
        let instead = "use \"nodal\" (the default) or \"points\"; for a faster run, \
                       specimen.symmetry = \"quarter\" gives the same forces on a quarter of \
                       the points";
        match name {
            "grid" => format!(
                "contact.penalty_bound = \"grid\" is not accepted: leaving the contact springs \
                 out of the step's bound gives f_i +16 % on B4/G2 and +14 % on B5/G2; {instead}"
            ),
            "matched" => format!(
                "contact.penalty_bound = \"matched\" is not accepted: its softer penalty is \
                 another model, f_i −0.9 % on B5/G2, beyond the 0.5 % accuracy gate; {instead}"
            ),
            other => {
                format!("contact.penalty_bound = {other:?} is not one of \"nodal\", \"points\"")
            }
        }
    }
}

impl<'de> Deserialize<'de> for PenaltyBound {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        PenaltyBound::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(PenaltyBound::refusal(&name)))
    }
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self {
            friction: 0.1,
            penalty: AutoOr::Auto(AutoKeyword::Auto),
            points: ContactPoints::Faces,
            penalty_bound: PenaltyBound::Nodal,
        }
    }
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeSpec {
    /// Time step, s, or `"auto"` (the stable limit times `safety`).
    pub dt: AutoOr<f64>,
    /// Safety factor on the stable time step for `dt = "auto"`, in (0, 1]: a number multiplies
    /// the smaller of the grid and penalty limits; `"auto"` (the default) takes each limit with
    /// the factor `studies/numerics/stability.toml` justifies
    /// (`crate::shpb::time_step::StableTimeStep::step`).
    pub safety: AutoOr<f64>,
}

impl Default for TimeSpec {
    fn default() -> Self {
        Self { dt: AutoOr::Value(5e-9), safety: AutoOr::Auto(AutoKeyword::Auto) }
    }
}

/// Recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    /// Time between history rows, s.
    pub history_interval: f64,
    /// Number of VTU snapshots over the run (0 = none).
    pub snapshots: usize,
    /// How snapshots store their arrays: `"binary"` (default: zlib-compressed raw values) or
    /// `"ascii"` (text). Left out of the written case when it is the default, so that the case
    /// id of a case that does not set it does not depend on it.
    #[serde(skip_serializing_if = "VtuFormat::is_binary")]
    pub vtu: VtuFormat,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { history_interval: 1e-7, snapshots: 10, vtu: VtuFormat::Binary }
    }
}
