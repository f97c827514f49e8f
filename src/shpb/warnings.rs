//! The model's warnings about itself: material points too large for the grid, and a step beyond
//! the contact springs' stable step found during the run.

use crate::limits;

/// Largest material-point size (the cube root of the mean domain volume) over the smallest grid
/// spacing before a case is warned: CPDI1 domains larger than the cells are not resolved by
/// the grid (measured, μ = 0.1–0.2, 150 µs: B3 on 0.25 mm cells, ratio 1.06, +1.7 % in f_i;
/// B1 on G5, 1.26, −0.8 %; B3 on 0.2 mm, 1.33, −2.4 %; B1 on 0.25 mm, 1.52, −14 %; B1 on
/// 0.2 mm, 1.9, −44 %, each against the CalculiX referee).
pub const DOMAIN_CELL_RATIO: f64 = 1.3;

/// The warning for points of `size` on cells of smallest spacing `spacing` (m), if they are
/// larger than [`DOMAIN_CELL_RATIO`] × the cells.
pub(super) fn resolution_warning(size: f64, spacing: f64) -> Option<String> {
    (size > DOMAIN_CELL_RATIO * spacing).then(|| {
        format!(
            "the material points ({} m, the cube root of the mean domain volume) are {} × the \
             smallest grid spacing ({} m), above {DOMAIN_CELL_RATIO}: CPDI1 domains larger than \
             the cells are not resolved (f_i off by −2 % at 1.33 ×, −14 % at 1.5 ×, −44 % at \
             1.9 ×); refine the mesh or coarsen the grid",
            limits::approx(size),
            limits::approx(size / spacing),
            limits::approx(spacing)
        )
    })
}

/// The warning for a step `dt` (s) beyond the contact springs' stable step `springs` (s)
/// found at time `at` (s) of the run.
pub(super) fn spring_watch_warning(dt: f64, springs: f64, at: f64) -> String {
    format!(
        "at t = {} s the contact springs' stable step fell to {} s, below the step {} s ({} × \
         it): the springs in contact then bound the step more than those the step was chosen \
         on (a step of 1.05 × it on B4/G2 gave f_i +16 %; the default's step stays within \
         0.80-0.89 × it on B4/G2 and the paper's B5/G4): compare one run with a \
         smaller time.dt or time.safety",
        limits::approx(at),
        limits::approx(springs),
        limits::approx(dt),
        limits::approx(dt / springs)
    )
}
