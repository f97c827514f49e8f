//! LS-DYNA keyword cards: `*MAT_PIECEWISE_LINEAR_PLASTICITY` (MAT_024) with its hardening
//! `*DEFINE_CURVE` (Cowper–Symonds through its C and P) or, for a Johnson–Cook rate factor on
//! another hardening, a `*DEFINE_TABLE` of one curve per rate; `*MAT_JOHNSON_COOK` (MAT_015)
//! where the law is Johnson–Cook throughout. Fixed format: 10-character fields, 20 for the
//! points of curves and the values of tables.

use super::{Body, Export, ExportError, LS_DYNA_CURVE_ID, LS_DYNA_MATERIAL_ID, LS_DYNA_TABLE_ID};
use crate::material::{Hardening, RateFactor, ThermalSoftening};

/// `x` in at most `width` characters, right-aligned: as written when it fits and reads back
/// exactly, else in E notation with the fewest digits that read back exactly, or as many as
/// fit.
fn field(x: f64, width: usize) -> String {
    let plain = format!("{x:?}").replace('e', "E");
    let text = if plain.len() <= width && plain.parse::<f64>() == Ok(x) {
        plain
    } else {
        let fitting: Vec<String> = (0..=16)
            .map(|digits| format!("{x:.digits$e}").replace('e', "E"))
            .take_while(|s| s.len() <= width)
            .collect();
        let exact = fitting.iter().find(|s| s.parse::<f64>() == Ok(x));
        exact.or(fitting.last()).cloned().unwrap_or_else(|| format!("{x:.0e}"))
    };
    format!("{text:>width$}")
}

/// 10-character fields.
fn fields(values: &[f64]) -> String {
    values.iter().map(|&v| field(v, 10)).collect()
}

/// A card of 10-character fields.
fn card(values: &[f64]) -> String {
    fields(values) + "\n"
}

/// An integer in a 10-character field.
fn id(n: usize) -> String {
    format!("{n:>10}")
}

/// The deck's material and curves.
pub(super) fn deck(x: &Export) -> Result<Body, ExportError> {
    match (x.hardening, x.law.rate, x.law.thermal) {
        (Hardening::JohnsonCook { a, b, n }, rate, Some(soft))
            if !matches!(rate, Some(RateFactor::CowperSymonds { .. })) =>
        {
            johnson_cook(x, [a, b, n], rate, &soft)
        }
        (_, _, Some(_)) => Err(ExportError::Unsupported {
            format: "ls-dyna",
            part: "*MAT_PIECEWISE_LINEAR_PLASTICITY",
            why: "the law's thermal softening cannot be expressed: the piecewise linear law has no \
                  temperature, and *MAT_JOHNSON_COOK needs Johnson-Cook hardening with a Johnson-Cook \
                  (or no) rate factor; export with thermal_law = \"none\", or use --format abaqus"
                .into(),
        }),
        (_, Some(RateFactor::JohnsonCook { .. }), None) => rate_table(x),
        (_, rate, None) => piecewise(x, rate),
    }
}

/// MAT_024's cards: card 1 (density, E, ν, the initial yield stress), card 2 (C, P, LCSS,
/// VP), and the unused strain and stress pairs of cards 3 and 4.
fn mat024(x: &Export, c: f64, p: f64, lcss: usize) -> String {
    let u = x.units;
    let m = x.params;
    let y0 = x.hardening.yield_stress(0.0);
    let mut text = String::from("*MAT_PIECEWISE_LINEAR_PLASTICITY\n");
    text += "$      MID        RO         E        PR      SIGY      ETAN      FAIL      TDEL\n";
    text += &id(LS_DYNA_MATERIAL_ID);
    text += &card(&[
        u.density(m.density),
        u.stress(m.youngs_modulus),
        m.poisson_ratio,
        u.stress(y0),
        0.0,
        0.0,
        0.0,
    ]);
    text += "$        C         P      LCSS      LCSR        VP\n";
    text += &fields(&[c, p]);
    text += &format!("{}{}{}\n", id(lcss), id(0), field(1.0, 10));
    text += &card(&[0.0; 8]);
    text += &card(&[0.0; 8]);
    text
}

