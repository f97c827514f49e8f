//! The case file: one SHPB simulation, TOML or YAML with the same schema.
//!
//! Every field has a default equal to the seed paper's reference case, so an empty file is the
//! B5/G4 case with μ = 0.1, v = 10.6476 m/s, 150 µs and dt = 5e-9 s.

use crate::limits::{self, number as shown, Range};
use crate::material::MaterialParams;
use crate::mesh::Symmetry;
use crate::mpm::ContactPoints;
use crate::output::vtu::VtuFormat;
use crate::signal::setup::{Bars, Filter, Gauges, PulseDetection, Specimen, Striker};
use crate::signal::{Setup, SignalError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    /// Gershgorin bound, [`crate::mpm::stability`]; for `points = "material_points"` the point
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
    /// ([`crate::shpb::model::StableTimeStep::step`]).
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

/// A bad case file or value.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Syntax error, unknown key or wrong type; the message holds line and column.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Parser message with location.
        message: String,
    },
    /// A bad value in a case file: where it is (the file, and the line of its key when it can
    /// be found) and what is wrong.
    #[error("{location}: {source}")]
    InFile {
        /// `file` or `file, line N`.
        location: String,
        /// The error.
        source: Box<CaseError>,
    },
    /// A bad value in the rig tables (`[bars]`, `[gauges]`, `[striker]`, `[filter]`,
    /// `[pulse]`), as the setup check words it.
    #[error("{message}")]
    Rig {
        /// Dotted key of the value, e.g. `striker.velocity` (empty if unknown).
        key: String,
        /// What is wrong, with the value and the allowed range.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{key} = {value}: {allowed}")]
    Invalid {
        /// Dotted path of the parameter, e.g. `contact.friction`.
        key: String,
        /// The offending value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}

/// The file formats a case or study may be written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.toml`
    Toml,
    /// `.yaml` / `.yml`
    Yaml,
}

impl Format {
    /// The format chosen by a file's extension (`.toml`, `.yaml`, `.yml`); TOML otherwise.
    pub fn of(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some("yaml" | "yml") => Format::Yaml,
            _ => Format::Toml,
        }
    }
}

/// Deserialize `text` (named `path` in messages) as TOML or YAML into `T`, with line-numbered errors.
pub fn parse_text<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
    format: Format,
) -> Result<T, CaseError> {
    parse_text_seed(text, path, format, std::marker::PhantomData::<T>)
}

/// [`parse_text`] with a seed: a deserializer that carries context (e.g. the file's folder).
pub fn parse_text_seed<T, S>(
    text: &str,
    path: &Path,
    format: Format,
    seed: S,
) -> Result<T, CaseError>
where
    S: for<'de> serde::de::DeserializeSeed<'de, Value = T>,
{
    let message = match format {
        Format::Toml => match toml::Deserializer::parse(text).and_then(|d| seed.deserialize(d)) {
            Ok(v) => return Ok(v),
            Err(e) => toml_message(&e, text),
        },
        Format::Yaml => {
            match serde_saphyr::with_deserializer_from_str(text, |d| seed.deserialize(d)) {
                Ok(v) => return Ok(v),
                Err(e) => limits::shorten_words(e.to_string().trim_start_matches("error: ")),
            }
        }
    };
    Err(CaseError::Parse { path: path.to_path_buf(), message })
}

/// A one-line TOML error message that leads with `line L, column C`.
fn toml_message(e: &toml::de::Error, text: &str) -> String {
    let msg = limits::shorten_words(e.message().trim());
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let col = before.len() - line_start + 1;
            // Quote the offending line, so the message names the key even for a type error.
            let source =
                crate::limits::shorten(text[line_start..].lines().next().unwrap_or("").trim());
            format!("line {line}, column {col}: {msg} (in `{source}`)")
        }
        None => msg,
    }
}

impl Case {
    /// Read and validate a case file (TOML or YAML by extension). Relative mesh paths are
    /// resolved against the file's folder.
    pub fn from_path(path: &Path) -> Result<Case, CaseError> {
        let text = limits::read_text(path, limits::MAX_CONFIG_FILE_BYTES)
            .map_err(|source| CaseError::Io { path: path.to_path_buf(), source })?;
        let format = Format::of(path);
        let mut case: Case = parse_text(&text, path, format)?;
        case.resolve_paths(path.parent().unwrap_or(Path::new(".")));
        case.validate()
            .and_then(|()| case.check_consistency())
            .map_err(|e| in_file(e, path, &text))?;
        Ok(case)
    }

