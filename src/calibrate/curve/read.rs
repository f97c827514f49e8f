//! Reading a curve from a table: the accepted column forms, the loading branch of a time
//! series, the start of the fit (a strain or the specimen's equilibrium), a campaign table's
//! tests, and the unit mistakes refused with a hint.

use crate::limits;
use crate::material::RateMeasure;
use crate::signal::Table;

use super::{
    Curve, CurveKind, FitStart, MIN_TEST_POINTS, STRAIN_RATE_COLUMN, TEMPERATURE_COLUMN,
    TEST_COLUMN,
};
use crate::calibrate::equilibrium::{equilibrium_start, EQUILIBRIUM_COLUMN, EQUILIBRIUM_TOLERANCE};
use crate::calibrate::CalibrateError;

impl Curve {
    /// Read a curve from a table. Accepted forms:
    /// - `strain` with `stress_Pa` or `stress_MPa` (a plain curve in the measures of `kind`; the
    ///   strain must increase strictly — the error names the file line);
    /// - `strain_true`/`stress_true_Pa` and `strain_eng`/`stress_eng_Pa` (the output of `analyze`
    ///   or of the material driver); `kind` picks the pair. If the table also has `time_s`
    ///   (a time series from `analyze`), only its loading branch is used: rows up to the peak
    ///   stress whose strain exceeds every earlier strain.
    ///
    /// Rows with strain below `from_strain` are dropped. A time series with a
    /// [`STRAIN_RATE_COLUMN`] (the measured rate of `analyze`) is a test at the mean of that
    /// rate over the rows used; with a [`TEMPERATURE_COLUMN`] (one value on every row) it is a
    /// test from that temperature.
    ///
    /// Unit mistakes are refused with a hint: both `stress_Pa` and `stress_MPa` (or `strain`
    /// with `strain_true`/`strain_eng`), a strain beyond [`limits::MAX_CURVE_STRAIN`]
    /// (percent), a `stress_MPa` beyond [`limits::MAX_STRESS_MPA`] (Pa) and a stress peak in
    /// Pa below [`limits::MIN_PEAK_STRESS_PA`] (MPa).
    pub fn from_table(
        table: &Table,
        kind: CurveKind,
        from_strain: f64,
    ) -> Result<Self, CalibrateError> {
        Self::from_table_start(table, kind, FitStart::Strain(from_strain))
    }