/// `*DEFINE_CURVE` `lcid` of the hardening table times `scale`, in stress units.
fn curve(x: &Export, lcid: usize, scale: f64) -> String {
    let mut text = String::from("*DEFINE_CURVE\n");
    text += "$     LCID      SIDR       SFA       SFO      OFFA      OFFO    DATTYP\n";
    text += &format!("{}{}", id(lcid), id(0));
    text += &fields(&[1.0, 1.0, 0.0, 0.0]);
    text += &format!("{}\n", id(0));
    text += "$     plastic strain (1)         yield stress\n";
    for &[a, y] in &x.table {
        text += &format!("{}{}\n", field(a, 20), field(x.units.stress(y * scale), 20));
    }
    text
}

/// MAT_024 with one hardening curve; a Cowper–Symonds factor through C = D and P = p.
fn piecewise(x: &Export, rate: Option<RateFactor<f64>>) -> Result<Body, ExportError> {
    let mut notes =
        vec![x.table_note(&format!(
            "*DEFINE_CURVE {LS_DYNA_CURVE_ID} (LCSS) tabulates the hardening"
        ))];
    notes.push("beyond the last plastic strain LS-DYNA extrapolates the curve linearly".into());
    let (c, p) = match rate {
        Some(RateFactor::CowperSymonds { d, p }) => {
            notes.push(
                "rate: Cowper-Symonds through C = D and P = p with VP = 1 (the equivalent plastic \
                 strain rate, viscoplastic): exact"
                    .into(),
            );
            (x.units.rate(d), p)
        }
        _ => (0.0, 0.0),
    };
    let text = mat024(x, c, p, LS_DYNA_CURVE_ID) + &curve(x, LS_DYNA_CURVE_ID, 1.0);
    Ok(Body { text, notes })
}

/// MAT_024 with a `*DEFINE_TABLE` of one curve per requested rate (the Johnson–Cook factor on
/// a hardening LS-DYNA has no closed form of).
fn rate_table(x: &Export) -> Result<Body, ExportError> {
    if x.rates.is_empty() {
        return Err(ExportError::Unsupported {
            format: "ls-dyna",
            part: "*DEFINE_TABLE",
            why:
                "the Johnson-Cook rate factor is tabulated at strain rates (one curve each): give \
                  them with --rates R1,R2,... (1/s)"
                    .into(),
        });
    }
    let mut notes = vec![x.table_note(&format!(
        "*DEFINE_TABLE {LS_DYNA_TABLE_ID} (LCSS, VP = 1: the equivalent plastic strain rate) holds \
         one *DEFINE_CURVE per rate, {} to {}",
        LS_DYNA_TABLE_ID + 1,
        LS_DYNA_TABLE_ID + x.rates.len()
    ))];
    notes.push(format!(
        "rate: tabulated at {} 1/s, exact there; between them LS-DYNA interpolates linearly in the \
         rate, the law is logarithmic",
        x.rates.iter().map(|r| format!("{r}")).collect::<Vec<_>>().join(", ")
    ));
    let mut text = mat024(x, 0.0, 0.0, LS_DYNA_TABLE_ID);
    text += "*DEFINE_TABLE\n$     TBID       SFA      OFFA\n";
    text += &id(LS_DYNA_TABLE_ID);
    text += &card(&[1.0, 0.0]);
    text += &format!("$ strain rate ({})\n", x.units.rate_unit());
    for &r in &x.rates {
        text += &format!("{}\n", field(x.units.rate(r), 20));
    }
    for (k, &r) in x.rates.iter().enumerate() {
        text += &curve(x, LS_DYNA_TABLE_ID + 1 + k, x.rate_factor(Some(r)));
    }
    Ok(Body { text, notes })
}