    /// Resolve a relative mesh file path and a relative incident pulse file against `dir` into
    /// one canonical absolute path each (presets and absolute paths are left alone, so
    /// resolving twice changes nothing).
    pub fn resolve_paths(&mut self, dir: &Path) {
        if !is_mesh_preset(&self.specimen.mesh) {
            self.specimen.mesh = absolute_path(dir, &self.specimen.mesh);
        }
        if let Some(pulse) = &mut self.loading.incident_pulse {
            *pulse = absolute_path(dir, pulse);
        }
    }

    /// The rig of a bar-loaded case as `analyze --setup` reads it: the case's `[bars]`,
    /// `[gauges]`, `[striker]`, `[filter]` and `[pulse]`, and its specimen's nominal diameter
    /// and height.
    pub fn rig(&self) -> Setup {
        Setup {
            bars: self.bars.clone(),
            gauges: self.gauges.clone(),
            specimen: Specimen { diameter: self.specimen.diameter, length: self.specimen.height },
            filter: self.filter.clone(),
            pulse: self.pulse.clone(),
            striker: self.striker.clone(),
        }
    }

    /// The grid spacing `[dx, dy, dz]` in m.
    pub fn grid_spacing(&self) -> Result<[f64; 3], CaseError> {
        if let Some(s) = self.grid.spacing {
            return Ok(s);
        }
        crate::mesh::grid_preset(&self.grid.preset).ok_or_else(|| CaseError::Invalid {
            key: "grid.preset".into(),
            value: format!("{:?}", self.grid.preset),
            allowed: "one of G0, G1, G2, G3, G4, G5, or give grid.spacing = [dx, dy, dz]".into(),
        })
    }

    /// Check every value against its own allowed range (the table of [`crate::limits`], also
    /// in docs/limits.md) and the sizes a single key asks for (`output.snapshots`). Each key
    /// is checked on its own, so a study can check one override on any case; the checks
    /// between keys are [`Case::check_consistency`].
    pub fn validate(&self) -> Result<(), CaseError> {
        check_folder_name("name", &self.name)?;
        let s = &self.specimen;
        in_range(&limits::SPECIMEN_DIAMETER, s.diameter)?;
        in_range(&limits::SPECIMEN_HEIGHT, s.height)?;
        let spacing = self.grid_spacing()?;
        for (axis, h) in ["dx", "dy", "dz"].iter().zip(spacing) {
            let range = &limits::GRID_SPACING;
            check(&format!("grid.spacing.{axis}"), h, range.contains(h), &range.allowed())?;
        }
        self.material.validate_ranges().map_err(material_error)?;
        in_range(&limits::LOADING_VELOCITY, self.loading.velocity)?;
        in_range(&limits::END_TIME, self.loading.end_time)?;
        in_range(&limits::FRICTION, self.contact.friction)?;
        if let Some(k) = self.contact.penalty.value() {
            in_range(&limits::PENALTY, k)?;
        }
        if let Some(dt) = self.time.dt.value() {
            in_range(&limits::TIME_STEP, dt)?;
        }
        if let Some(safety) = self.time.safety.value() {
            in_range(&limits::SAFETY, safety)?;
        }
        in_range(&limits::HISTORY_INTERVAL, self.output.history_interval)?;
        let snapshots = self.output.snapshots;
        if snapshots > limits::MAX_SNAPSHOTS {
            return Err(CaseError::Invalid {
                key: "output.snapshots".into(),
                value: snapshots.to_string(),
                allowed: format!("must be <= {} (one .vtu file each)", limits::MAX_SNAPSHOTS),
            });
        }
        Ok(())
    }