    /// [`Curve::from_table`] from `start`: a given strain, or an `analyze` output's
    /// equilibrium (bad input if its specimen never is in equilibrium after the rise).
    pub fn from_table_start(
        table: &Table,
        kind: CurveKind,
        start: FitStart,
    ) -> Result<Self, CalibrateError> {
        let (strain_name, stress_name) = match kind {
            CurveKind::True => ("strain_true", "stress_true_Pa"),
            CurveKind::Engineering => ("strain_eng", "stress_eng_Pa"),
        };
        for pair in
            [["strain", strain_name], ["strain", other_strain(kind)], ["stress_Pa", "stress_MPa"]]
        {
            if pair.iter().all(|c| table.has(c)) {
                return Err(CalibrateError::BadCurve(format!(
                    "the file has both `{}` and `{}`; keep the one meant (which measure and unit?) and remove the other",
                    pair[0], pair[1]
                )));
            }
        }
        let (form, strain) = table.first_of(&["strain", strain_name])?;
        check_strain_magnitude(table, form, strain)?;
        let (stress_column, stress) = if form == "strain" {
            let (unit, stress) = table.first_of(&["stress_Pa", "stress_MPa"])?;
            if unit == "stress_MPa" {
                check_mpa(table, stress)?;
            }
            let factor = if unit == "stress_MPa" { 1e6 } else { 1.0 };
            (unit, stress.iter().map(|s| s * factor).collect::<Vec<_>>())
        } else {
            (stress_name, table.column(stress_name)?.to_vec())
        };
        let peak = stress.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
        if !stress.is_empty() && peak < limits::MIN_PEAK_STRESS_PA {
            return Err(CalibrateError::BadCurve(format!(
                "column `{stress_column}` peaks at {} Pa, below {} Pa where no specimen flows: MPa under a Pa header? (use a `stress_MPa` column, or multiply by 1e6)",
                limits::number(peak),
                limits::number(limits::MIN_PEAK_STRESS_PA)
            )));
        }
        let rows: Vec<usize> = if table.has("time_s") {
            loading_branch(strain, &stress)
        } else {
            if let Some(row) = strain.windows(2).position(|w| w[1] <= w[0]) {
                return Err(CalibrateError::NotIncreasing { line: table.line_of(row + 1) });
            }
            (0..strain.len()).collect()
        };
        let ratio = table.values(EQUILIBRIUM_COLUMN).filter(|_| table.has("time_s"));
        let (rows, equilibrium) = match (start, ratio) {
            (FitStart::Strain(from), _) => (from_strain(strain, rows, from)?, None),
            (FitStart::Equilibrium, None) => (rows, None),
            (FitStart::Equilibrium, Some(ratio)) => {
                let (k, at) = equilibrium_start((strain, &stress, ratio), &rows).ok_or_else(|| {
                    CalibrateError::BadCurve(format!(
                        "its `{EQUILIBRIUM_COLUMN}` never stays within ±{} % after the first stress peak of the rise: the specimen is not in equilibrium, so the 1-wave curve is not valid; give --from-strain to fit it anyway",
                        EQUILIBRIUM_TOLERANCE * 100.0
                    ))
                })?;
                (rows[k..].to_vec(), Some(at))
            }
        };
        let curve = Self::new(
            kind,
            rows.iter().map(|&i| strain[i]).collect(),
            rows.iter().map(|&i| stress[i]).collect(),
        )?;
        let curve = Self { equilibrium, ..curve };
        let temperature = series_temperature(table)?;
        match measured_rate(table, &rows)? {
            Some(rate) => {
                Self { rate_measure: RateMeasure::Engineering, ..curve }.at(Some(rate), temperature)
            }
            None => curve.at(None, temperature),
        }
    }

    /// The curves of a table: with a text [`TEST_COLUMN`] (a campaign's combined table from
    /// `analyze`), one per test, see [`Curve::tests_from_table`]; else one per distinct pair
    /// of the [`STRAIN_RATE_COLUMN`] and [`TEMPERATURE_COLUMN`] values (each column optional;
    /// rows of one curve need not be adjacent, curves come in the order of their first row),
    /// each read as [`Curve::from_table`] reads a whole table. Without either column, the
    /// table is one curve without rate and temperature.
    pub fn curves_from_table(
        table: &Table,
        kind: CurveKind,
        start: FitStart,
    ) -> Result<Vec<Self>, CalibrateError> {
        if let Some(tests) = table.text(TEST_COLUMN) {
            return Self::tests_from_table(table, tests, kind, start);
        }
        Self::conditions_from_table(table, kind, start)
    }

    /// The curves of a campaign table whose text [`TEST_COLUMN`] is `tests`: one per distinct
    /// test (rows need not be adjacent; tests come in the order of their first row), each read
    /// from its rows as a table of its own: an `analyze` time series is the test at the mean of
    /// its measured `strain_rate_1_s` over the fitted rows (as [`Curve::from_table`]). Bad
    /// input, naming the test and its first line: an empty test name, a test whose rows hold
    /// more than one curve (several rates or temperatures), one with fewer than
    /// [`MIN_TEST_POINTS`] fitted points, or any error of its rows.
    pub fn tests_from_table(
        table: &Table,
        tests: &[String],
        kind: CurveKind,
        start: FitStart,
    ) -> Result<Vec<Self>, CalibrateError> {
        let mut groups: Vec<(&str, Vec<usize>)> = Vec::new();
        for (row, test) in tests.iter().enumerate() {
            if test.is_empty() {
                return Err(CalibrateError::BadCurve(format!(
                    "line {}: empty `{TEST_COLUMN}` cell (every row of a campaign table names its test)",
                    table.line_of(row)
                )));
            }
            match groups.iter_mut().find(|(t, _)| *t == test) {
                Some((_, rows)) => rows.push(row),
                None => groups.push((test, vec![row])),
            }
        }
        groups
            .into_iter()
            .map(|(test, rows)| Self::test_curve(table, test, &rows, kind, start))
            .collect()
    }

