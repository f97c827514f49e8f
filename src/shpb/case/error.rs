//! The error of a bad case file or value.

use std::path::PathBuf;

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
    /// Values of the rig tables (`[bars]`, `[gauges]`, `[striker]`, `[filter]`, `[pulse]`)
    /// that break a rule between them, as the setup check words it.
    #[error("{message}")]
    Rig {
        /// The dotted keys the rule names, the refused one first, e.g. `gauges.incident_distance`
        /// and `bars.incident_length`.
        keys: Vec<String>,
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
