//! Material cards of finite-element codes from the tool's law: CalculiX and Abaqus
//! (`*MATERIAL` with `*ELASTIC`, `*DENSITY`, `*PLASTIC` and the rate and heat cards) and
//! LS-DYNA (`*MAT_PIECEWISE_LINEAR_PLASTICITY` with its curves and tables, or
//! `*MAT_JOHNSON_COOK`), in one of the unit systems of [`UnitSystem`].
//!
//! A law the format holds in closed form is written so (Abaqus: `*RATE DEPENDENT`,
//! `HARDENING=JOHNSON COOK`; LS-DYNA: Cowper–Symonds' C and P, `*MAT_JOHNSON_COOK`); the
//! rest is tabulated ([`hardening_table`]: linear interpolation within 0.2 % of `y(α)`) and
//! the card's header says so; a combination the format cannot hold is an [`ExportError::Unsupported`]
//! naming the format and the card. Every card's header names the law, the units, the stress
//! measure of its table and the range the law was fitted over ([`FittedRange`]).
//!
//! Text only: no files (the CLI writes the card).

mod abaqus;
mod lsdyna;
mod range;
mod table;
mod units;

pub use range::{FittedRange, RANGE_COMMENT};
pub use table::{hardening_table, TABLE_TOLERANCE};
pub use units::{UnitSystem, UNIT_NAMES};

use crate::limits::{self, Range};
use crate::material::{
    ElasticLaw, Hardening, MaterialParams, ParamError, PrincipalLaw, RateFactor, ThermalSoftening,
};

/// The LS-DYNA material id of an exported deck.
pub const LS_DYNA_MATERIAL_ID: usize = 1;
/// The LS-DYNA curve id of the hardening curve (`LCSS` of a rate-independent or
/// Cowper–Symonds law).
pub const LS_DYNA_CURVE_ID: usize = 100;
/// The LS-DYNA table id of a tabulated rate law; its curves are numbered from this plus one.
pub const LS_DYNA_TABLE_ID: usize = 200;
/// The largest plastic strain of the table when neither `--max-plastic-strain` nor the
/// fitted range gives one.
pub const DEFAULT_MAX_PLASTIC_STRAIN: f64 = 1.0;

/// The finite-element code a card is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// CalculiX (`ccx`): Abaqus syntax without the rate-dependent and heat-fraction cards.
    Calculix,
    /// Abaqus/Standard and Explicit.
    Abaqus,
    /// LS-DYNA keyword deck.
    LsDyna,
}

/// The names `--format` accepts, in the order of [`Format::ALL`].
pub const FORMAT_NAMES: [&str; 3] = ["calculix", "abaqus", "ls-dyna"];

impl Format {
    /// Every format, in the order of [`FORMAT_NAMES`].
    pub const ALL: [Format; 3] = [Format::Calculix, Format::Abaqus, Format::LsDyna];

    /// The name `--format` takes.
    pub fn name(self) -> &'static str {
        match self {
            Format::Calculix => FORMAT_NAMES[0],
            Format::Abaqus => FORMAT_NAMES[1],
            Format::LsDyna => FORMAT_NAMES[2],
        }
    }

    /// The comment marker of the format's lines.
    fn comment(self) -> &'static str {
        match self {
            Format::Calculix | Format::Abaqus => "**",
            Format::LsDyna => "$",
        }
    }
}

impl std::str::FromStr for Format {
    type Err = ExportError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| ExportError::Option {
            flag: "--format",
            value: s.to_string(),
            allowed: format!("one of {}", FORMAT_NAMES.join(", ")),
        })
    }
}

/// Why no card was written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A requested value outside what the export allows.
    #[error("{flag} {}: {allowed}", crate::limits::shorten(.value))]
    Option {
        /// The flag, e.g. `--rates`.
        flag: &'static str,
        /// The value as given.
        value: String,
        /// What is allowed, with unit.
        allowed: String,
    },
    /// The law, or the combination asked for, cannot be expressed in the format.
    #[error("{format}: {part}: {why}")]
    Unsupported {
        /// The format's name.
        format: &'static str,
        /// The card that cannot hold it.
        part: &'static str,
        /// What cannot be expressed, and what to do.
        why: String,
    },
    /// The material's parameters are out of range.
    #[error(transparent)]
    Material(#[from] ParamError),
}

/// What to export.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// The code.
    pub format: Format,
    /// The unit system of the card.
    pub units: UnitSystem,
    /// The largest equivalent plastic strain of the table; `None`: the fitted range's, else
    /// [`DEFAULT_MAX_PLASTIC_STRAIN`].
    pub max_plastic_strain: Option<f64>,
    /// Equivalent plastic strain rates (1/s) to tabulate a rate law at; `None`: the fitted
    /// range's.
    pub rates: Option<Vec<f64>>,
    /// Temperatures (K) to tabulate a thermal law at; `None`: the fitted range's.
    pub temperatures: Option<Vec<f64>>,
    /// The material's name in the card (letters, digits, `_`, `-`).
    pub name: String,
    /// Where the law comes from, for the header (e.g. the file name).
    pub source: String,
}