    /// The one curve of the test `test` on the rows `rows` of a campaign table.
    fn test_curve(
        table: &Table,
        test: &str,
        rows: &[usize],
        kind: CurveKind,
        start: FitStart,
    ) -> Result<Self, CalibrateError> {
        let line = table.line_of(rows[0]);
        let named = |e: CalibrateError| {
            let reason = match e {
                CalibrateError::BadCurve(reason) => reason,
                other => other.to_string(),
            };
            CalibrateError::BadCurve(format!("test `{test}` (first line {line}): {reason}"))
        };
        let sub = table.select(rows);
        let mut curves = Self::conditions_from_table(&sub, kind, start).map_err(named)?;
        if curves.len() != 1 {
            return Err(named(CalibrateError::BadCurve(format!(
                "its rows hold {} curves (several `{STRAIN_RATE_COLUMN}` or `{TEMPERATURE_COLUMN}` values); one test is one curve",
                curves.len()
            ))));
        }
        let curve = curves.remove(0);
        if curve.len() < MIN_TEST_POINTS {
            return Err(named(CalibrateError::BadCurve(format!(
                "{} points on its loading branch {}, a curve needs at least {MIN_TEST_POINTS}",
                curve.len(),
                match start {
                    FitStart::Strain(from) => format!("at strain >= {from}"),
                    FitStart::Equilibrium => "from its equilibrium on".to_string(),
                }
            ))));
        }
        Ok(curve)
    }

    /// [`Curve::curves_from_table`] for a table without a test column.
    fn conditions_from_table(
        table: &Table,
        kind: CurveKind,
        start: FitStart,
    ) -> Result<Vec<Self>, CalibrateError> {
        let column = |name: &str| -> Result<Option<&[f64]>, CalibrateError> {
            let Some(values) = table.has(name).then(|| table.column(name)).transpose()? else {
                return Ok(None);
            };
            match values.iter().position(|v| *v <= 0.0) {
                Some(row) => Err(CalibrateError::BadCurve(format!(
                    "line {}: `{name}` = {} must be > 0",
                    table.line_of(row),
                    values[row]
                ))),
                None => Ok(Some(values)),
            }
        };
        if table.has("time_s") {
            // A measured record: its rate column varies along the test (see `from_table`).
            return Ok(vec![Self::from_table_start(table, kind, start)?]);
        }
        let (rates, temperatures) = (column(STRAIN_RATE_COLUMN)?, column(TEMPERATURE_COLUMN)?);
        let condition =
            |row: usize| (rates.map(|r| r[row].to_bits()), temperatures.map(|t| t[row].to_bits()));
        let mut groups: Vec<(Condition, Vec<usize>)> = Vec::new();
        for row in 0..table.len() {
            let key = condition(row);
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, rows)) => rows.push(row),
                None => groups.push((key, vec![row])),
            }
        }
        if groups.is_empty() {
            return Ok(vec![Self::from_table_start(table, kind, start)?]);
        }
        groups
            .into_iter()
            .map(|((rate, temperature), rows)| {
                let curve = Self::from_table_start(&table.select(&rows), kind, start)?;
                curve.at(rate.map(f64::from_bits), temperature.map(f64::from_bits))
            })
            .collect()
    }

    /// The curve the 1-wave analysis assumes a force history gives: the specimen homogeneous,
    /// frictionless and in equilibrium, its volume constant. From `table` with
    /// `displacement_m` (of s_i towards s_t, m) and `force` (a force column, N, e.g. `f_t_N` as
    /// the 1-wave analysis takes the transmitted force), initial section `area0` (m²) and height
    /// `height0` (m): engineering strain `e = d / l0` and stress `f / A0`; true strain
    /// `−ln(1 − e)` and stress `f (1 − e) / A0`. Only the loading branch (rows up to the peak
    /// force that set a new maximum strain) and strains from `from_strain` on are kept.
    pub fn from_forces(
        table: &Table,
        force: &str,
        kind: CurveKind,
        (area0, height0): (f64, f64),
        from_strain: f64,
    ) -> Result<Self, CalibrateError> {
        if !(area0 > 0.0 && height0 > 0.0) {
            return Err(CalibrateError::BadCurve(
                "the specimen's section and height must be > 0".into(),
            ));
        }
        let displacement = table.column("displacement_m")?;
        let f = table.column(force)?;
        let eng: Vec<f64> = displacement.iter().map(|d| d / height0).collect();
        let (strain, stress): (Vec<f64>, Vec<f64>) = match kind {
            CurveKind::Engineering => (eng.clone(), f.iter().map(|f| f / area0).collect()),
            CurveKind::True => (
                eng.iter().map(|e| -(-e).ln_1p()).collect(),
                f.iter().zip(&eng).map(|(f, e)| f * (1.0 - e) / area0).collect(),
            ),
        };
        let rows: Vec<usize> = loading_branch(&strain, f)
            .into_iter()
            .filter(|&i| eng[i] > 0.0 && eng[i] < 1.0 && strain[i] >= from_strain)
            .collect();
        Self::new(
            kind,
            rows.iter().map(|&i| strain[i]).collect(),
            rows.iter().map(|&i| stress[i]).collect(),
        )
    }
}

