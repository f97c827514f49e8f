//! The measured stress–strain curve to fit (compression positive, SI units).

use crate::limits;
use crate::material::{MaterialParams, RateLaw, RateMeasure, ThermalLaw, UniaxialLoading};
use crate::output::number::readable;
use crate::signal::Table;

use super::equilibrium::{
    equilibrium_start, EquilibriumStart, EQUILIBRIUM_COLUMN, EQUILIBRIUM_TOLERANCE,
};
use super::CalibrateError;

/// Which measures a curve is given in; the driver's matching pair is fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CurveKind {
    /// True (logarithmic) strain and true (Cauchy) stress.
    #[default]
    True,
    /// Engineering strain and engineering (nominal) stress.
    Engineering,
}

impl std::str::FromStr for CurveKind {
    type Err = CalibrateError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "true" => Ok(Self::True),
            "engineering" | "eng" => Ok(Self::Engineering),
            other => Err(CalibrateError::BadOption(format!(
                "curve kind `{other}`: use `true` or `engineering`"
            ))),
        }
    }
}

/// Column of a curve table with each row's strain rate, 1/s (groups the rows into curves).
pub const STRAIN_RATE_COLUMN: &str = "strain_rate_1_s";
/// Column of a curve table with each row's test temperature at the start of the test, K
/// (groups the rows into curves). Not `temperature_K`: that is the current temperature of a
/// `curve` output, which a curve file may carry along.
pub const TEMPERATURE_COLUMN: &str = "initial_temperature_K";
/// Text column of a test campaign's combined table (`analyze DIR_OR_GLOB`): the test each row
/// belongs to; every test is one curve.
pub const TEST_COLUMN: &str = "test";
/// Fewest points a test of a campaign table must leave for the fit (after the loading branch
/// and `--from-strain`): fewer cannot show a curve's shape, and most likely mean a test that
/// failed to record or a `--from-strain` beyond it.
pub const MIN_TEST_POINTS: usize = 3;

/// A stress–strain curve with strictly increasing strain, measured at a constant strain rate
/// and an initial temperature (each optional).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Which measures `strain` and `stress` are.
    pub kind: CurveKind,
    /// Strain (true or engineering per `kind`), compression positive, increasing.
    pub strain: Vec<f64>,
    /// Stress, Pa, compression positive.
    pub stress: Vec<f64>,
    /// The constant strain rate of the test in the measure `rate_measure`, 1/s (> 0);
    /// `None`: not given (only for a rate-independent law).
    pub strain_rate: Option<f64>,
    /// Which strain `strain_rate` refers to: true for given rates, engineering for the
    /// measured rate of an `analyze` time series (bars at a constant velocity difference).
    pub rate_measure: RateMeasure,
    /// The specimen's temperature at the start of the test, K (> 0); `None`: the base
    /// material's `initial_temperature`.
    pub temperature: Option<f64>,
    /// Where the fitted part of an `analyze` output starts by default (the specimen in
    /// equilibrium); `None` for a curve read from a given strain on.
    pub equilibrium: Option<EquilibriumStart>,
}

/// Where the fitted part of a curve starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitStart {
    /// From this strain on (`--from-strain`; 0: every point of the loading branch).
    Strain(f64),
    /// An `analyze` output (a time series with an `equilibrium_ratio` column) from where its
    /// specimen is in equilibrium ([`super::equilibrium`]); any other curve from its start.
    Equilibrium,
}

impl Curve {
    /// A curve from its columns; the strain must increase strictly and be below the
    /// material's limit (engineering strain < 1), and some stress must be positive. At most
    /// [`limits::MAX_CURVE_POINTS`] points.
    pub fn new(
        kind: CurveKind,
        strain: Vec<f64>,
        stress: Vec<f64>,
    ) -> Result<Self, CalibrateError> {
        if strain.len() != stress.len() {
            return Err(CalibrateError::BadCurve("strain and stress differ in length".into()));
        }
        if strain.len() > limits::MAX_CURVE_POINTS {
            return Err(CalibrateError::BadCurve(format!(
                "{} points exceed the limit of {} (docs/limits.md); thin the curve out",
                strain.len(),
                limits::MAX_CURVE_POINTS
            )));
        }
        let values = strain.iter().chain(&stress);
        if values.clone().any(|v| !v.is_finite()) {
            return Err(CalibrateError::BadCurve("a strain or stress is not finite".into()));
        }
        if let Some(row) = strain.windows(2).position(|w| w[1] <= w[0]) {
            let point = row + 2;
            return Err(CalibrateError::BadCurve(format!(
                "strain does not increase at point {point}"
            )));
        }
        if !stress.iter().any(|s| *s > 0.0) {
            return Err(CalibrateError::BadCurve(
                "no positive stress: the curve must be given compression positive".into(),
            ));
        }
        if kind == CurveKind::Engineering && strain.iter().any(|e| *e >= 1.0) {
            return Err(CalibrateError::BadCurve("engineering strain must stay below 1".into()));
        }
        Ok(Self {
            kind,
            strain,
            stress,
            strain_rate: None,
            rate_measure: RateMeasure::True,
            temperature: None,
            equilibrium: None,
        })
    }

