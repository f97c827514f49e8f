//! Numbers as a person reads them in figures and tables: 4 significant digits at most
//! (trailing zeros dropped), the thousands of the integer part grouped by a space, and the
//! unit: `2 612 1/s`, `493 MPa`, `0.3125`. Beyond 1e-3 to 1e7 in magnitude a number is written
//! with an exponent (`1.235e8`).

/// Significant digits of [`readable`].
pub const DIGITS: i32 = 4;

/// `value` with at most [`DIGITS`] significant digits and its `unit` (none if empty).
pub fn readable(value: f64, unit: &str) -> String {
    let number = significant(value);
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// A stress or pressure `pa` (Pa) in Pa, kPa, MPa or GPa, whichever puts it in [1, 1000)
/// (Pa below 1 Pa, GPa above): `493 MPa`.
pub fn readable_pa(pa: f64) -> String {
    let magnitude = pa.abs();
    let (scale, unit) = match () {
        _ if magnitude >= 1e9 => (1e9, "GPa"),
        _ if magnitude >= 1e6 => (1e6, "MPa"),
        _ if magnitude >= 1e3 => (1e3, "kPa"),
        _ => (1.0, "Pa"),
    };
    readable(pa / scale, unit)
}

/// `value` rounded to [`DIGITS`] significant digits, as plain digits or with an exponent.
fn significant(value: f64) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    if value == 0.0 {
        return "0".into();
    }
    let magnitude = value.abs().log10().floor() as i32;
    if !(-3..7).contains(&magnitude) {
        let text = format!("{value:.*e}", (DIGITS - 1) as usize);
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        return format!("{}e{exponent}", trim_zeros(mantissa));
    }
    if magnitude >= DIGITS {
        let factor = 10f64.powi(magnitude - DIGITS + 1);
        return group(&format!("{:.0}", (value / factor).round() * factor));
    }
    let decimals = (DIGITS - 1 - magnitude) as usize;
    group(trim_zeros(&format!("{value:.decimals$}")))
}

/// `text` without trailing zeros after a decimal point (and without a bare point).
fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// The integer part of a plain number with its thousands separated by spaces (from 4 digits).
fn group(text: &str) -> String {
    let (sign, rest) = text.strip_prefix('-').map_or(("", text), |r| ("-", r));
    let (integer, fraction) = rest.split_once('.').map_or((rest, None), |(i, f)| (i, Some(f)));
    let mut grouped = String::new();
    for (i, c) in integer.chars().enumerate() {
        if i > 0 && integer.len() > 3 && (integer.len() - i).is_multiple_of(3) {
            grouped.push(' ');
        }
        grouped.push(c);
    }
    match fraction {
        Some(f) => format!("{sign}{grouped}.{f}"),
        None => format!("{sign}{grouped}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_carry_four_significant_digits_grouped_with_their_unit() {
        assert_eq!(readable(2.611937965703628e3, "1/s"), "2 612 1/s");
        assert_eq!(readable_pa(493.04e6), "493 MPa");
        assert_eq!(readable_pa(1.84e11), "184 GPa");
        assert_eq!(readable_pa(1.9e3), "1.9 kPa");
        assert_eq!(readable(0.3125, ""), "0.3125");
        assert_eq!(readable(673.16, "K"), "673.2 K");
        assert_eq!(readable(-12_345.6, "N"), "-12 350 N");
        assert_eq!(readable(1_234_567.0, ""), "1 235 000");
        assert_eq!(readable(1.23456e8, "1/s"), "1.235e8 1/s");
        assert_eq!(readable(2.5e-5, "s"), "2.5e-5 s");
        assert_eq!(readable(0.0, "m"), "0 m");
        assert_eq!(readable(1000.0, "1/s"), "1 000 1/s");
    }
}