/// The bits of a table row's (strain rate, temperature), each optional: the key of its curve.
type Condition = (Option<u64>, Option<u64>);

/// The `rows` at strain >= `from`: bad input for a start that is not a finite strain in
/// [0, [`limits::MAX_CURVE_STRAIN`]) or that leaves no row.
fn from_strain(strain: &[f64], rows: Vec<usize>, from: f64) -> Result<Vec<usize>, CalibrateError> {
    let limit = limits::MAX_CURVE_STRAIN;
    if !(from.is_finite() && (0.0..limit).contains(&from)) {
        return Err(CalibrateError::BadCurve(format!(
            "from-strain {}: must be >= 0 and < {limit} (a strain, not percent)",
            limits::number(from)
        )));
    }
    let last = rows.iter().map(|&i| strain[i]).fold(f64::NEG_INFINITY, f64::max);
    let kept: Vec<usize> = rows.into_iter().filter(|&i| strain[i] >= from).collect();
    if kept.is_empty() && last.is_finite() {
        return Err(CalibrateError::BadCurve(format!(
            "no point at strain >= from-strain {}: the curve ends at strain {}",
            limits::number(from),
            limits::number(last)
        )));
    }
    Ok(kept)
}

/// The mean measured strain rate (1/s) over `rows` of a time series with a
/// [`STRAIN_RATE_COLUMN`] (`analyze` output); `None` for other tables.
fn measured_rate(table: &Table, rows: &[usize]) -> Result<Option<f64>, CalibrateError> {
    if !(table.has("time_s") && table.has(STRAIN_RATE_COLUMN)) || rows.is_empty() {
        return Ok(None);
    }
    let rate = table.column(STRAIN_RATE_COLUMN)?;
    let mean = rows.iter().map(|&i| rate[i]).sum::<f64>() / rows.len() as f64;
    if !(mean.is_finite() && mean > 0.0) {
        return Err(CalibrateError::BadCurve(format!(
            "the mean `{STRAIN_RATE_COLUMN}` of the fitted rows is {mean} 1/s: a compression test has a rate > 0"
        )));
    }
    Ok(Some(mean))
}