    /// The same curve measured at the strain rate `strain_rate` (1/s, in
    /// [`limits::CURVE_STRAIN_RATE`]) and the initial temperature `temperature` (K, in
    /// [`limits::INITIAL_TEMPERATURE`]), where given.
    pub fn at(
        self,
        strain_rate: Option<f64>,
        temperature: Option<f64>,
    ) -> Result<Self, CalibrateError> {
        let conditions = [
            (strain_rate, "strain rate", &limits::CURVE_STRAIN_RATE),
            (temperature, "temperature", &limits::INITIAL_TEMPERATURE),
        ];
        for (value, what, range) in conditions {
            let Some(v) = value else { continue };
            let allowed = if !(v.is_finite() && v > 0.0) {
                "must be finite and > 0".to_string()
            } else if !range.contains(v) {
                range.allowed()
            } else {
                continue;
            };
            return Err(CalibrateError::BadCurve(format!(
                "{what} {} {}: {allowed}",
                limits::number(v),
                range.unit
            )));
        }
        Ok(Self { strain_rate, temperature, ..self })
    }

    /// How the uniaxial driver loads this curve for the base material `base`: its strain rate
    /// and its temperature (or the base's `initial_temperature`). Bad input if the base's
    /// rate law needs a rate the curve lacks, or if the curve starts at or above the base's
    /// melting temperature with thermal softening.
    pub fn loading(&self, base: &MaterialParams) -> Result<UniaxialLoading, CalibrateError> {
        let temperature = self.temperature.unwrap_or(base.initial_temperature);
        if base.rate_law != RateLaw::None && self.strain_rate.is_none() {
            return Err(CalibrateError::BadCurve(format!(
                "{} has no strain rate, which the base material's rate_law needs: give FILE@RATE or a `{STRAIN_RATE_COLUMN}` column",
                self.label()
            )));
        }
        if base.thermal_law == ThermalLaw::JohnsonCook && temperature >= base.melting_temperature {
            return Err(CalibrateError::BadCurve(format!(
                "{} starts at {temperature} K, at or above melting_temperature = {} K",
                self.label(),
                base.melting_temperature
            )));
        }
        Ok(UniaxialLoading {
            strain_rate: self.strain_rate,
            rate_measure: self.rate_measure,
            initial_temperature: temperature,
        })
    }

    /// `the curve at 1 000 1/s and 673.2 K` (as far as given), for messages.
    pub fn label(&self) -> String {
        match self.conditions() {
            Some(conditions) => format!("the curve at {conditions}"),
            None => "the curve".to_string(),
        }
    }

    /// `1 000 1/s and 673.2 K` (as far as given; 4 significant digits), for plots; `None`
    /// without either.
    pub fn conditions(&self) -> Option<String> {
        let rate = self.strain_rate.map(|r| readable(r, "1/s"));
        let temperature = self.temperature.map(|t| readable(t, "K"));
        match (rate, temperature) {
            (Some(r), Some(t)) => Some(format!("{r} and {t}")),
            (r, t) => r.or(t),
        }
    }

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

    /// Number of points.
    pub fn len(&self) -> usize {
        self.strain.len()
    }

    /// True if the curve has no points.
    pub fn is_empty(&self) -> bool {
        self.strain.is_empty()
    }

    /// The engineering strains at which the uniaxial driver is evaluated.
    pub fn strains_eng(&self) -> Vec<f64> {
        match self.kind {
            CurveKind::Engineering => self.strain.clone(),
            CurveKind::True => self.strain.iter().map(|e| 1.0 - (-e).exp()).collect(),
        }
    }
}