/// An exported card.
#[derive(Clone, Debug, PartialEq)]
pub struct Card {
    /// The card's text, header comment first.
    pub text: String,
    /// Requests outside the fitted range (also in the header).
    pub warnings: Vec<String>,
}

/// The resolved export: the law, the table and what the header says.
struct Export<'a> {
    params: &'a MaterialParams,
    law: PrincipalLaw<f64>,
    hardening: Hardening<f64>,
    units: UnitSystem,
    name: String,
    max_strain: f64,
    /// Rates to tabulate at, 1/s, ascending (empty for a rate-independent law).
    rates: Vec<f64>,
    /// Temperatures to tabulate at, K, ascending (empty without thermal softening).
    temperatures: Vec<f64>,
    /// `(α, y(α))`, Pa.
    table: Vec<[f64; 2]>,
}

/// The card body of one format and the header lines it adds (what is exact, what tabulated).
struct Body {
    text: String,
    notes: Vec<String>,
}

impl Export<'_> {
    /// The rate factor at `rate` (1/s), 1 without a rate law.
    fn rate_factor(&self, rate: Option<f64>) -> f64 {
        match (&self.law.rate, rate) {
            (Some(factor), Some(rate)) => factor.value_and_slope(rate).0,
            _ => 1.0,
        }
    }

    /// The thermal factor at `temperature` (K), 1 without thermal softening.
    fn thermal_factor(&self, temperature: Option<f64>) -> f64 {
        match (&self.law.thermal, temperature) {
            (Some(soft), Some(t)) => soft.value_and_slope(t).0,
            _ => 1.0,
        }
    }

    /// True when heating is on: thermal softening and a share of the plastic work heating.
    fn heating(&self) -> bool {
        self.law.thermal.is_some() && self.params.taylor_quinney > 0.0
    }

    /// The table's note: measure, unit, points, range, tolerance.
    fn table_note(&self, what: &str) -> String {
        format!(
            "{what}: true (Cauchy) flow stress in {} against equivalent plastic strain, {} points from 0 to {}; \
             linear interpolation between them stays within {} % of the law",
            self.units.stress_unit(),
            self.table.len(),
            self.max_strain,
            TABLE_TOLERANCE * 100.0
        )
    }
}

/// Export `params` (fitted over `range`, if known) as `request` asks.
pub fn export(
    params: &MaterialParams,
    range: Option<&FittedRange>,
    request: &Request,
) -> Result<Card, ExportError> {
    let law = params.principal_law()?;
    let format = request.format;
    let hardening = law.hardening.ok_or_else(|| ExportError::Unsupported {
        format: format.name(),
        part: "plasticity",
        why: "the material has plasticity = false: there is no hardening law to export (a purely elastic material needs no export)".into(),
    })?;
    let max_strain = request
        .max_plastic_strain
        .or(range.and_then(|r| r.plastic_strain))
        .unwrap_or(DEFAULT_MAX_PLASTIC_STRAIN);
    check_value("--max-plastic-strain", max_strain, &limits::EXPORT_MAX_PLASTIC_STRAIN)?;
    let rates = requested(
        "--rates",
        law.rate.is_some(),
        "the law is rate-independent (rate_law = \"none\")",
        request.rates.as_deref(),
        range.map(|r| r.strain_rates.as_slice()),
        &limits::EXPORT_STRAIN_RATE,
    )?;
    let temperatures = requested(
        "--temperatures",
        law.thermal.is_some(),
        "the law has no thermal softening (thermal_law = \"none\")",
        request.temperatures.as_deref(),
        range.map(|r| r.temperatures.as_slice()),
        &limits::EXPORT_TEMPERATURE,
    )?;
    if let Some(t) = temperatures.iter().find(|&&t| t >= params.melting_temperature) {
        return Err(ExportError::Option {
            flag: "--temperatures",
            value: format!("{t}"),
            allowed: format!(
                "must be below melting_temperature = {} K (the flow stress is 0 there)",
                params.melting_temperature
            ),
        });
    }
    let x = Export {
        params,
        law,
        hardening,
        units: request.units,
        name: card_name(&request.name),
        max_strain,
        table: hardening_table(&hardening, max_strain),
        rates,
        temperatures,
    };
    let warnings = range.map_or_else(Vec::new, |r| outside(&x, r));
    let body = match format {
        Format::Calculix | Format::Abaqus => abaqus::card(&x, format == Format::Abaqus)?,
        Format::LsDyna => lsdyna::deck(&x)?,
    };
    let mut text = String::new();
    if format == Format::LsDyna {
        text.push_str("*KEYWORD\n");
    }
    text += &header(&x, request, range, &body.notes, &warnings);
    text += &body.text;
    if format == Format::LsDyna {
        text.push_str("*END\n");
    }
    Ok(Card { text, warnings })
}

