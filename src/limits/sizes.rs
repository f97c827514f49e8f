//! Sizes and counts from input: checked before anything is allocated or looped over.

use super::Count;

/// Most snapshots per run (`output.snapshots`).
pub const MAX_SNAPSHOTS: usize = 10_000;
/// Most history rows per run (`loading.end_time / output.history_interval`).
pub const MAX_HISTORY_ROWS: usize = 1_000_000;
/// Most time steps per run (`loading.end_time / dt`).
pub const MAX_STEPS: f64 = 1e7;
/// Most material-point steps per run (steps × material points).
pub const MAX_POINT_STEPS: f64 = 1e11;
/// Most samples per gauge record of a bar-loaded run (record span / `gauges.sample_interval`).
pub const MAX_RECORD_SAMPLES: f64 = 5e7;
/// Most active background-grid nodes estimated for a run (64 bytes each, one array per thread
/// plus one).
pub const MAX_GRID_NODES: f64 = 2e7;
/// How much wider than the specimen the grid's active block is estimated (room for the
/// specimen to barrel), in x and z.
pub const GRID_LATERAL_GROWTH: f64 = 2.0;
/// Most nodes a Gmsh file may declare.
pub const MAX_MESH_NODES: usize = 10_000_000;
/// Most elements a Gmsh file may declare (and most elements of a cylinder mesh).
pub const MAX_MESH_ELEMENTS: usize = 10_000_000;
/// Largest mesh file, bytes (2 GiB).
pub const MAX_MESH_FILE_BYTES: u64 = 2 << 30;
/// Largest signal or curve table, bytes (1 GiB).
pub const MAX_TABLE_FILE_BYTES: u64 = 1 << 30;
/// Largest measured incident pulse file (`loading.incident_pulse`), bytes.
pub const MAX_PULSE_FILE_BYTES: u64 = 64 << 20;
/// Largest case, study, setup or material file, bytes (16 MiB).
pub const MAX_CONFIG_FILE_BYTES: u64 = 16 << 20;
/// Largest snapshot .vtu that `render` reads, bytes (1 GiB).
pub const MAX_SNAPSHOT_FILE_BYTES: u64 = 1 << 30;
/// Longest Savitzky–Golay window, samples (`[filter] window`).
pub const MAX_FILTER_WINDOW: usize = 1001;
/// Highest Savitzky–Golay polynomial order (`[filter] order`).
pub const MAX_FILTER_ORDER: usize = 12;
/// Most points of a uniaxial curve (`curve --points`).
pub const MAX_CURVE_POINTS: usize = 1_000_000;
/// Most starts of a calibration (`calibrate --starts`).
pub const MAX_STARTS: usize = 1000;
/// Most strain rates, and most temperatures, of one `export` (each a table of the card).
pub const MAX_EXPORT_VALUES: usize = 100;
/// Most curve points × starts of a calibration (each start evaluates the driver at every
/// point, for tens to hundreds of iterations).
pub const MAX_FIT_WORK: usize = 10_000_000;
/// Most L-BFGS iterations per start of a calibration.
pub const MAX_ITERATIONS: u64 = 100_000;
/// Most elements across the specimen's radius of the finite-element referee
/// (`fe-reference --elements`).
pub const MAX_FE_RADIAL_ELEMENTS: usize = 256;
/// Most load increments of the finite-element referee (`fe-reference --increments`).
pub const MAX_FE_INCREMENTS: usize = 100_000;
/// Most iterations of a model fit (`calibrate --model --max-iterations`): each runs n + 1 or
/// 2n + 1 simulations.
pub const MAX_MODEL_FIT_ITERATIONS: u64 = 1000;
/// Most runs at once of a model fit (`calibrate --model -j`).
pub const MAX_MODEL_FIT_JOBS: usize = MAX_THREADS;
/// Most cases a study may expand to (product of the axis lengths plus the extra cases).
pub const MAX_STUDY_CASES: usize = 100_000;
/// At most this many worker threads (`bench --threads`, `run-case --threads`): far beyond
/// any node's cores; more only spends memory on thread stacks.
pub const MAX_THREADS: usize = 1024;

