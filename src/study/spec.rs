//! The study file: a base case, sweep axes over dotted case paths, and explicit extra cases.
//!
//! Parsing is done with serde visitors and seeds, so that every check (unknown path, wrong type,
//! empty axis, bad range sugar, zip lengths, missing base file) is raised while the parser is
//! inside the offending value: TOML and YAML then attach the line and column themselves.

use super::overrides::check_override;
use super::sweep_error::SweepError;
use super::StudyError;
use crate::shpb::case::{check_folder_name, parse_text_seed, Format};
use crate::shpb::figures::ForceAxis;
use crate::shpb::Case;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};

/// How the sweep axes combine into cases.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepMode {
    /// Every combination of the axes' values (Cartesian product, first axis slowest).
    #[default]
    Product,
    /// The i-th case takes the i-th value of every axis; all axes have the same length.
    Zip,
}

/// One sweep axis: a dotted case path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted path into the case, e.g. `contact.friction`.
    pub path: String,
    /// The values, in order (already checked against the case schema).
    pub values: Vec<Value>,
}

/// One explicit extra case: overrides of the base case, as (dotted path, value) pairs.
pub type Overrides = Vec<(String, Value)>;

/// A parsed and checked study file.
#[derive(Clone, Debug)]
pub struct StudySpec {
    /// The study name (results go to `results/<name>/`).
    pub name: String,
    /// The base case every sweep point and extra case starts from.
    pub base: Case,
    /// How the axes combine.
    pub mode: SweepMode,
    /// The sweep axes in file order.
    pub axes: Vec<Axis>,
    /// Explicit extra cases, each applied to the base alone.
    pub extra: Vec<Overrides>,
    /// The study file's folder (relative mesh paths are resolved against it).
    pub dir: PathBuf,
    /// The study file.
    pub path: PathBuf,
    /// The study file's text (shown in the report).
    pub text: String,
    /// How the study's plots are drawn (`[plots]`).
    pub plots: PlotSpec,
}

/// The `[plots]` table of a study file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlotSpec {
    /// What forces.png draws the forces against: `"time"` (µs), `"onset"` (µs since contact
    /// on both planes) or `"strain"` (engineering strain since onset); left out, `"onset"` if
    /// the study sweeps the mesh, the grid or `contact.points`, else `"time"`.
    pub force_axis: Option<ForceAxis>,
}

impl StudySpec {
    /// Read, parse and check a study file (TOML or YAML by extension).
    pub fn from_path(path: &Path) -> Result<StudySpec, StudyError> {
        let text = crate::limits::read_text(path, crate::limits::MAX_CONFIG_FILE_BYTES)
            .map_err(|source| StudyError::Io { path: path.to_path_buf(), source })?;
        Self::from_text(&text, path)
    }

    /// Parse and check the text of a study file named `path` (used for messages, the format
    /// and the folder against which `base` and mesh paths are resolved).
    pub fn from_text(text: &str, path: &Path) -> Result<StudySpec, StudyError> {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let file = parse_text_seed(text, path, Format::of(path), StudyVisitor { dir })?;
        Ok(StudySpec {
            name: file.name,
            base: file.base.unwrap_or_default(),
            mode: file.sweep.mode,
            axes: file.sweep.axes,
            extra: file.cases,
            dir: dir.to_path_buf(),
            path: path.to_path_buf(),
            text: text.to_string(),
            plots: file.plots,
        })
    }
}

/// The keys a study file may have at the top level.
const STUDY_KEYS: &[&str] = &["name", "base", "sweep", "cases", "plots"];

/// The study file as parsed. Its seeds check everything while the parser still knows where it
/// is (so errors carry the line), and read the base case file; every seed carries the study
/// file's folder, against which `base` and mesh paths are resolved.
struct StudyFile {
    name: String,
    base: Option<Case>,
    sweep: Sweep,
    cases: Vec<Overrides>,
    plots: PlotSpec,
}

#[derive(Default)]
struct Sweep {
    mode: SweepMode,
    axes: Vec<Axis>,
}

/// A study name: used as a folder name, so one plain path component.
struct StudyName(String);

impl<'de> Deserialize<'de> for StudyName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        check_folder_name("study name", &name).map_err(de::Error::custom)?;
        Ok(StudyName(name))
    }
}