/// MAT_015, exact for Johnson–Cook hardening, rate factor (C = 0 without one) and softening;
/// CP = c_p / β, since MAT_015 heats with the whole plastic work.
fn johnson_cook(
    x: &Export,
    [a, b, n]: [f64; 3],
    rate: Option<RateFactor<f64>>,
    soft: &ThermalSoftening<f64>,
) -> Result<Body, ExportError> {
    let m = x.params;
    let beta = m.taylor_quinney;
    if beta <= 0.0 {
        return Err(ExportError::Unsupported {
            format: "ls-dyna",
            part: "*MAT_JOHNSON_COOK",
            why: "taylor_quinney = 0 cannot be expressed: MAT_015 heats with the plastic work \
                  through CP; export with taylor_quinney > 0, or use --format abaqus"
                .into(),
        });
    }
    let (c, rate0) = match rate {
        Some(RateFactor::JohnsonCook { c, reference_rate }) => (c, reference_rate),
        _ => (0.0, 1.0),
    };
    let u = x.units;
    let (_, mu) = m.lame();
    let notes = vec![
        "*MAT_JOHNSON_COOK: exact for the law's Johnson-Cook hardening, rate factor (VP = 1: the \
         equivalent plastic strain rate; C = 0 without a rate law) and thermal softening \
         (TR = T_ref, TM = T_melt)"
            .into(),
        format!(
            "heating: CP = c_p / beta = {} J/(kg K) in the card's units, since MAT_015 heats with the \
             whole plastic work and the law with beta = {beta} of it",
            m.specific_heat / beta
        ),
        format!(
            "equation of state: left to the user (MAT_015 needs one, e.g. *EOS_LINEAR_POLYNOMIAL \
             with C1 = K = {:.6e} in the card's stress unit); damage D1-D5, PC and SPALL are left \
             at 0 (the tool's law has no failure)",
            u.stress(m.youngs_modulus / (3.0 * (1.0 - 2.0 * m.poisson_ratio)))
        ),
        format!(
            "initial temperature: the law starts at {} K; set it with *INITIAL_TEMPERATURE",
            m.initial_temperature
        ),
    ];
    let mut text = String::from("*MAT_JOHNSON_COOK\n");
    text += "$      MID        RO         G         E        PR       DTF        VP    RATEOP\n";
    text += &id(LS_DYNA_MATERIAL_ID);
    text += &card(&[
        u.density(m.density),
        u.stress(mu),
        u.stress(m.youngs_modulus),
        m.poisson_ratio,
        0.0,
        1.0,
        0.0,
    ]);
    text += "$        A         B         N         C         M        TM        TR      EPSO\n";
    text += &card(&[
        u.stress(a),
        u.stress(b),
        n,
        c,
        soft.m,
        soft.melting_temperature,
        soft.reference_temperature,
        u.rate(rate0),
    ]);
    text += "$       CP        PC     SPALL        IT        D1        D2        D3        D4\n";
    text += &card(&[u.specific_heat(m.specific_heat / beta), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    text += "$       D5      C2/P      EROD     EFMIN    NUMINT\n";
    text += &fields(&[0.0, 0.0, 0.0, 0.0]);
    text += &format!("{}\n", id(0));
    Ok(Body { text, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_fit_their_width_and_keep_the_digits_that_fit() {
        for (x, width) in
            [(7.85e-9, 10), (184e9, 10), (625.95e6, 10), (0.25, 10), (-1.23456789e-10, 10)]
        {
            let f = field(x, width);
            assert_eq!(f.len(), width, "{f}");
            let back: f64 = f.trim().parse().expect("a number");
            // At least 4 significant digits in 10 characters.
            assert!((back / x - 1.0).abs() < 5e-4, "{x} -> {f}");
        }
        assert_eq!(field(0.25, 10), "      0.25");
        assert_eq!(field(625.95e6, 10).trim(), "6.2595E8");
        assert_eq!(field(7.85e-9, 10).trim(), "7.85E-9");
        let long = field(1.041398123456e9, 20);
        assert_eq!(long.trim().parse::<f64>().ok(), Some(1.041398123456e9));
    }
}
