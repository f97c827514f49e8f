//! `*MATERIAL` cards in the syntax CalculiX and Abaqus share: `*ELASTIC`, `*DENSITY`,
//! `*PLASTIC` (a table, with a temperature column for a thermal law; Abaqus' Johnson–Cook
//! form where the law is exactly that), Abaqus' `*RATE DEPENDENT`, and the heat cards.

use super::{Body, Export, ExportError};
use crate::material::{Hardening, RateFactor, ThermalSoftening};

/// A number as both codes read it, 10 significant digits.
fn num(x: f64) -> String {
    format!("{x:.9e}")
}

/// The card for CalculiX (`abaqus` false) or Abaqus.
pub(super) fn card(x: &Export, abaqus: bool) -> Result<Body, ExportError> {
    let u = x.units;
    let p = x.params;
    let mut text = format!("*MATERIAL, NAME={}\n", x.name);
    text += &format!("*ELASTIC\n{}, {}\n", num(u.stress(p.youngs_modulus)), p.poisson_ratio);
    text += &format!("*DENSITY\n{}\n", num(u.density(p.density)));
    let mut notes = Vec::new();
    match (x.hardening, x.law.thermal) {
        (Hardening::JohnsonCook { a, b, n }, Some(soft)) if abaqus => {
            text += &johnson_cook_plastic(x, [a, b, n], &soft, &mut notes);
        }
        _ => {
            let rate = if abaqus { None } else { calculix_rate(x)? };
            text += &plastic_table(x, rate, abaqus, &mut notes)?;
        }
    }
    if abaqus {
        text += &rate_dependent(x, &mut notes);
    }
    text += &heat(x, abaqus, &mut notes);
    Ok(Body { text, notes })
}

/// Abaqus' `*PLASTIC, HARDENING=JOHNSON COOK` (exact for Johnson–Cook hardening with
/// Johnson–Cook softening: the transition temperature is T_ref).
fn johnson_cook_plastic(
    x: &Export,
    [a, b, n]: [f64; 3],
    soft: &ThermalSoftening<f64>,
    notes: &mut Vec<String>,
) -> String {
    notes.push(
        "*PLASTIC, HARDENING=JOHNSON COOK: exact (A, B, n, m, melting and transition temperature = T_ref, \
         no softening at or below it, as in the tool's law); --max-plastic-strain and --temperatures \
         are not needed by it"
            .into(),
    );
    let u = x.units;
    format!(
        "*PLASTIC, HARDENING=JOHNSON COOK\n{}, {}, {}, {}, {}, {}\n",
        num(u.stress(a)),
        num(u.stress(b)),
        n,
        soft.m,
        soft.melting_temperature,
        soft.reference_temperature
    )
}

/// The one rate CalculiX's table is taken at (it has no rate column), `None` without a rate
/// law.
fn calculix_rate(x: &Export) -> Result<Option<f64>, ExportError> {
    if x.law.rate.is_none() {
        return Ok(None);
    }
    match x.rates.as_slice() {
        [rate] => Ok(Some(*rate)),
        [] => Err(ExportError::Unsupported {
            format: "calculix",
            part: "*PLASTIC",
            why: "CalculiX's *PLASTIC has no strain-rate column: the rate law is tabulated at one \
                  equivalent plastic strain rate; give it with --rates R (1/s), or use --format abaqus"
                .into(),
        }),
        many => Err(ExportError::Unsupported {
            format: "calculix",
            part: "*PLASTIC",
            why: format!(
                "CalculiX's *PLASTIC has no strain-rate column: {} rates cannot be expressed, give one \
                 with --rates, or use --format abaqus (*RATE DEPENDENT) or ls-dyna (*DEFINE_TABLE)",
                many.len()
            ),
        }),
    }
}

