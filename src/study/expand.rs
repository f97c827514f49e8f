//! Expansion of a study into its cases, and the stable case id.

use super::overrides::{apply_overrides, case_tree, check_input_files, get_path};
use super::spec::{Overrides, StudySpec, SweepMode};
use super::StudyError;
use crate::shpb::case::CaseError;
use crate::shpb::case::{is_mesh_preset, LoadingKind};
use crate::shpb::Case;
use serde_json::Value;
use std::collections::HashSet;

/// One fully resolved case of a study.
#[derive(Clone, Debug)]
pub struct StudyCase {
    /// Stable id: a hash of the resolved case, see [`case_id`].
    pub id: String,
    /// The resolved case.
    pub case: Case,
    /// The swept parameters of this case: (dotted path, value in the resolved case).
    pub params: Vec<(String, Value)>,
}

impl StudyCase {
    /// A short label such as `contact.friction=0.1, specimen.mesh=B0` (the id if nothing is swept).
    pub fn label(&self) -> String {
        if self.params.is_empty() {
            return self.id.clone();
        }
        let parts: Vec<String> =
            self.params.iter().map(|(p, v)| format!("{p}={}", plain(v))).collect();
        parts.join(", ")
    }
}

/// A value as a user would write it (strings without quotes).
pub fn plain(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Expand the study: the sweep points (product or zip of the axes), then the extra cases, each
/// applied to the base case and checked. Duplicate cases (same id) are kept once.
///
/// The number of cases is checked against [`crate::limits::MAX_STUDY_CASES`] before anything
/// is expanded. The time is linear in the number of cases.
pub fn expand(spec: &StudySpec) -> Result<Vec<StudyCase>, StudyError> {
    check_case_count(spec)?;
    let mut points = sweep_points(spec);
    points.extend(spec.extra.iter().cloned());
    if points.is_empty() {
        points.push(Vec::new());
    }
    let columns = swept_paths(spec);
    let mut cases: Vec<StudyCase> = Vec::with_capacity(points.len());
    let mut ids: HashSet<String> = HashSet::with_capacity(points.len());
    for (i, overrides) in points.iter().enumerate() {
        let in_case = |source| StudyError::Case { path: spec.path.clone(), index: i + 1, source };
        let mut case = apply_overrides(&spec.base, overrides).map_err(in_case)?;
        case.resolve_paths(&spec.dir);
        case.check_consistency().map_err(|e| in_case(e.into()))?;
        check_input_files(&case).map_err(in_case)?;
        let id = case_id(&case);
        if !ids.insert(id.clone()) {
            continue;
        }
        let tree = case_tree(&case);
        let params = columns
            .iter()
            .map(|p| (p.clone(), get_path(&tree, p).cloned().unwrap_or(Value::Null)))
            .collect();
        cases.push(StudyCase { id, case, params });
    }
    Ok(cases)
}

/// Refuse a study whose sweep points (product or zip of the axis lengths) plus extra cases
/// exceed [`crate::limits::MAX_STUDY_CASES`], before anything is expanded.
fn check_case_count(spec: &StudySpec) -> Result<(), StudyError> {
    let lengths: Vec<usize> = spec.axes.iter().map(|a| a.values.len()).collect();
    let points = match spec.mode {
        _ if lengths.is_empty() => Some(0),
        SweepMode::Zip => lengths.first().copied(),
        SweepMode::Product => lengths.iter().try_fold(1usize, |n, &l| n.checked_mul(l)),
    };
    let total = points.and_then(|p| p.checked_add(spec.extra.len()));
    let limit = crate::limits::MAX_STUDY_CASES;
    if total.is_some_and(|t| t <= limit) {
        return Ok(());
    }
    let shown: Vec<String> = lengths.iter().map(|l| l.to_string()).collect();
    let count = match total {
        Some(t) => t.to_string(),
        None => "more than 2^64".into(),
    };
    let joiner = if spec.mode == SweepMode::Zip { " zipped with " } else { " × " };
    Err(StudyError::Parse(CaseError::Parse {
        path: spec.path.clone(),
        message: format!(
            "the study expands to {count} cases (axis lengths {} + {} extra cases); at most {limit} are allowed (docs/limits.md): split it into several studies",
            shown.join(joiner),
            spec.extra.len()
        ),
    }))
}

/// The overrides of every sweep point.
fn sweep_points(spec: &StudySpec) -> Vec<Overrides> {
    let axes = &spec.axes;
    if axes.is_empty() {
        return Vec::new();
    }
    match spec.mode {
        SweepMode::Zip => (0..axes[0].values.len())
            .map(|i| axes.iter().map(|a| (a.path.clone(), a.values[i].clone())).collect())
            .collect(),
        SweepMode::Product => axes.iter().fold(vec![Vec::new()], |points, axis| {
            points
                .iter()
                .flat_map(|p| {
                    axis.values.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push((axis.path.clone(), v.clone()));
                        q
                    })
                })
                .collect()
        }),
    }
}