    /// The checks between keys of a valid case ([`Case::validate`] first): the yield and
    /// saturation stresses below Young's modulus, an explicit dt and the history interval
    /// within the end time, at most [`limits::MAX_STEPS`] steps of an explicit dt and
    /// [`limits::MAX_HISTORY_ROWS`] history rows, the grid of a preset specimen
    /// ([`check_grid`]) and its symmetry (element faces on the mirror planes).
    /// [`Case::from_path`] and [`crate::shpb::ShpbModel::new`] run both.
    pub fn check_consistency(&self) -> Result<(), CaseError> {
        self.material.validate().map_err(material_error)?;
        let end = self.loading.end_time;
        let at_most_end = format!("must be <= loading.end_time = {} s", shown(end));
        if let Some(dt) = self.time.dt.value() {
            check("time.dt", dt, dt <= end, &at_most_end)?;
            check_steps("time.dt", dt, end / dt)?;
        }
        let interval = self.output.history_interval;
        check("output.history_interval", interval, interval <= end, &at_most_end)?;
        let rows = limits::MAX_HISTORY_ROWS as f64;
        let few_rows = format!(
            "must be >= loading.end_time / {rows} = {} s (at most {} history rows, docs/limits.md)",
            shown(end / rows),
            limits::MAX_HISTORY_ROWS
        );
        check("output.history_interval", interval, end / interval <= rows, &few_rows)?;
        let s = &self.specimen;
        if is_mesh_preset(&s.mesh) {
            check_grid(self.grid_spacing()?, [s.diameter, s.height, s.diameter], "the specimen")?;
        }
        self.check_symmetry()?;
        self.check_rig()
    }

    /// A symmetric model of a preset needs element faces on its mirror planes: an even number
    /// of cells across the central block (a mesh file is checked when the model is built).
    fn check_symmetry(&self) -> Result<(), CaseError> {
        let s = &self.specimen;
        let Ok(preset) = s.mesh.parse::<crate::mesh::SpecimenPreset>() else { return Ok(()) };
        if s.symmetry == Symmetry::None || preset.divisions().n.is_multiple_of(2) {
            return Ok(());
        }
        Err(CaseError::Invalid {
            key: "specimen.symmetry".into(),
            value: format!("{:?} with specimen.mesh = {:?}", s.symmetry.name(), s.mesh),
            allowed: "must be \"none\" for B0 and B4, whose central row of elements lies across \
                      the axis; \"half\" and \"quarter\" need element faces on the planes \
                      x = 0 and z = 0 (B1, B2, B3, B5, B6)"
                .into(),
        })
    }

    /// The rig tables (their ranges, and the gauges on their bars), and for a bar-loaded case
    /// the specimen against the bars, the striker's pulse against the incident gauge and the
    /// end time against the far bar ends; a measured pulse only with bars.
    fn check_rig(&self) -> Result<(), CaseError> {
        let rig = self.rig();
        rig.validate().map_err(rig_error)?;
        if self.loading.kind == LoadingKind::Velocity {
            return match &self.loading.incident_pulse {
                None => Ok(()),
                Some(path) => Err(CaseError::Invalid {
                    key: "loading.incident_pulse".into(),
                    value: format!("{path:?}"),
                    allowed: "needs loading.kind = \"bars\" (a velocity-loaded case has no bars)"
                        .into(),
                }),
            };
        }
        let (d, bar) = (self.specimen.diameter, self.bars.diameter);
        let fits = format!(
            "must be <= bars.diameter = {} m: the specimen sits on the bar face",
            shown(bar)
        );
        check("specimen.diameter", d, d <= bar, &fits)?;
        let c0 = rig.wave_speed();
        if self.loading.incident_pulse.is_none() {
            let wave = crate::shpb::bars::IncidentWave::striker(&rig);
            let pulse = wave.duration();
            let round_trip = 2.0 * self.gauges.incident_distance / c0;
            let allowed = format!(
                "gives an incident pulse of {} s ({}), which must be shorter than the round trip 2 d_I / c0 = {} s of gauges.incident_distance, or the pulse overlaps its reflection at the gauge",
                limits::approx(pulse),
                wave.duration_explained(),
                limits::approx(round_trip)
            );
            check("striker.length", self.striker.length, pulse < round_trip, &allowed)?;
        }
        let (limit, reason) = crate::shpb::bars::record_time_limit(&rig);
        let end = self.loading.end_time;
        let allowed = format!(
            "must be below {} s: after that {reason} within the record",
            limits::approx(limit)
        );
        check("loading.end_time", end, end < limit, &allowed)
    }
}