/// `*PLASTIC` as a table of flow stress against plastic strain (times the rate factor at
/// `rate` for CalculiX), one block per temperature for a thermal law.
fn plastic_table(
    x: &Export,
    rate: Option<f64>,
    abaqus: bool,
    notes: &mut Vec<String>,
) -> Result<String, ExportError> {
    let format = if abaqus { "abaqus" } else { "calculix" };
    let what = match x.hardening {
        Hardening::Eq10 { .. } => "*PLASTIC tabulates Eq. 10 (no closed form in the code)",
        Hardening::JohnsonCook { .. } if abaqus => {
            "*PLASTIC tabulates the Johnson-Cook hardening (HARDENING=JOHNSON COOK would add a thermal \
             softening the law does not have)"
        }
        Hardening::JohnsonCook { .. } => {
            "*PLASTIC tabulates the Johnson-Cook hardening (CalculiX has no closed form)"
        }
    };
    notes.push(x.table_note(what));
    notes
        .push("beyond the last plastic strain the code holds the last flow stress constant".into());
    if let Some(r) = rate {
        notes.push(format!(
            "rate: the table holds the law at the one equivalent plastic strain rate {r} 1/s \
             (factor {:.6}); CalculiX's *PLASTIC has no rate dependence",
            x.rate_factor(Some(r))
        ));
    }
    let factor = x.rate_factor(rate);
    let temperatures: Vec<Option<f64>> = if x.law.thermal.is_some() {
        if x.temperatures.is_empty() {
            return Err(ExportError::Unsupported {
                format,
                part: "*PLASTIC",
                why: "the thermal softening is tabulated at temperatures: give them with \
                      --temperatures T1,T2,... (K)"
                    .into(),
            });
        }
        notes.push(format!(
            "temperature: one block per temperature ({} K), exact there; between them the code \
             interpolates linearly",
            list(&x.temperatures)
        ));
        x.temperatures.iter().map(|&t| Some(t)).collect()
    } else {
        vec![None]
    };
    let mut text = String::from("*PLASTIC\n");
    for t in temperatures {
        let scale = factor * x.thermal_factor(t);
        for &[a, y] in &x.table {
            let stress = num(x.units.stress(y * scale));
            match t {
                Some(t) => text += &format!("{stress}, {}, {t}\n", num(a)),
                None => text += &format!("{stress}, {}\n", num(a)),
            }
        }
    }
    Ok(text)
}

/// Abaqus' `*RATE DEPENDENT` for a rate law: Johnson–Cook (C, r0) or Cowper–Symonds as
/// `TYPE=POWER LAW` (D, p); both the tool's factors exactly.
fn rate_dependent(x: &Export, notes: &mut Vec<String>) -> String {
    let u = x.units;
    match x.law.rate {
        None => String::new(),
        Some(RateFactor::JohnsonCook { c, reference_rate }) => {
            notes.push(
                "*RATE DEPENDENT, TYPE=JOHNSON COOK: exact (1 + C ln(r/r0) above r0, 1 below, on the \
                 equivalent plastic strain rate)"
                    .into(),
            );
            format!("*RATE DEPENDENT, TYPE=JOHNSON COOK\n{c}, {}\n", num(u.rate(reference_rate)))
        }
        Some(RateFactor::CowperSymonds { d, p }) => {
            notes.push(
                "*RATE DEPENDENT, TYPE=POWER LAW: exact (the Cowper-Symonds factor 1 + (r/D)^(1/p) on \
                 the equivalent plastic strain rate)"
                    .into(),
            );
            format!("*RATE DEPENDENT, TYPE=POWER LAW\n{}, {p}\n", num(u.rate(d)))
        }
    }
}

/// `*SPECIFIC HEAT` (and Abaqus' `*INELASTIC HEAT FRACTION`) when heating is on.
fn heat(x: &Export, abaqus: bool, notes: &mut Vec<String>) -> String {
    if !x.heating() {
        return String::new();
    }
    let p = x.params;
    let mut text = format!("*SPECIFIC HEAT\n{}\n", num(x.units.specific_heat(p.specific_heat)));
    if abaqus {
        notes.push(
            "heating: *SPECIFIC HEAT and *INELASTIC HEAT FRACTION (beta) heat the point adiabatically \
             in an adiabatic or coupled step, as the tool's law does"
                .into(),
        );
        text += &format!("*INELASTIC HEAT FRACTION\n{}\n", p.taylor_quinney);
    } else {
        notes.push(format!(
            "heating: CalculiX has no inelastic heat fraction: the tool's adiabatic heating (beta = {}) \
             is not in the card, the table's temperature is the model's temperature field",
            p.taylor_quinney
        ));
    }
    text
}

/// Numbers separated by commas.
fn list(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ")
}