/// The whole study file.
struct StudyVisitor<'a> {
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for StudyVisitor<'_> {
    type Value = StudyFile;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<StudyFile, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for StudyVisitor<'_> {
    type Value = StudyFile;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a study: name, base, [sweep], [[cases]] and [plots]")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<StudyFile, A::Error> {
        let mut name = None;
        let mut base = None;
        let mut sweep = Sweep::default();
        let mut cases = Vec::new();
        let mut plots = PlotSpec::default();
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "name" => name = Some(map.next_value::<StudyName>()?.0),
                "base" => base = Some(map.next_value_seed(BaseSeed { dir: self.dir })?),
                "sweep" => sweep = map.next_value_seed(SweepSeed { dir: self.dir })?,
                "cases" => cases = map.next_value_seed(CasesSeed { dir: self.dir })?,
                "plots" => plots = map.next_value()?,
                _ => map.next_value_seed(UnknownKey(key))?,
            }
        }
        let name = name.ok_or_else(|| de::Error::missing_field("name"))?;
        Ok(StudyFile { name, base, sweep, cases, plots })
    }
}

/// `base = "path/to/case.toml"` (relative to the study file) or an inline `[base]` case table.
struct BaseSeed<'a> {
    dir: &'a Path,
}

/// A top-level key that is not part of the schema: refused while the parser is at its value,
/// so the error carries the key's line.
struct UnknownKey(String);

impl<'de> DeserializeSeed<'de> for UnknownKey {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, _d: D) -> Result<(), D::Error> {
        Err(de::Error::unknown_field(&self.0, STUDY_KEYS))
    }
}

impl<'de> DeserializeSeed<'de> for BaseSeed<'_> {
    type Value = Case;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Case, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for BaseSeed<'_> {
    type Value = Case;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a path to a case file, or an inline case table")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Case, E> {
        let file = self.dir.join(v);
        Case::from_path(&file).map_err(|e| E::custom(format!("base case: {e}")))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Case, A::Error> {
        let mut case = Case::deserialize(de::value::MapAccessDeserializer::new(map))?;
        case.resolve_paths(self.dir);
        case.validate().map_err(de::Error::custom)?;
        Ok(case)
    }
}

struct SweepSeed<'a> {
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for SweepSeed<'_> {
    type Value = Sweep;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Sweep, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for SweepSeed<'_> {
    type Value = Sweep;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a table of sweep axes: \"dotted.case.path\" = [values], and mode")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Sweep, A::Error> {
        let mut sweep = Sweep::default();
        while let Some(key) = map.next_key::<String>()? {
            if key == "mode" {
                sweep.mode = map.next_value()?;
            } else {
                sweep.axes.extend(map.next_value_seed(AxisSeed { path: key, dir: self.dir })?);
            }
        }
        check_unique(&sweep.axes).map_err(de::Error::custom)?;
        check_zip(&sweep).map_err(de::Error::custom)?;
        Ok(sweep)
    }
}

/// Each path is swept once (`"a.b"` and a nested `a.b` are the same path).
fn check_unique(axes: &[Axis]) -> Result<(), SweepError> {
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.path == a.path) {
            return Err(SweepError::Twice { path: a.path.clone() });
        }
    }
    Ok(())
}

/// In zip mode all axes must have the same length.
fn check_zip(sweep: &Sweep) -> Result<(), SweepError> {
    let Some(first) = sweep.axes.first() else { return Ok(()) };
    if sweep.mode != SweepMode::Zip {
        return Ok(());
    }
    match sweep.axes.iter().find(|a| a.values.len() != first.values.len()) {
        None => Ok(()),
        Some(other) => Err(SweepError::ZipLengths {
            first: first.path.clone(),
            first_values: first.values.len(),
            other: other.path.clone(),
            other_values: other.values.len(),
        }),
    }
}

/// One sweep entry: a list of values, a range sugar table, or (TOML's unquoted dotted keys,
/// YAML nesting) a table of further entries below `path`.
struct AxisSeed<'a> {
    path: String,
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for AxisSeed<'_> {
    type Value = Vec<Axis>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<Axis>, D::Error> {
        d.deserialize_any(self)
    }
}

/// The keys of the range sugar tables.
const SUGAR_KEYS: &[&str] = &["linspace", "start", "stop", "step"];

