//! Reading a case file: TOML or YAML into the schema, with errors located at the line of
//! their key, and relative paths resolved against the file's folder.

use super::check::is_mesh_preset;
use super::{Case, CaseError};
use crate::limits;
use std::path::Path;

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

/// `e` located in the case file `path` with contents `text`: the line of an invalid key.
fn in_file(e: CaseError, path: &Path, text: &str) -> CaseError {
    let line = match &e {
        CaseError::Invalid { key, .. } => key_line(text, key),
        // A rig check may name several keys (a gauge and its bar): the first in the file.
        CaseError::Rig { keys, .. } => keys.iter().find_map(|k| key_line(text, k)),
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
