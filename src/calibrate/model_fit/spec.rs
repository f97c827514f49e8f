//! The campaign file of `calibrate --campaign` (TOML or YAML; paths relative to it): the fit's
//! parameters and the shots and curves it matches.
//!
//! ```toml
//! [fit]
//! parameters = ["y0", "y_inf", "h", "eta", "C", "friction"]   # shared by all shots
//! signal = "gauges"              # or "f_i,f_a"; default: every signal column of each target
//! friction_per_shot = false      # true: each shot its own friction (no shared `friction`)
//! [[shot]]
//! case = "shot-12ms.toml"        # the shot's case file: rig, striker, specimen, temperature
//! target = "shot-12ms.csv"       # its record, as `calibrate --model` reads one
//! window = [0.0, 400e-6]         # optional, s
//! weight = 1.0                   # optional
//! time_offset = true             # optional: fit a trigger delay of this shot
//! noise = 2e-6                   # optional, in the signals' unit; default: estimated
//! [[curve]]
//! file = "quasi-static.csv"      # a homogeneous test, as `calibrate` reads a curve
//! strain_rate = 1e-3             # 1/s (or the file's own columns)
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::calibrate::{Curve, CurveKind};
use crate::limits::{self, Range};
use crate::shpb::case::{parse_text, Format};
use crate::shpb::Case;
use crate::signal::{Delimiter, Table};

use super::campaign::{Campaign, CurveTest, Shot};
use super::params::ModelParam;
use super::target::{Align, Signal, Target, Window};
use super::{ModelFitError, ModelFitOptions};

/// Most shots, and most curves, one campaign may have.
pub const MAX_RECORDS: usize = 64;
/// Weight of a record.
pub const WEIGHT: Range = Range {
    key: "weight",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 1e6,
    max_open: false,
    why: "a relative weight; 0 would drop the record",
};

/// `[fit]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitTable {
    parameters: Option<Vec<String>>,
    signal: Option<String>,
    #[serde(default)]
    friction_per_shot: bool,
}

/// One `[[shot]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShotTable {
    name: Option<String>,
    case: PathBuf,
    target: PathBuf,
    window: Option<[f64; 2]>,
    weight: Option<f64>,
    #[serde(default)]
    time_offset: bool,
    noise: Option<f64>,
    align: Option<String>,
}

/// One `[[curve]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveTable {
    name: Option<String>,
    file: PathBuf,
    strain_rate: Option<f64>,
    temperature: Option<f64>,
    kind: Option<String>,
    from_strain: Option<f64>,
    weight: Option<f64>,
    noise: Option<f64>,
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    #[serde(default)]
    fit: FitTable,
    #[serde(default)]
    shot: Vec<ShotTable>,
    #[serde(default)]
    curve: Vec<CurveTable>,
}

/// A campaign read from its file, with the fit options the file gives.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignSpec {
    /// The shots and curves.
    pub campaign: Campaign,
    /// `[fit] parameters` (default: Eq. 10's four).
    pub parameters: Vec<ModelParam>,
    /// `[fit] friction_per_shot`.
    pub friction_per_shot: bool,
}