/// `path` as one canonical absolute path, relative paths taken against `dir`.
fn absolute_path(dir: &Path, path: &str) -> String {
    if Path::new(path).is_absolute() {
        return path.to_string();
    }
    let joined = dir.join(path);
    let absolute =
        std::fs::canonicalize(&joined).or_else(|_| std::path::absolute(&joined)).unwrap_or(joined);
    absolute.to_string_lossy().into_owned()
}

/// A setup check's error as a case error on its key: the setup's messages lead with the dotted
/// key they are about (`striker.velocity = …`).
fn rig_error(e: SignalError) -> CaseError {
    let message = e.to_string().trim_start_matches("setup: ").to_string();
    let key = match &e {
        SignalError::FilterWindow { .. } => "filter.window".to_string(),
        SignalError::FilterLimit { key, .. } => format!("filter.{key}"),
        _ => message.split([' ', '=']).next().unwrap_or("").to_string(),
    };
    CaseError::Rig { key, message }
}

/// The dotted keys (`bars.incident_length`) a message mentions, in order.
fn dotted_keys(message: &str) -> impl Iterator<Item = &str> {
    let word = |c: char| c.is_ascii_lowercase() || c == '_';
    message.split(move |c: char| !(word(c) || c == '.')).filter(move |w| {
        let parts: Vec<&str> = w.split('.').collect();
        parts.len() == 2 && parts.iter().all(|p| !p.is_empty() && p.chars().all(word))
    })
}

/// A material parameter error as a case error at `material.<name>`.
fn material_error(e: crate::material::ParamError) -> CaseError {
    match e {
        crate::material::ParamError::OutOfRange { name, value, allowed } => {
            CaseError::Invalid { key: format!("material.{name}"), value: shown(value), allowed }
        }
    }
}

/// Check the grid `spacing` (m) against a specimen box of `extent` (m, x y z; `what` names it
/// in messages): no spacing may exceed the specimen's extent along its axis (the specimen would
/// sit inside one cell), and the estimated active grid nodes
/// ([`limits::grid_nodes_estimate`]) must stay within [`limits::MAX_GRID_NODES`].
pub fn check_grid(spacing: [f64; 3], extent: [f64; 3], what: &str) -> Result<(), CaseError> {
    for (d, axis) in ["dx", "dy", "dz"].iter().enumerate() {
        if spacing[d] > extent[d] {
            return Err(CaseError::Invalid {
                key: format!("grid.spacing.{axis}"),
                value: shown(spacing[d]),
                allowed: format!(
                    "must be <= the extent of {what} along {} ({} m): coarser, the whole specimen sits in one grid cell",
                    ["x", "y", "z"][d],
                    shown(extent[d])
                ),
            });
        }
    }
    let nodes = limits::grid_nodes_estimate(extent, spacing);
    if nodes > limits::MAX_GRID_NODES {
        return Err(CaseError::Invalid {
            key: "grid.spacing".into(),
            value: format!("[{}, {}, {}]", shown(spacing[0]), shown(spacing[1]), shown(spacing[2])),
            allowed: format!(
                "gives about {} grid nodes for {what} ({} × {} × {} m, x and z doubled for barrelling); at most {} are allowed (64 bytes each per thread, docs/limits.md): use a coarser grid",
                limits::approx(nodes),
                shown(extent[0]),
                shown(extent[1]),
                shown(extent[2]),
                shown(limits::MAX_GRID_NODES)
            ),
        });
    }
    Ok(())
}

/// Refuse more than [`limits::MAX_STEPS`] time steps (`steps` = end time / dt).
fn check_steps(key: &str, dt: f64, steps: f64) -> Result<(), CaseError> {
    let allowed = format!(
        "gives {} time steps to loading.end_time; at most {} are allowed (docs/limits.md)",
        limits::approx(steps),
        shown(limits::MAX_STEPS)
    );
    check(key, dt, steps <= limits::MAX_STEPS, &allowed)
}

