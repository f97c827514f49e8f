//! Reading CalculiX's printed output (`.dat`) of a deck back into rows: the platen's total
//! force and the surface nodes' displacements of every converged increment.

use super::{FeError, FeModel, FeRow, AXISYMMETRIC_FORCE_SCALE};

impl FeModel {
    /// The rows of CalculiX's `.dat` output of this deck, one per converged increment, from
    /// the unloaded state on.
    pub fn parse_dat(&self, dat: &str) -> Result<Vec<FeRow>, FeError> {
        let mut rows = vec![FeRow {
            time_s: 0.0,
            displacement_m: 0.0,
            strain_eng: 0.0,
            f_i: 0.0,
            max_radius_m: self.surface_radius.iter().map(|&(_, r)| r).fold(0.0, f64::max),
        }];
        let radius_of: std::collections::HashMap<usize, f64> =
            self.surface_radius.iter().copied().collect();
        let mut lines = dat.lines().enumerate();
        while let Some((n, line)) = lines.next() {
            if !line.contains("total force (fx,fy,fz) for set PLATEN") {
                continue;
            }
            let values = next_numbers(&mut lines, n)?;
            let fy = *values.get(1).ok_or_else(|| bad_line(n + 1, "no y force"))?;
            let (n_u, header) = lines.next().ok_or_else(|| bad_line(n + 1, "ends"))?;
            let header = if header.trim().is_empty() {
                lines.next().ok_or_else(|| bad_line(n_u + 1, "ends"))?
            } else {
                (n_u, header)
            };
            if !header.1.contains("displacements (vx,vy,vz) for set SURFACE") {
                return Err(bad_line(header.0 + 1, "expected the SURFACE displacements"));
            }
            let max_radius = self.max_radius(&mut lines, &radius_of)?;
            let fraction = step_time(line, n)?;
            let half_travel = fraction * self.half_travel;
            rows.push(FeRow {
                time_s: 2.0 * half_travel / self.velocity,
                displacement_m: 2.0 * half_travel,
                strain_eng: half_travel / self.half_height,
                f_i: -fy * AXISYMMETRIC_FORCE_SCALE,
                max_radius_m: max_radius,
            });
        }
        if rows.len() == 1 {
            return Err(FeError::Output("no converged increment (no PLATEN force)".into()));
        }
        Ok(rows)
    }

    /// The largest r0 + u_r over the displacement lines that follow (until a blank line after
    /// the first value line).
    fn max_radius<'a>(
        &self,
        lines: &mut impl Iterator<Item = (usize, &'a str)>,
        radius_of: &std::collections::HashMap<usize, f64>,
    ) -> Result<f64, FeError> {
        let mut max = 0.0_f64;
        let mut seen = 0;
        for (n, line) in lines.by_ref() {
            let parts: Vec<&str> = line.split_whitespace().collect();
            if parts.is_empty() {
                if seen > 0 {
                    break;
                }
                continue;
            }
            let node = parts[0].parse::<usize>().map_err(|_| bad_line(n + 1, "no node"))?;
            let ur = parts.get(1).and_then(|v| parse_fortran(v));
            let (Some(r0), Some(ur)) = (radius_of.get(&node), ur) else {
                return Err(bad_line(n + 1, "not a SURFACE node displacement"));
            };
            max = max.max(r0 + ur);
            seen += 1;
        }
        if seen == radius_of.len() {
            Ok(max)
        } else {
            Err(FeError::Output(format!(
                "{seen} SURFACE displacements in a block, expected {}",
                radius_of.len()
            )))
        }
    }
}

/// The step time at the end of a `.dat` block header (`... and time  0.1000000E+00`).
fn step_time(line: &str, n: usize) -> Result<f64, FeError> {
    line.split_whitespace()
        .last()
        .and_then(parse_fortran)
        .ok_or_else(|| bad_line(n + 1, "no step time at the end of the line"))
}

/// The numbers of the next non-blank line.
fn next_numbers<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    after: usize,
) -> Result<Vec<f64>, FeError> {
    for (n, line) in lines.by_ref() {
        if line.trim().is_empty() {
            continue;
        }
        return line
            .split_whitespace()
            .map(|v| parse_fortran(v).ok_or_else(|| bad_line(n + 1, "not a number")))
            .collect();
    }
    Err(bad_line(after + 1, "the file ends before the values"))
}

/// A Fortran-printed number (`-1.234E+02`, also `-1.234-102` for exponents of three digits).
fn parse_fortran(v: &str) -> Option<f64> {
    if let Ok(x) = v.parse::<f64>() {
        return Some(x);
    }
    let cut = v.rfind(['+', '-']).filter(|&i| i > 0)?;
    let (mantissa, exponent) = v.split_at(cut);
    Some(mantissa.parse::<f64>().ok()? * 10f64.powi(exponent.parse::<i32>().ok()?))
}

/// An output error at line `n` (1-based).
fn bad_line(n: usize, what: &str) -> FeError {
    FeError::Output(format!("line {n}: {what}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_numbers_with_three_digit_exponents_parse() {
        assert_eq!(parse_fortran("-1.5E+02"), Some(-150.0));
        assert_eq!(parse_fortran("2.0-102"), Some(2.0e-102));
        assert_eq!(parse_fortran("x"), None);
    }
}