impl<'de> Visitor<'de> for AxisSeed<'_> {
    type Value = Vec<Axis>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "for sweep axis `{}` a list of values, {{ linspace = [first, last, n] }} \
             or {{ start = .., stop = .., step = .. }}",
            self.path
        )
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<Axis>, A::Error> {
        let mut values = Vec::new();
        while let Some(v) = seq.next_element::<Value>()? {
            values.push(v);
        }
        axis(self.path, values, self.dir).map_err(de::Error::custom)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Vec<Axis>, A::Error> {
        let mut axes = Vec::new();
        let mut sugar = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if SUGAR_KEYS.contains(&key.as_str()) {
                sugar.insert(key, map.next_value::<Value>()?);
            } else {
                let path = format!("{}.{key}", self.path);
                axes.extend(map.next_value_seed(AxisSeed { path, dir: self.dir })?);
            }
        }
        if sugar.is_empty() {
            return Ok(axes);
        }
        if !axes.is_empty() {
            return Err(de::Error::custom(format!(
                "sweep axis `{}` mixes range keys (linspace, start, stop, step) with case keys",
                self.path
            )));
        }
        let values = super::sugar::expand(&sugar).map_err(|e| {
            de::Error::custom(SweepError::Range { path: self.path.clone(), source: Box::new(e) })
        })?;
        axis(self.path, values, self.dir).map_err(de::Error::custom)
    }
}

/// A checked axis: non-empty, every value valid at `path` in the case schema (mesh files
/// relative to `dir`).
fn axis(path: String, values: Vec<Value>, dir: &Path) -> Result<Vec<Axis>, SweepError> {
    if values.is_empty() {
        return Err(SweepError::Empty { path });
    }
    for v in &values {
        check_override(&path, v, dir).map_err(|source| SweepError::Value {
            path: path.clone(),
            value: v.clone(),
            source: Box::new(source),
        })?;
    }
    Ok(vec![Axis { path, values }])
}

struct CasesSeed<'a> {
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for CasesSeed<'_> {
    type Value = Vec<Overrides>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<Overrides>, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for CasesSeed<'_> {
    type Value = Vec<Overrides>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a list of extra cases, each a table of \"dotted.case.path\" = value")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<Overrides>, A::Error> {
        let mut cases = Vec::new();
        let seed = || OverridesSeed { prefix: String::new(), dir: self.dir };
        while let Some(case) = seq.next_element_seed(seed())? {
            cases.push(case);
        }
        Ok(cases)
    }
}

/// A table of overrides; nested tables extend the dotted path.
struct OverridesSeed<'a> {
    prefix: String,
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for OverridesSeed<'_> {
    type Value = Overrides;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Overrides, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for OverridesSeed<'_> {
    type Value = Overrides;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a table of \"dotted.case.path\" = value")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Overrides, A::Error> {
        let mut out = Vec::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.prefix.is_empty() { key } else { format!("{}.{key}", self.prefix) };
            out.extend(map.next_value_seed(OverrideValueSeed { path, dir: self.dir })?);
        }
        Ok(out)
    }
}

/// One override value: a nested table recurses, anything else is checked against the schema.
struct OverrideValueSeed<'a> {
    path: String,
    dir: &'a Path,
}

impl<'de> DeserializeSeed<'de> for OverrideValueSeed<'_> {
    type Value = Overrides;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Overrides, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for OverrideValueSeed<'_> {
    type Value = Overrides;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a value for `{}`", self.path)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Overrides, A::Error> {
        OverridesSeed { prefix: self.path, dir: self.dir }.visit_map(map)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Overrides, A::Error> {
        let v = Value::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
        self.leaf(v)
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Overrides, E> {
        self.leaf(Value::from(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Overrides, E> {
        self.leaf(Value::from(v))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Overrides, E> {
        self.leaf(Value::from(v))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Overrides, E> {
        self.leaf(Value::from(v))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Overrides, E> {
        self.leaf(Value::from(v))
    }
}

impl OverrideValueSeed<'_> {
    fn leaf<E: de::Error>(self, v: Value) -> Result<Overrides, E> {
        check_override(&self.path, &v, self.dir)
            .map_err(|e| E::custom(format!("case override `{}` = {v}: {e}", self.path)))?;
        Ok(vec![(self.path, v)])
    }
}