/// A test temperature below this looks like °C written as K, K: no SHPB or quasi-static test
/// runs colder than liquid nitrogen (77 K), and 20–30 "K" is a room temperature in °C.
pub const CELSIUS_AS_KELVIN_BELOW_K: f64 = 77.0;
/// How far below `material.reference_temperature` a test may start before a fit with
/// Johnson–Cook softening warns, K (the softening is 1 at and below T_ref: the law cannot make
/// a colder test stronger).
pub const COLD_TEST_MARGIN_K: f64 = 150.0;
/// Strain rates (temperatures) of the tests differ when the largest exceeds the smallest by
/// this factor (this many K).
const DISTINCT_RATES: f64 = 1.1;
const DISTINCT_TEMPERATURES_K: f64 = 10.0;

/// What a fit warns about in its tests: a name, the strain rate (1/s, where given) and the
/// initial temperature (K).
#[derive(Clone, Debug, PartialEq)]
pub struct TestConditions {
    /// The test, for the message.
    pub name: String,
    /// Its strain rate, 1/s.
    pub strain_rate: Option<f64>,
    /// Its initial temperature, K.
    pub temperature: f64,
}

impl Curve {
    /// This curve's conditions for [`fit_warnings`], its temperature defaulting to `base`'s
    /// `initial_temperature`.
    pub fn test_conditions(&self, name: &str, base: &MaterialParams) -> TestConditions {
        TestConditions {
            name: name.to_string(),
            strain_rate: self.strain_rate,
            temperature: self.temperature.unwrap_or(base.initial_temperature),
        }
    }
}

/// Warnings (not refusals) about tests a fit over the base law `base` takes but may misread:
/// tests at several strain rates without a rate law, or at several temperatures without a
/// thermal law (each fitted as the same test); a temperature that looks like °C written as K;
/// with thermal softening, a test more than [`COLD_TEST_MARGIN_K`] below the reference
/// temperature.
pub fn fit_warnings(tests: &[TestConditions], base: &MaterialParams) -> Vec<String> {
    let mut warnings = Vec::new();
    let spread = |values: &[f64]| {
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        (min, values.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let rates: Vec<f64> = tests.iter().filter_map(|t| t.strain_rate).collect();
    let (slow, fast) = spread(&rates);
    if base.plasticity && base.rate_law == RateLaw::None && fast > DISTINCT_RATES * slow {
        warnings.push(format!(
            "the tests span strain rates from {} to {}, but the base material has no rate law (material.rate_law = \"none\"): they are fitted as one rate-independent law; give --material with a rate_law to fit the rate effect",
            readable(slow, "1/s"),
            readable(fast, "1/s")
        ));
    }
    let temperatures: Vec<f64> = tests.iter().map(|t| t.temperature).collect();
    let (cold, hot) = spread(&temperatures);
    let thermal = base.thermal_law == ThermalLaw::JohnsonCook;
    if base.plasticity && !thermal && hot > cold + DISTINCT_TEMPERATURES_K {
        warnings.push(format!(
            "the tests start at temperatures from {} to {}, but the base material has no thermal law (material.thermal_law = \"none\"): they are fitted as one law",
            readable(cold, "K"),
            readable(hot, "K")
        ));
    }
    for t in tests {
        if t.temperature < CELSIUS_AS_KELVIN_BELOW_K {
            warnings.push(format!(
                "{} starts at {}, colder than liquid nitrogen: °C written as K? (add 273.15)",
                t.name,
                readable(t.temperature, "K")
            ));
        } else if thermal && t.temperature < base.reference_temperature - COLD_TEST_MARGIN_K {
            warnings.push(format!(
                "{} starts at {}, {} below material.reference_temperature = {}: Johnson–Cook softening is 1 at and below it, so the law cannot make this colder test stronger; a reference_temperature at or below the coldest test fits it",
                t.name,
                readable(t.temperature, "K"),
                readable(base.reference_temperature - t.temperature, "K"),
                readable(base.reference_temperature, "K")
            ));
        }
    }
    warnings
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
    fn fits_warn_about_cold_tests_with_thermal_softening_only() {
        let test = |name: &str, t: f64| TestConditions {
            name: name.into(),
            strain_rate: Some(1e3),
            temperature: t,
        };
        let mut base =
            MaterialParams { thermal_law: ThermalLaw::JohnsonCook, ..Default::default() };
        // T_ref = 673.15 K: 293 K is 380 K below it, 600 K within the 150 K margin.
        let warnings = fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].starts_with("cold starts at 293 K, 380.1 K below"), "{warnings:?}");
        base.reference_temperature = 293.0;
        assert!(fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base).is_empty());
        // Without a thermal law the two temperatures are one law: said once.
        base.thermal_law = ThermalLaw::None;
        let warnings = fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base);
        assert!(warnings.len() == 1 && warnings[0].contains("no thermal law"), "{warnings:?}");
    }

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