impl CampaignSpec {
    /// Read the campaign file at `path` and every case, record and curve it names; `fit`
    /// (`--fit`) overrides `[fit] parameters`.
    pub fn read(path: &Path, fit: Option<&str>) -> Result<Self, ModelFitError> {
        let text = limits::read_text(path, limits::MAX_CONFIG_FILE_BYTES)
            .map_err(|e| bad(path, format!("cannot read it: {e}")))?;
        let file: CampaignFile = parse_text(&text, path, Format::of(path))
            .map_err(|e| ModelFitError::BadOption(e.to_string()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if file.shot.is_empty() {
            return Err(bad(path, "no [[shot]]: a campaign needs at least one shot".into()));
        }
        if file.shot.len() > MAX_RECORDS || file.curve.len() > MAX_RECORDS {
            return Err(bad(path, format!("at most {MAX_RECORDS} shots and {MAX_RECORDS} curves")));
        }
        if file.fit.parameters.as_ref().is_some_and(Vec::is_empty) && fit.is_none() {
            return Err(bad(
                path,
                "[fit] parameters = []: list at least one parameter to fit".into(),
            ));
        }
        let parameters = match fit.or(file.fit.parameters.as_ref().map(|p| p.join(",")).as_deref())
        {
            Some(list) => ModelParam::parse_list(list).map_err(|e| bad(path, e.to_string()))?,
            None => ModelParam::EQ10.to_vec(),
        };
        let signals = file
            .fit
            .signal
            .as_deref()
            .map(Signal::parse_list)
            .transpose()
            .map_err(|e| bad(path, format!("[fit] signal: {e}")))?;
        let shots = file
            .shot
            .iter()
            .enumerate()
            .map(|(k, s)| shot(path, dir, k, s, signals.as_deref()))
            .collect::<Result<Vec<_>, _>>()?;
        let curves = file
            .curve
            .iter()
            .enumerate()
            .map(|(k, c)| curve(path, dir, k, c))
            .collect::<Result<Vec<_>, _>>()?;
        unique_names(
            path,
            shots.iter().map(|s| s.name.as_str()).chain(curves.iter().map(|c| c.name.as_str())),
        )?;
        Ok(Self {
            campaign: Campaign { shots, curves },
            parameters,
            friction_per_shot: file.fit.friction_per_shot,
        })
    }

    /// The fit options of the file over `base` (the command line's).
    pub fn options(&self, base: ModelFitOptions) -> ModelFitOptions {
        ModelFitOptions {
            fit: self.parameters.clone(),
            friction_per_shot: self.friction_per_shot,
            ..base
        }
    }
}

/// `[[shot]]` number `k` (0-based) of the campaign file `path` in folder `dir`.
fn shot(
    path: &Path,
    dir: &Path,
    k: usize,
    s: &ShotTable,
    signals: Option<&[Signal]>,
) -> Result<Shot, ModelFitError> {
    let at = |key: &str| format!("shot[{}].{key}", k + 1);
    let case_path = dir.join(&s.case);
    let case =
        Case::from_path(&case_path).map_err(|e| bad(path, format!("{}: {e}", at("case"))))?;
    let target_path = dir.join(&s.target);
    let table = read_table(&target_path, path, &at("target"))?;
    let target = Target::from_table(&table, signals)
        .and_then(|t| t.check_units(&case, target_section(&case)?).map(|()| t))
        .map_err(|e| bad(path, format!("{}: {}: {e}", at("target"), target_path.display())))?;
    let window = s
        .window
        .map(|[a, b]| format!("{a:e},{b:e}").parse::<Window>())
        .transpose()
        .map_err(|e| bad(path, format!("{}: {e}", at("window"))))?;
    let align = s
        .align
        .as_deref()
        .map_or(Ok(Align::None), str::parse)
        .map_err(|e| bad(path, format!("{}: {e}", at("align"))))?;
    let weight = checked(path, &at("weight"), s.weight.unwrap_or(1.0), &WEIGHT)?;
    let noise = s.noise.map(|n| positive(path, &at("noise"), n)).transpose()?;
    let name = s.name.clone().unwrap_or_else(|| stem(&s.case));
    check_name(path, &at("name"), &name)?;
    Ok(Shot { name, case, target, window, align, weight, time_offset: s.time_offset, noise })
}

/// The initial section A0 (m²) of `case`'s specimen as a run builds it, for
/// [`Target::check_units`].
pub fn target_section(case: &Case) -> Result<f64, ModelFitError> {
    crate::shpb::analysis::initial_section(case)
        .map(|(area0, _)| area0)
        .map_err(|e| ModelFitError::Target(format!("the case's specimen: {e}")))
}

/// `[[curve]]` number `k` (0-based).
fn curve(path: &Path, dir: &Path, k: usize, c: &CurveTable) -> Result<CurveTest, ModelFitError> {
    let at = |key: &str| format!("curve[{}].{key}", k + 1);
    let kind: CurveKind = c
        .kind
        .as_deref()
        .unwrap_or("true")
        .parse()
        .map_err(|e| bad(path, format!("{}: {e}", at("kind"))))?;
    let file = dir.join(&c.file);
    let table = read_table(&file, path, &at("file"))?;
    let from_strain = c.from_strain.unwrap_or(0.0);
    let read = Curve::from_table(&table, kind, from_strain)
        .map_err(|e| bad(path, format!("{}: {}: {e}", at("file"), file.display())))?;
    let (rate, temperature) =
        (c.strain_rate.or(read.strain_rate), c.temperature.or(read.temperature));
    let curve =
        read.at(rate, temperature).map_err(|e| bad(path, format!("{}: {e}", at("file"))))?;
    if curve.len() < crate::calibrate::MIN_TEST_POINTS {
        return Err(bad(
            path,
            format!(
                "{}: {} points; a curve needs at least {}",
                at("file"),
                curve.len(),
                crate::calibrate::MIN_TEST_POINTS
            ),
        ));
    }
    let weight = checked(path, &at("weight"), c.weight.unwrap_or(1.0), &WEIGHT)?;
    let noise = c.noise.map(|n| positive(path, &at("noise"), n)).transpose()?;
    let name = c.name.clone().unwrap_or_else(|| stem(&c.file));
    check_name(path, &at("name"), &name)?;
    Ok(CurveTest { name, curve, weight, noise })
}

/// A record's table (a bad file names its line).
/// `file` is the record named at `key` of the spec file `spec`.
fn read_table(file: &Path, spec: &Path, key: &str) -> Result<Table, ModelFitError> {
    let shown = file.display();
    let text = limits::read_text(file, limits::MAX_TABLE_FILE_BYTES)
        .map_err(|e| bad(spec, format!("{key}: cannot read {shown}: {e}")))?;
    Table::parse_labelled(&text, Delimiter::Comma, &[crate::calibrate::TEST_COLUMN])
        .map_err(|e| bad(spec, format!("{key}: {shown}: {e}")))
}

/// `value` of `key` if inside `range`.
fn checked(path: &Path, key: &str, value: f64, range: &Range) -> Result<f64, ModelFitError> {
    if range.contains(value) {
        Ok(value)
    } else {
        Err(bad(path, format!("{key} = {}: {}", limits::number(value), range.allowed())))
    }
}

/// `value` of `key` if finite and > 0.
fn positive(path: &Path, key: &str, value: f64) -> Result<f64, ModelFitError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(bad(
            path,
            format!(
                "{key} = {}: must be finite and > 0 (in the record's unit)",
                limits::number(value)
            ),
        ))
    }
}

/// A record's name must be usable as a folder name.
fn check_name(path: &Path, key: &str, name: &str) -> Result<(), ModelFitError> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && !name.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(bad(path, format!("{key} = {name:?}: use 1 to 64 of the letters a-z, A-Z, digits, '-', '_', '.' (not first)")))
    }
}

/// No two records of one campaign share a name.
fn unique_names<'a>(
    path: &Path,
    names: impl Iterator<Item = &'a str>,
) -> Result<(), ModelFitError> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        if seen.contains(&name) {
            return Err(bad(
                path,
                format!("two records are named {name:?}: give each a distinct `name`"),
            ));
        }
        seen.push(name);
    }
    Ok(())
}

/// The file stem of `p`, as a record's default name.
fn stem(p: &Path) -> String {
    p.file_stem().and_then(|s| s.to_str()).unwrap_or("record").to_string()
}

/// Bad input naming the campaign file.
fn bad(path: &Path, message: String) -> ModelFitError {
    ModelFitError::BadOption(format!("{}: {}", path.display(), limits::shorten_words(&message)))
}