/// A name of letters, digits, `_` and `-` (others become `_`), at most 80 characters, not
/// empty.
fn card_name(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
        .take(80)
        .collect();
    if clean.is_empty() {
        "SHPB_STUDY".into()
    } else {
        clean.to_uppercase()
    }
}

/// `value` inside `range`, or an error naming `flag`, the value and the range.
fn check_value(flag: &'static str, value: f64, range: &Range) -> Result<(), ExportError> {
    if range.contains(value) {
        return Ok(());
    }
    Err(ExportError::Option { flag, value: format!("{value}"), allowed: range.allowed() })
}

/// The values of a list flag: refused where the law has no use for them (`needed` false,
/// with `why`), else the request or the fitted range's, each checked against `range`,
/// ascending and distinct.
fn requested(
    flag: &'static str,
    needed: bool,
    why: &str,
    given: Option<&[f64]>,
    fitted: Option<&[f64]>,
    range: &Range,
) -> Result<Vec<f64>, ExportError> {
    if !needed {
        return match given {
            Some(values) => Err(ExportError::Option {
                flag,
                value: joined(values),
                allowed: format!("{why}: drop {flag}"),
            }),
            None => Ok(Vec::new()),
        };
    }
    let mut values = given.or(fitted).unwrap_or(&[]).to_vec();
    for &v in &values {
        check_value(flag, v, range)?;
    }
    values.sort_by(f64::total_cmp);
    values.dedup();
    if values.len() > limits::MAX_EXPORT_VALUES {
        return Err(ExportError::Option {
            flag,
            value: joined(&values),
            allowed: format!(
                "{} distinct values exceed the limit of {} (docs/limits.md)",
                values.len(),
                limits::MAX_EXPORT_VALUES
            ),
        });
    }
    Ok(values)
}

/// Values as a flag takes them, comma separated.
fn joined(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(",")
}

/// Warnings for requests outside the fitted range.
fn outside(x: &Export, range: &FittedRange) -> Vec<String> {
    let mut warnings = Vec::new();
    if let Some(fitted) = range.plastic_strain.filter(|&a| x.max_strain > a * (1.0 + 1e-9)) {
        warnings.push(format!(
            "--max-plastic-strain {} is beyond the fitted range (plastic strain 0 to {fitted:.4}): the table extrapolates the law",
            x.max_strain
        ));
    }
    for (flag, unit, values, fitted) in [
        ("--rates", "1/s", &x.rates, &range.strain_rates),
        ("--temperatures", "K", &x.temperatures, &range.temperatures),
    ] {
        let (Some(lo), Some(hi)) = (fitted.first(), fitted.last()) else { continue };
        for v in values.iter().filter(|&&v| v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9)) {
            warnings.push(format!(
                "{flag} {v} {unit} is outside the fitted range ({lo} to {hi} {unit}): the card extrapolates the law"
            ));
        }
    }
    warnings
}

/// The law in words with its parameters (SI).
fn describe_law(x: &Export) -> Vec<String> {
    let mut lines = vec![match x.hardening {
        Hardening::Eq10 { y0, y_inf, h, eta } => format!(
            "hardening: Eq. 10 of Maassen et al. 2021, y(a) = y_inf + (y0 - y_inf) exp(-eta a) + h a, \
             y0 = {y0:e} Pa, y_inf = {y_inf:e} Pa, h = {h:e} Pa, eta = {eta}"
        ),
        Hardening::JohnsonCook { a, b, n } => {
            format!("hardening: Johnson-Cook y(a) = A + B a^n, A = {a:e} Pa, B = {b:e} Pa, n = {n}")
        }
    }];
    lines.push(match x.law.rate {
        None => "strain rate: none (rate-independent)".into(),
        Some(RateFactor::JohnsonCook { c, reference_rate }) => format!(
            "strain rate: Johnson-Cook factor 1 + C ln(r/r0) for r > r0, else 1, C = {c}, r0 = {reference_rate:e} 1/s, \
             r the equivalent plastic strain rate"
        ),
        Some(RateFactor::CowperSymonds { d, p }) => format!(
            "strain rate: Cowper-Symonds factor 1 + (r/D)^(1/p), D = {d:e} 1/s, p = {p}, r the equivalent plastic strain rate"
        ),
    });
    lines.push(match x.law.thermal {
        None => "temperature: no thermal softening".into(),
        Some(ThermalSoftening { m, reference_temperature, melting_temperature }) => format!(
            "temperature: Johnson-Cook softening 1 - T*^m, T* = (T - T_ref)/(T_melt - T_ref), m = {m}, \
             T_ref = {reference_temperature} K, T_melt = {melting_temperature} K; adiabatic heating by \
             beta = {} of the plastic work, c_p = {} J/(kg K)",
            x.params.taylor_quinney, x.params.specific_heat
        ),
    });
    let elastic = match x.params.elastic_law {
        ElasticLaw::NeoHooke => "Neo-Hooke (Eq. 12)",
        ElasticLaw::Hencky => "Hencky (quadratic in the log strain)",
    };
    lines.push(format!(
        "elasticity: {elastic}, E = {:e} Pa, nu = {}, density {} kg/m^3; the code uses its own \
         isotropic elasticity with these constants (the same at small elastic strains)",
        x.params.youngs_modulus, x.params.poisson_ratio, x.params.density
    ));
    lines
}