/// The initial temperature (K) of a time series with a [`TEMPERATURE_COLUMN`] (one test: the
/// same value on every row); `None` for other tables.
fn series_temperature(table: &Table) -> Result<Option<f64>, CalibrateError> {
    if !(table.has("time_s") && table.has(TEMPERATURE_COLUMN)) {
        return Ok(None);
    }
    let values = table.column(TEMPERATURE_COLUMN)?;
    let Some(&first) = values.first() else { return Ok(None) };
    match values.iter().position(|t| *t != first) {
        Some(row) => Err(CalibrateError::BadCurve(format!(
            "line {}: `{TEMPERATURE_COLUMN}` = {} differs from {first} K on line {}: one test starts from one temperature",
            table.line_of(row),
            values[row],
            table.line_of(0)
        ))),
        None => Ok(Some(first)),
    }
}

/// The strain column of the other measure than `kind`'s (`strain_eng` for true curves).
fn other_strain(kind: CurveKind) -> &'static str {
    match kind {
        CurveKind::True => "strain_eng",
        CurveKind::Engineering => "strain_true",
    }
}

/// Refuse a strain beyond [`limits::MAX_CURVE_STRAIN`] in magnitude (percent, most likely).
fn check_strain_magnitude(
    table: &Table,
    column: &str,
    strain: &[f64],
) -> Result<(), CalibrateError> {
    let limit = limits::MAX_CURVE_STRAIN;
    match strain.iter().position(|e| e.abs() > limit) {
        Some(row) => Err(CalibrateError::BadCurve(format!(
            "line {}: `{column}` = {} exceeds {limit} in magnitude (a true strain of 2 is 86 % compression): percent? divide the column by 100",
            table.line_of(row),
            limits::number(strain[row])
        ))),
        None => Ok(()),
    }
}

/// Refuse a `stress_MPa` value beyond [`limits::MAX_STRESS_MPA`] (Pa, most likely).
fn check_mpa(table: &Table, stress: &[f64]) -> Result<(), CalibrateError> {
    let limit = limits::MAX_STRESS_MPA;
    match stress.iter().position(|s| s.abs() > limit) {
        Some(row) => Err(CalibrateError::BadCurve(format!(
            "line {}: `stress_MPa` = {} exceeds {} MPa (100 GPa): Pa under an MPa header? (use a `stress_Pa` column, or divide by 1e6)",
            table.line_of(row),
            limits::number(stress[row]),
            limits::number(limit)
        ))),
        None => Ok(()),
    }
}

/// Rows of a time series up to the last time `load` (a stress or a force) reaches its peak that
/// set a new maximum strain.
fn loading_branch(strain: &[f64], load: &[f64]) -> Vec<usize> {
    if load.is_empty() {
        return Vec::new();
    }
    let peak = (0..load.len()).fold(0, |best, i| if load[i] >= load[best] { i } else { best });
    let mut reached = f64::NEG_INFINITY;
    (0..=peak.min(strain.len().saturating_sub(1)))
        .filter(|&i| {
            let new = strain[i] > reached;
            reached = reached.max(strain[i]);
            new
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_force_history_becomes_the_homogeneous_curve() {
        // 10 % compression of a 4 mm specimen with section 1e-5 m² under a constant 5 kN:
        // engineering 0.1 and 500 MPa; true −ln(0.9) and 500 MPa · 0.9 (volume constancy).
        let table =
            Table::parse("time_s,displacement_m,f_t_N\n0,0,0\n1e-6,2e-4,5e3\n2e-6,4e-4,5e3\n")
                .unwrap();
        let geometry = (1e-5, 4e-3);
        let eng = Curve::from_forces(&table, "f_t_N", CurveKind::Engineering, geometry, 0.0);
        let eng = eng.unwrap();
        assert_eq!(eng.strain.len(), 2);
        assert!((eng.strain[1] - 0.1).abs() < 1e-15 && (eng.stress[1] - 5e8).abs() < 1e-6);
        let tru = Curve::from_forces(&table, "f_t_N", CurveKind::True, geometry, 0.0).unwrap();
        assert!((tru.strain[1] + 0.9_f64.ln()).abs() < 1e-15);
        assert!((tru.stress[1] - 4.5e8).abs() < 1e-6);
        let e = Curve::from_forces(&table, "f_x_N", CurveKind::True, geometry, 0.0).unwrap_err();
        assert!(e.to_string().contains("missing column `f_x_N`"), "{e}");
    }
}
