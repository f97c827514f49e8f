//! Where the valid part of an `analyze` output starts: the 1-wave curve (Eq. 8) assumes the
//! specimen in equilibrium, which it is not during the rise of the pulse (the back face
//! lags the front, and the law would read the rise as hardening from zero).
//!
//! The analysis's `equilibrium_ratio` R = 2 (F_front − F_back) / (F_front + F_back) says how
//! far: with |R| ≤ [`EQUILIBRIUM_TOLERANCE`] the 1-wave stress F_back / A0 lies within half of
//! it (5 %) of the mean of the faces' stresses. The fit starts at the first row, after the first
//! stress peak of the rise (its overshoot, [`RISE_PEAK_DIP`]), from which |R| stays within the
//! tolerance over the rest of the loading branch (a ratio that passes through zero on its way,
//! as it does in the rise, does not count).

/// Largest |equilibrium ratio| of the rows a default fit of an `analyze` output keeps.
pub const EQUILIBRIUM_TOLERANCE: f64 = 0.1;

/// The search for the first stress peak of the rise begins where the stress first reaches
/// this fraction of the loading branch's peak (the elastic rise below it is not the peak).
pub const RISE_PEAK_FRACTION: f64 = 0.5;

/// The first stress peak of the rise is the highest stress before the stress first falls by
/// this fraction of the branch's peak below the highest so far (the overshoot and dip of a
/// ringing rise; smaller wiggles are noise). A rise without such a dip has no peak: the search
/// for equilibrium starts at the first row.
pub const RISE_PEAK_DIP: f64 = 0.01;

/// The column of an `analyze` output with the equilibrium ratio.
pub const EQUILIBRIUM_COLUMN: &str = "equilibrium_ratio";

/// Where a default fit of an `analyze` output starts, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumStart {
    /// Strain of the first fitted row (the curve's measure).
    pub strain: f64,
    /// Strain of the first stress peak of the rise, after which the search began; `None` for
    /// a rise without an overshoot (searched from the first row).
    pub peak_strain: Option<f64>,
}

/// The position in `rows` (the loading branch's rows, in order, indices into the columns)
/// from which a fit of the curve `strain`, `stress` with the equilibrium `ratio` (NaN where
/// the analysis did not report it) starts, with its strains; `None` if |ratio| never stays
/// within [`EQUILIBRIUM_TOLERANCE`] after the first stress peak.
pub fn equilibrium_start(
    (strain, stress, ratio): (&[f64], &[f64], &[f64]),
    rows: &[usize],
) -> Option<(usize, EquilibriumStart)> {
    let peak = rows.iter().map(|&i| stress[i]).fold(0.0_f64, f64::max);
    let level = RISE_PEAK_FRACTION * peak;
    let s = |k: usize| stress[rows[k]];
    let risen = (0..rows.len()).find(|&k| s(k) >= level)?;
    let mut highest = risen;
    let mut overshoot = None;
    for k in risen..rows.len() {
        if s(k) > s(highest) {
            highest = k;
        } else if s(k) < s(highest) - RISE_PEAK_DIP * peak {
            overshoot = Some(highest);
            break;
        }
    }
    let first_peak = overshoot.unwrap_or(0);
    let within = |k: usize| ratio[rows[k]].abs() <= EQUILIBRIUM_TOLERANCE;
    let outside = |k: &usize| !within(*k);
    let start = (first_peak..rows.len()).rev().find(outside).map_or(first_peak, |k| k + 1);
    (start < rows.len()).then(|| {
        let strain_at = |k: usize| strain[rows[k]];
        let peak_strain = overshoot.map(strain_at);
        (start, EquilibriumStart { strain: strain_at(start), peak_strain })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_starts_where_the_ratio_stays_within_tolerance_after_the_first_peak() {
        // A rise to 1.0 with an overshoot at row 3, then the ratio settles from row 6 on; it
        // crosses zero at row 2, in the rise, which does not count.
        let strain: Vec<f64> = (0..10).map(|i| 0.01 * i as f64).collect();
        let stress = [0.0, 0.4, 0.8, 1.0, 0.95, 0.97, 0.99, 1.0, 1.01, 1.02];
        let ratio = [f64::NAN, 0.8, 0.0, -0.4, 0.3, 0.15, 0.05, -0.08, 0.02, 0.0];
        let rows: Vec<usize> = (0..10).collect();
        let (k, start) = equilibrium_start((&strain, &stress, &ratio), &rows).unwrap();
        assert_eq!(k, 6);
        assert_eq!(start, EquilibriumStart { strain: 0.06, peak_strain: Some(0.03) });
        // Never settled: no start.
        let unsettled = [0.0, 0.8, 0.5, 0.4, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3];
        assert_eq!(equilibrium_start((&strain, &stress, &unsettled), &rows), None);
    }
}