/// What the table's stress measure amounts to against the tool's law.
fn stress_measure(x: &Export) -> String {
    let (lambda, mu) = x.params.lame();
    let bulk = lambda + 2.0 * mu / 3.0;
    let y = x.hardening.yield_stress(x.max_strain);
    let percent = 100.0 * y / (3.0 * bulk);
    format!(
        "stress measure: the tool's law bounds the von Mises value of the Kirchhoff stress tau = J sigma \
         by the flow stress; the card gives that flow stress to the code, which bounds the true (Cauchy) \
         stress by it. In uniaxial compression J = 1 - sigma/(3K) (K = {bulk:.4e} Pa), so the code's true \
         stress lies {percent:.2} % below the tool's at the end of the table (y = {y:.4e} Pa), as much above it \
         in tension"
    )
}

/// The header comment: source, law, units, range, stress measure, the format's notes and
/// the warnings, wrapped to lines of at most 100 characters.
fn header(
    x: &Export,
    request: &Request,
    range: Option<&FittedRange>,
    notes: &[String],
    warnings: &[String],
) -> String {
    let mut lines = vec![format!(
        "shpb-study export: material {} for {} from {}",
        x.name,
        request.format.name(),
        request.source
    )];
    lines.extend(describe_law(x));
    lines.push(format!("units: {} ({})", request.units.name(), request.units.describe()));
    lines.push(match range {
        Some(r) => format!("fitted over: {}", r.describe()),
        None => "fitted over: not recorded (the source is not a fit.toml written by calibrate with its range)".into(),
    });
    lines.push(stress_measure(x));
    lines.extend(notes.iter().cloned());
    lines.extend(warnings.iter().map(|w| format!("warning: {w}")));
    let mark = request.format.comment();
    let mut text = String::new();
    for line in &lines {
        for (k, piece) in wrap(line, 96).iter().enumerate() {
            let indent = if k == 0 { "" } else { "  " };
            text += &format!("{mark} {indent}{piece}\n");
        }
    }
    text
}

/// `text` split at spaces into pieces of at most `width` characters (a longer word stays
/// whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut pieces = vec![String::new()];
    for word in text.split_whitespace() {
        let last = pieces.last_mut().expect("one piece at least");
        if !last.is_empty() && last.len() + 1 + word.len() > width {
            pieces.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(format: Format) -> Request {
        Request {
            format,
            units: UnitSystem::Si,
            max_plastic_strain: Some(0.5),
            rates: None,
            temperatures: None,
            name: "steel".into(),
            source: "test".into(),
        }
    }

    #[test]
    fn headers_name_the_law_units_measure_and_range_in_short_lines() {
        let range = FittedRange { plastic_strain: Some(0.3), ..FittedRange::default() };
        for format in Format::ALL {
            let card =
                export(&MaterialParams::default(), Some(&range), &request(format)).expect("card");
            for needle in
                ["Eq. 10", "units: si", "Kirchhoff", "fitted over: plastic strain 0 to 0.3"]
            {
                assert!(card.text.contains(needle), "{format:?} lacks {needle}:\n{}", card.text);
            }
            assert!(card.text.lines().all(|l| l.len() <= 100), "{}", card.text);
            assert_eq!(card.warnings.len(), 1, "0.5 is beyond 0.3: {:?}", card.warnings);
        }
    }

    #[test]
    fn wrap_keeps_every_word_in_order() {
        let text = "a bb ccc dddd eeeee";
        let pieces = wrap(text, 6);
        assert_eq!(pieces.join(" "), text);
        assert!(pieces.iter().all(|p| p.len() <= 6));
    }
}