/// Every path that some axis or extra case sets, in order of first appearance.
fn swept_paths(spec: &StudySpec) -> Vec<String> {
    let mut paths: Vec<String> = Vec::new();
    let mut seen: HashSet<&str> = HashSet::new();
    let all = spec.axes.iter().map(|a| &a.path).chain(spec.extra.iter().flatten().map(|(p, _)| p));
    for p in all {
        if seen.insert(p.as_str()) {
            paths.push(p.clone());
        }
    }
    paths
}

/// The stable id of a resolved case: FNV-1a 64 of its canonical JSON (object keys sorted,
/// numbers in serde_json's shortest round-trip form), as 16 hex digits. It depends only on the
/// case's values, not on the file format, key order or the process; a mesh file enters by its
/// content (its FNV-1a hash), not by its path, so the id does not depend on how the study path
/// was typed or where its folder is; so does a measured incident pulse file. The rig tables
/// (`bars`, `gauges`, `striker`, `filter`, `pulse`) and `loading.kind` do not enter a
/// velocity-loaded case's run, and are left out of its id: a velocity-loaded case's id does
/// not depend on a rig it does not use.
pub fn case_id(case: &Case) -> String {
    let mut tree = case_tree(case);
    for pointer in ["/specimen/mesh", "/loading/incident_pulse"] {
        let Some(file) = tree.pointer_mut(pointer) else { continue };
        if let Some(bytes) =
            file.as_str().filter(|m| !is_mesh_preset(m)).and_then(|m| std::fs::read(m).ok())
        {
            *file = Value::String(format!("file:{:016x}", fnv1a64(&bytes)));
        }
    }
    if case.loading.kind == LoadingKind::Velocity {
        if let Value::Object(map) = &mut tree {
            for rig in ["bars", "gauges", "striker", "filter", "pulse"] {
                map.remove(rig);
            }
        }
        if let Some(Value::Object(loading)) = tree.get_mut("loading") {
            loading.remove("kind");
        }
    }
    let mut text = String::new();
    canonical_json(&tree, &mut text);
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// Write `v` as JSON with object keys sorted and −0.0 as 0.0.
fn canonical_json(v: &Value, out: &mut String) {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort_unstable();
            out.push('{');
            for (i, k) in keys.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*k).clone()).to_string());
                out.push(':');
                canonical_json(&map[k.as_str()], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(item, out);
            }
            out.push(']');
        }
        // −0.0 is the same case as 0.0 (e.g. friction): one id.
        Value::Number(n) if n.as_f64().is_some_and(|v| v == 0.0 && v.is_sign_negative()) => {
            out.push_str(&Value::from(0.0).to_string())
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::fnv1a64;

    #[test]
    fn fnv1a64_matches_published_vectors() {
        // Reference values of the FNV test suite (Fowler/Noll/Vo).
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }
}