/// Every size and count limit, in the order of docs/limits.md.
pub const COUNTS: [Count; 26] = [
    Count { source: "output.snapshots", max: MAX_SNAPSHOTS as u64, why: "one .vtu file each" },
    Count {
        source: "loading.end_time / output.history_interval (history rows)",
        max: MAX_HISTORY_ROWS as u64,
        why: "history.csv stays below ~100 MB",
    },
    Count {
        source: "loading.end_time / dt (time steps)",
        max: MAX_STEPS as u64,
        why: "checked before the run; the paper's case takes 30 000 steps",
    },
    Count {
        source: "time steps × material points",
        max: MAX_POINT_STEPS as u64,
        why: "about 16 h on 2 cores at 1.7 M point-steps/s; the paper's finest case takes 1e9",
    },
    Count {
        source: "gauge record samples of a bar-loaded run (record span / gauges.sample_interval)",
        max: MAX_RECORD_SAMPLES as u64,
        why: "checked before the run: 3 columns of 8 bytes, 1.2 GB at the limit; studies/virtual-shpb.toml records 4 500",
    },
    Count {
        source: "grid nodes: specimen box (x and z doubled for barrelling) / grid.spacing",
        max: MAX_GRID_NODES as u64,
        why: "64 bytes per node per thread: 1.3 GB per copy at the limit",
    },
    Count {
        source: "Gmsh `$Nodes` header and blocks",
        max: MAX_MESH_NODES as u64,
        why: "and never more than the rest of the file can hold",
    },
    Count {
        source: "Gmsh `$Elements` header and blocks; cylinder mesh elements",
        max: MAX_MESH_ELEMENTS as u64,
        why: "and never more than the rest of the file can hold",
    },
    Count {
        source: "mesh file size, bytes",
        max: MAX_MESH_FILE_BYTES,
        why: "2 GiB holds the largest mesh allowed above",
    },
    Count {
        source: "signal or curve CSV size, bytes",
        max: MAX_TABLE_FILE_BYTES,
        why: "1 GiB: tens of millions of samples",
    },
    Count {
        source: "measured incident pulse (loading.incident_pulse) size, bytes",
        max: MAX_PULSE_FILE_BYTES,
        why: "64 MiB: about 2 M samples; 1 ms at 10 MHz is 10 000",
    },
    Count {
        source: "case, study, setup or material file size, bytes",
        max: MAX_CONFIG_FILE_BYTES,
        why: "16 MiB: hand-written files are kilobytes",
    },
    Count {
        source: "snapshot .vtu size for `render`, bytes",
        max: MAX_SNAPSHOT_FILE_BYTES,
        why: "1 GiB: a B6 snapshot is about 37 MB as ASCII",
    },
    Count {
        source: "[filter] window (samples; odd, > order, <= the record length)",
        max: MAX_FILTER_WINDOW as u64,
        why: "the filter holds a window × window matrix",
    },
    Count {
        source: "[filter] order",
        max: MAX_FILTER_ORDER as u64,
        why: "higher orders are ill-conditioned and do not smooth",
    },
    Count {
        source: "curve --points",
        max: MAX_CURVE_POINTS as u64,
        why: "the curve is exact at any spacing; more points add nothing",
    },
    Count {
        source: "fe-reference --elements (across the radius; at least 2)",
        max: MAX_FE_RADIAL_ELEMENTS as u64,
        why: "65 000 quadratic elements on the half section; the default mesh has 16",
    },
    Count {
        source: "fe-reference --increments (at least 10)",
        max: MAX_FE_INCREMENTS as u64,
        why: "CalculiX prints every increment into the .dat file",
    },
    Count { source: "calibrate --starts", max: MAX_STARTS as u64, why: "each start is a full fit" },
    Count {
        source: "export --rates, --temperatures (values each)",
        max: MAX_EXPORT_VALUES as u64,
        why: "each value adds a table to the card; a test programme has 3–10",
    },
    Count {
        source: "calibrate: curve points × starts",
        max: MAX_FIT_WORK as u64,
        why: "every start evaluates the driver at every point, many times",
    },
    Count {
        source: "L-BFGS iterations per start",
        max: MAX_ITERATIONS,
        why: "a fit converges in tens to hundreds",
    },
    Count {
        source: "calibrate --model --max-iterations",
        max: MAX_MODEL_FIT_ITERATIONS,
        why: "each iteration runs n + 1 (2n + 1 central) simulations; fits take 3–20",
    },
    Count {
        source: "calibrate --model -j (runs at once)",
        max: MAX_MODEL_FIT_JOBS as u64,
        why: "as --threads: more only spends memory",
    },
    Count {
        source: "cases of a study (axis lengths multiplied, plus extra cases)",
        max: MAX_STUDY_CASES as u64,
        why: "checked before expanding",
    },
    Count {
        source: "values of one range axis (linspace, start/stop/step)",
        max: 10_000,
        why: "see src/study/sugar.rs",
    },
];

/// Estimated active grid nodes for a specimen box of `extent` (m) on `spacing` (m): the box
/// with x and z widened by [`GRID_LATERAL_GROWTH`], plus one node layer each side.
pub fn grid_nodes_estimate(extent: [f64; 3], spacing: [f64; 3]) -> f64 {
    let growth = [GRID_LATERAL_GROWTH, 1.0, GRID_LATERAL_GROWTH];
    (0..3).map(|d| (extent[d] * growth[d] / spacing[d]).floor() + 2.0).product()
}
