//! Reading the inputs of a fit: the `FILE[@RATE[@T]]` curve arguments and the tables they
//! name, shared by the curve fit (`calibrate`) and the model fit (`calibrate_model`).

use std::path::{Path, PathBuf};

use shpb_study::calibrate::{
    Curve, CurveKind, FitStart, STRAIN_RATE_COLUMN, TEMPERATURE_COLUMN, TEST_COLUMN,
};
use shpb_study::material::RateMeasure;
use shpb_study::signal::{Delimiter, Table};

use super::{bad, read, CliResult};

/// What the model fit shares with the curve fit's arguments.
pub struct Common<'a> {
    /// The TARGET file.
    pub target: &'a Path,
    /// `--fit`.
    pub fit: &'a str,
    /// `--material`.
    pub material: Option<&'a Path>,
    /// `-o`.
    pub output: &'a Path,
    /// How to read a curve (`--curve`, `--from-strain`), for `--start-from`.
    pub curve: CurveArgs,
}

/// How to read a curve file.
#[derive(Clone, Copy, Debug)]
pub struct CurveArgs {
    /// `--curve`.
    pub kind: CurveKind,
    /// `--from-strain`.
    pub from_strain: f64,
}

/// The table in the file at `path` (a `test` column, as a campaign's combined table has it, is
/// read as text): bad input naming the file (and line) if it is malformed.
pub fn read_table(path: &Path) -> CliResult<Table> {
    Table::parse_labelled(&read(path)?, Delimiter::Comma, &[TEST_COLUMN])
        .map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// The curve in `table`, read from `path`: bad input naming the file (and line) if it is not one.
pub fn curve_of(table: &Table, path: &Path, how: CurveArgs) -> CliResult<Curve> {
    Curve::from_table(table, how.kind, how.from_strain)
        .map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// Fewest points of one curve (its hardening start estimate fits a line through them).
const MIN_CURVE_POINTS: usize = 2;

/// The curves of one `FILE[@RATE[@T]]` argument. A rate (temperature) given after `@`
/// applies to every row and excludes a `strain_rate_1_s` (`initial_temperature_K`) column,
/// except the measured rate of an `analyze` time series, which it overrides.
pub fn read_curves(spec: &str, kind: CurveKind, start: FitStart) -> CliResult<Vec<Curve>> {
    let (path, rate, temperature) = parse_spec(spec)?;
    let name = path.display();
    let table = read_table(&path)?;
    if rate.is_some() && table.text(TEST_COLUMN).is_some() {
        return Err(bad(format!(
            "{spec}: a campaign table (a `{TEST_COLUMN}` column) fits each test at its own measured rate; a rate after `@` would give them all one: drop it, or pass each record's stress_strain.csv with its own @RATE"
        )));
    }
    for (given, column) in [(rate, STRAIN_RATE_COLUMN), (temperature, TEMPERATURE_COLUMN)] {
        // (The measured rate of an `analyze` time series may be overridden by a nominal one.)
        let measured = column == STRAIN_RATE_COLUMN && table.has("time_s");
        if given.is_some() && table.has(column) && !measured {
            return Err(bad(format!(
                "{spec}: the file has a `{column}` column and the argument gives one after `@`; keep one"
            )));
        }
    }
    let curves =
        Curve::curves_from_table(&table, kind, start).map_err(|e| bad(format!("{name}: {e}")))?;
    if let Some(c) = curves.iter().find(|c| c.len() < MIN_CURVE_POINTS) {
        let (label, n) = (c.label(), c.len());
        return Err(bad(format!(
            "{spec}: {label} has {n} point(s) from --from-strain on; a curve needs at least {MIN_CURVE_POINTS}"
        )));
    }
    curves
        .into_iter()
        .map(|c| {
            // A rate after `@` is a constant true strain rate.
            let c = if rate.is_some() { Curve { rate_measure: RateMeasure::True, ..c } } else { c };
            let (r, t) = (rate.or(c.strain_rate), temperature.or(c.temperature));
            c.at(r, t).map_err(|e| bad(format!("{spec}: {e}")))
        })
        .collect()
}

/// `FILE`, `FILE@RATE` or `FILE@RATE@T` (a file whose own name contains `@` is taken whole
/// when it exists).
fn parse_spec(spec: &str) -> CliResult<(PathBuf, Option<f64>, Option<f64>)> {
    if Path::new(spec).exists() || !spec.contains('@') {
        return Ok((PathBuf::from(spec), None, None));
    }
    let mut parts = spec.split('@');
    let path = PathBuf::from(parts.next().unwrap_or_default());
    let number = |text: Option<&str>, what: &str| -> CliResult<Option<f64>> {
        text.map(|t| {
            t.parse::<f64>().map_err(|_| {
                bad(format!(
                    "{spec}: `{t}` after `@` is not a number ({what}); use FILE@RATE_1_s[@T_K]"
                ))
            })
        })
        .transpose()
    };
    let rate = number(parts.next(), "the strain rate in 1/s")?;
    let temperature = number(parts.next(), "the temperature in K")?;
    if parts.next().is_some() {
        return Err(bad(format!("{spec}: too many `@`; use FILE@RATE_1_s[@T_K]")));
    }
    Ok((path, rate, temperature))
}