/// `e` located in the case file `path` with contents `text`: the line of an invalid key.
fn in_file(e: CaseError, path: &Path, text: &str) -> CaseError {
    let line = match &e {
        CaseError::Invalid { key, .. } => key_line(text, key),
        // A rig check may name several keys (a gauge and its bar): the first in the file.
        CaseError::Rig { key, message } => std::iter::once(key.as_str())
            .chain(dotted_keys(message))
            .find_map(|k| key_line(text, k)),
        _ => None,
    };
    let location = match line {
        Some(line) => format!("{}, line {line}", path.display()),
        None => path.display().to_string(),
    };
    CaseError::InFile { location, source: Box::new(e) }
}

/// The 1-based line where the dotted `key` (e.g. `contact.friction`, `grid.spacing.dx`) is
/// assigned in a TOML or YAML case file: the line `key = …` / `key: …` after the line of its
/// section (`[contact]` / `contact:`), or a line `contact.friction = …`. `None` if not found.
fn key_line(text: &str, key: &str) -> Option<usize> {
    let key = [".dx", ".dy", ".dz"].iter().find_map(|a| key.strip_suffix(a)).unwrap_or(key);
    let (section, last) = key.rsplit_once('.')?;
    let assigns = |line: &str, name: &str| {
        line.trim_start().strip_prefix(name).is_some_and(|rest| {
            let rest = rest.trim_start();
            rest.starts_with('=') || rest.starts_with(':')
        })
    };
    let lines: Vec<&str> = text.lines().collect();
    if let Some(i) = lines.iter().position(|l| assigns(l, &format!("{section}.{last}"))) {
        return Some(i + 1);
    }
    let header = lines.iter().position(|l| {
        let l = l.trim();
        l == format!("[{section}]") || (l.starts_with(section) && l[section.len()..].trim() == ":")
    })?;
    lines[header + 1..]
        .iter()
        .take_while(|l| !l.trim_start().starts_with('['))
        .position(|l| assigns(l, last))
        .map(|i| header + i + 2)
}

/// A case or study name becomes a folder name (`results/<name>`): one plain, non-empty path
/// component, so that no name can write outside the results folder. The one rule for `run`,
/// `sweep` and `run-case`.
pub fn check_folder_name(key: &str, name: &str) -> Result<(), CaseError> {
    let plain = !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(|c| c.is_control() || is_invisible_format(c))
        && name.len() <= 255;
    if plain {
        return Ok(());
    }
    Err(CaseError::Invalid {
        key: key.into(),
        value: format!("{name:?}"),
        allowed: "must be a plain, non-empty folder name (no '/', '\\', '..', control or direction-override characters; at most 255 bytes)"
            .into(),
    })
}

/// Bidirectional overrides, isolates and marks and zero-width characters: they make a name
/// display as another.
fn is_invisible_format(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{061C}' | '\u{FEFF}')
}

/// True for the mesh preset names `B0`…`B6`.
pub fn is_mesh_preset(name: &str) -> bool {
    matches!(name, "B0" | "B1" | "B2" | "B3" | "B4" | "B5" | "B6")
}

/// `range.key = value` must lie in `range`.
fn in_range(range: &Range, value: f64) -> Result<(), CaseError> {
    check(range.key, value, range.contains(value), &range.allowed())
}

fn check(key: &str, value: f64, ok: bool, allowed: &str) -> Result<(), CaseError> {
    if ok {
        return Ok(());
    }
    Err(CaseError::Invalid { key: key.into(), value: shown(value), allowed: allowed.into() })
}

#[cfg(test)]
mod tests {
    use super::key_line;

    #[test]
    fn key_line_finds_toml_and_yaml_keys() {
        let toml = "name = \"x\"\n[grid]\nspacing = [1, 2, 3]\n[contact]\nfriction = 11.0\n";
        assert_eq!(key_line(toml, "contact.friction"), Some(5));
        assert_eq!(key_line(toml, "grid.spacing.dy"), Some(3));
        assert_eq!(key_line(toml, "material.density"), None);
        assert_eq!(key_line("contact.friction = 3\n", "contact.friction"), Some(1));
        let yaml = "name: x\ncontact:\n  friction: 11\n";
        assert_eq!(key_line(yaml, "contact.friction"), Some(3));
    }
}
