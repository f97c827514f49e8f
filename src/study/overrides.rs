//! Overrides of a case at dotted paths, applied to the case's serde value tree and checked by
//! deserializing the result back into [`Case`] (so the case schema is the only authority).

use crate::shpb::case::{is_mesh_preset, CaseError};
use crate::shpb::Case;
use serde_json::Value;
use std::path::Path;

/// A case override that does not fit the case: its path, its value, or a file it names.
#[derive(Debug, thiserror::Error)]
pub enum OverrideError {
    /// The path has an empty part.
    #[error("`{path}` is not a dotted case path like `contact.friction`")]
    NotAPath {
        /// The path as given.
        path: String,
    },
    /// A section on the way does not exist.
    #[error("unknown path: no section `{key}` in {}; known: {}", within(.parent), .known.join(", "))]
    UnknownSection {
        /// The missing section.
        key: String,
        /// The dotted path above it (empty: the case itself).
        parent: String,
        /// The sections there, sorted.
        known: Vec<String>,
    },
    /// A part of the path that is a value, not a section.
    #[error("unknown path: `{path}` is a value, not a section")]
    NotASection {
        /// The dotted path of the value.
        path: String,
    },
    /// The overridden case does not fit the case schema (unknown field, wrong type).
    #[error("{message}")]
    Schema {
        /// The schema's message.
        message: String,
    },
    /// The overridden case has a value outside its range or values that do not fit together.
    #[error(transparent)]
    Invalid(#[from] CaseError),
    /// The specimen mesh is neither a preset nor a file.
    #[error("specimen.mesh = {mesh:?} is neither a preset B0..B6 nor an existing mesh file")]
    MissingMesh {
        /// The mesh as given.
        mesh: String,
    },
    /// The measured incident pulse is not a file.
    #[error("loading.incident_pulse = {pulse:?} is not an existing file")]
    MissingPulse {
        /// The path as given.
        pulse: String,
    },
}

/// Where a section is looked up, as a message names it.
fn within(parent: &str) -> String {
    if parent.is_empty() {
        "the case".into()
    } else {
        format!("`{parent}`")
    }
}

/// The case as a JSON value tree.
pub fn case_tree(case: &Case) -> Value {
    // A `Case` is plain data (strings, numbers, arrays, structs): serializing it cannot fail.
    serde_json::to_value(case).unwrap_or(Value::Null)
}

/// Set `value` at the dotted `path` (e.g. `contact.friction`) in `tree`. Every section on the
/// way must exist; the last key may be new (optional fields are absent from the tree), the
/// schema check then decides whether it is a field.
pub fn set_path(tree: &mut Value, path: &str, value: &Value) -> Result<(), OverrideError> {
    let keys: Vec<&str> = path.split('.').collect();
    let Some((last, sections)) = keys.split_last().filter(|_| keys.iter().all(|k| !k.is_empty()))
    else {
        return Err(OverrideError::NotAPath { path: path.into() });
    };
    let mut node = tree;
    for (depth, key) in sections.iter().enumerate() {
        let here = keys[..depth].join(".");
        node = match node {
            Value::Object(map) => {
                let known = section_names(map);
                map.get_mut(*key).ok_or_else(|| OverrideError::UnknownSection {
                    key: key.to_string(),
                    parent: here,
                    known,
                })?
            }
            _ => return Err(OverrideError::NotASection { path: here }),
        };
    }
    match node {
        Value::Object(map) => {
            map.insert((*last).to_string(), value.clone());
            Ok(())
        }
        _ => Err(OverrideError::NotASection { path: sections.join(".") }),
    }
}

fn section_names(map: &serde_json::Map<String, Value>) -> Vec<String> {
    let mut names: Vec<String> = map.keys().cloned().collect();
    names.sort_unstable();
    names
}

/// The value at a dotted path, if there is one.
pub fn get_path<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(tree, |node, key| node.get(key))
}

/// Apply `overrides` to `base` and check the result against the case schema and its ranges.
pub fn apply_overrides(base: &Case, overrides: &[(String, Value)]) -> Result<Case, OverrideError> {
    let mut tree = case_tree(base);
    for (path, value) in overrides {
        set_path(&mut tree, path, value)?;
    }
    let case: Case = serde_json::from_value(tree)
        .map_err(|e| OverrideError::Schema { message: e.to_string() })?;
    case.validate()?;
    Ok(case)
}

/// Check one override against the schema (on the paper's default case): unknown paths, wrong
/// types, out-of-range values and missing mesh files (relative to `dir`) are found here,
/// before anything runs.
pub fn check_override(path: &str, value: &Value, dir: &Path) -> Result<(), OverrideError> {
    let mut case = apply_overrides(&Case::default(), &[(path.to_string(), value.clone())])?;
    case.resolve_paths(dir);
    check_input_files(&case)
}

/// A mesh that is not a preset must be an existing file, and so must a measured incident
/// pulse.
pub fn check_input_files(case: &Case) -> Result<(), OverrideError> {
    let mesh = &case.specimen.mesh;
    if !(is_mesh_preset(mesh) || Path::new(mesh).is_file()) {
        return Err(OverrideError::MissingMesh { mesh: mesh.clone() });
    }
    match &case.loading.incident_pulse {
        Some(pulse) if !Path::new(pulse).is_file() => {
            Err(OverrideError::MissingPulse { pulse: pulse.clone() })
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each bad override is told by its fields: the path, the missing section and what is
    /// there, the key out of range, the missing file.
    #[test]
    fn bad_overrides_carry_their_path_and_value() {
        let dir = Path::new(".");
        let friction = Value::from(0.1);
        match check_override("contat.friction", &friction, dir) {
            Err(OverrideError::UnknownSection { key, parent, known }) => {
                assert_eq!((key.as_str(), parent.as_str()), ("contat", ""));
                assert!(known.iter().any(|k| k == "contact"), "{known:?}");
            }
            other => panic!("expected an unknown section, got {other:?}"),
        }
        match check_override("name.first", &friction, dir) {
            Err(OverrideError::NotASection { path }) => assert_eq!(path, "name"),
            other => panic!("expected a value that is not a section, got {other:?}"),
        }
        match check_override("contact..friction", &friction, dir) {
            Err(OverrideError::NotAPath { path }) => assert_eq!(path, "contact..friction"),
            other => panic!("expected a path with an empty part, got {other:?}"),
        }
        match check_override("contact.friction", &Value::from(-0.2), dir) {
            Err(OverrideError::Invalid(CaseError::Invalid { key, value, .. })) => {
                assert_eq!((key.as_str(), value.as_str()), ("contact.friction", "-0.2"));
            }
            other => panic!("expected the friction's range error, got {other:?}"),
        }
        match check_override("specimen.mesh", &Value::from("no/such.msh"), dir) {
            Err(OverrideError::MissingMesh { mesh }) => assert!(mesh.ends_with("no/such.msh")),
            other => panic!("expected a missing mesh, got {other:?}"),
        }
    }
}
