//! `shpb-study bench`: time the solver on the SHPB compression setup.

use super::{bad, failed, CliResult};
use clap::Args;
use shpb_study::material::stress_update_cost_ns;
use shpb_study::mesh::{specimen_mesh, HexMesh, Symmetry};
use shpb_study::mpm::PhaseTimes;
use shpb_study::shpb::case::{AutoKeyword, AutoOr};
use shpb_study::shpb::model::{INCIDENT, TRANSMISSION};
use shpb_study::shpb::{Case, HistoryRow, ShpbModel};
use std::time::{Duration, Instant};

/// Calls per stress-update cost probe.
const PROBE_CALLS: usize = 200_000;

/// Time the solver on the SHPB compression setup and report the throughput.
///
/// The setup is the paper's reference case (J2 plasticity, penalty contact with μ = 0.1,
/// v = 10.6476 m/s, dt = 5e-9 s) with the mesh, grid and friction given here. Timing a fresh
/// specimen would be dishonest: the material points sit half a layer below the faces, so for
/// the first several microseconds no point touches a plane and nothing yields. So the model
/// first runs the same case, untimed, up to `--warmup-time` (default 50 µs, the first third
/// of the paper's 150 µs run: 0.53 mm or 13 % axial compression, in contact with both planes
/// and, with plasticity, yielding throughout) with the fast stable step dt = "auto" (within
/// 1 % of the dt = 5e-9 s answer); then the timed `--steps` run at the paper's dt = 5e-9 s.
/// The report prints the contact pairs and the points that yielded during the timed steps.
/// With --bars the specimen is loaded by the virtual SHPB instead ([loading] kind = "bars", the
/// seed's rig and default striker): the bar faces' motion is solved with their contact forces
/// every step, which this measures against the same run without --bars.
///
/// Output: thread count, material points, wall time per phase (contact, particle-to-grid
/// including the grid refit and buffer reduction, grid update, grid-to-particle, stress
/// update) in ms and %, the cost of one stress update (elastic step from the virgin state and,
/// unless --elastic, plastic step, ns/call: runs of 1000 consecutive 1e-5 compression steps at
/// 2661.9 1/s, each from the state the previous step left, after a 2 % pre-compression), the
/// peak resident memory (MiB), and as the last line
/// `throughput: <N> particle-steps/s` (material points × timed steps / wall time of the timed
/// steps).
///
/// --material FILE.toml takes the [material] table of a case file (for instance one with a
/// rate_law and a thermal_law, to compare their stress-update cost with the paper's law).
///
/// --solution times the time to solution instead: the whole 150 µs case (mesh, grid, friction,
/// material as above) with dt = "auto", then the same case at --reference-dt (default the
/// paper's 5e-9 s), and prints for each the steps, the wall time of the step loop (no history
/// rows, no files), its phase table and the final f_i and f_a, and the accuracy gate: both
/// final forces of the dt = "auto" run within 0.5 % of the reference's (`accuracy gate: pass`
/// or `FAIL`, exit 1).
/// --steps and --warmup-time do not apply to it. With --symmetry the dt = "auto" run models
/// a half or a quarter of the specimen and the reference stays the whole specimen, so the
/// gate holds both the step and the symmetry to the paper's model.
///
/// Examples:
///   shpb-study bench
///   shpb-study bench --material studies/multi-rate.toml
///   shpb-study bench --elastic --threads 1
///   shpb-study bench --mesh B3 --grid G3 --steps 500 --friction 0.3
///   shpb-study bench --bars
///   shpb-study bench --solution            (the paper's case: 17 s, then 2.5 min of reference)
///   shpb-study bench --solution --symmetry quarter
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct BenchArgs {
    /// Specimen mesh: a preset B0..B6 or a Gmsh .msh file.
    #[arg(long, default_value = "B5")]
    mesh: String,
    /// Grid preset G0..G5.
    #[arg(long, default_value = "G4")]
    grid: String,
    /// Timed steps.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(1..))]
    steps: u32,
    /// Simulated time of the untimed warm-up with dt = "auto", s (see above).
    #[arg(long, default_value_t = 50e-6)]
    warmup_time: f64,
    /// Worker threads [default: all cores].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Purely elastic material (plasticity off).
    #[arg(long)]
    elastic: bool,
    /// TOML file with a [material] table (SI units) [default: Table 1, the paper's law].
    #[arg(long, value_name = "FILE.toml")]
    material: Option<std::path::PathBuf>,
    /// Coulomb friction coefficient μ of the contact, ≥ 0.
    #[arg(long, default_value_t = 0.1)]
    friction: f64,
    /// Load by the virtual SHPB (elastic bars and striker) instead of the prescribed velocity.
    #[arg(long)]
    bars: bool,
    /// Mirror planes of the specimen: none, half (x = 0) or quarter (x = 0 and z = 0), as the
    /// case key specimen.symmetry; the mesh must be symmetric about them (B1, B2, B3, B5, B6).
    #[arg(long, default_value = "none", value_parser = ["none", "half", "quarter"])]
    symmetry: String,
    /// Time to solution: the whole case with dt = "auto" against --reference-dt (see above).
    #[arg(long)]
    solution: bool,
    /// Time step of the reference run of --solution, s: > 0, at most the case's stable step,
    /// and at most 1e7 steps to the end time.
    #[arg(long, default_value_t = 5e-9, value_name = "S")]
    reference_dt: f64,
}

/// The accuracy gate of `--solution`: the final f_i and f_a of the dt = "auto" run within this
/// fraction of the reference run's.
const SOLUTION_GATE: f64 = 0.005;

/// Run `shpb-study bench`.
pub fn run(args: &BenchArgs) -> CliResult {
    let end = Case::default().loading.end_time;
    if !(args.warmup_time.is_finite() && args.warmup_time >= 0.0 && args.warmup_time <= end) {
        return Err(bad(format!(
            "--warmup-time = {:e} s must be finite, >= 0 and at most the loading time {end:e} s",
            args.warmup_time
        )));
    }
    let steps = args.steps as f64;
    if steps > shpb_study::limits::MAX_STEPS {
        let limit = shpb_study::limits::MAX_STEPS;
        return Err(bad(format!("--steps = {steps} exceeds the limit of {limit:e} steps")));
    }
    if args.threads.is_some_and(|t| t as usize > shpb_study::limits::MAX_THREADS) {
        let limit = shpb_study::limits::MAX_THREADS;
        return Err(bad(format!("--threads must be at most {limit}")));
    }
    let mut case = Case { name: "bench".into(), ..Case::default() };
    case.specimen.mesh = args.mesh.clone();
    case.grid.preset = args.grid.clone();
    case.material = super::material(args.material.as_deref())?;
    case.material.plasticity &= !args.elastic;
    case.contact.friction = args.friction;
    case.specimen.symmetry = args.symmetry.parse().map_err(bad)?;
    if args.bars {
        case.loading.kind = shpb_study::shpb::case::LoadingKind::Bars;
    }
    let mesh = specimen_mesh(&case.specimen.mesh, case.specimen.diameter, case.specimen.height)
        .map_err(bad)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n as usize);
    }
    let pool = pool.build().map_err(|e| failed(format!("cannot start the thread pool: {e}")))?;
    if args.solution {
        return pool.install(|| time_to_solution(args, &case, &mesh));
    }
    let mut model = ShpbModel::new(&case, &mesh).map_err(bad)?;
    pool.install(|| bench(args, &case, &mut model))
}

/// `--solution`: the whole case with dt = "auto" and at the reference step, and the gate.
fn time_to_solution(args: &BenchArgs, case: &Case, mesh: &HexMesh) -> CliResult {
    let dt = args.reference_dt;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(bad(format!(
            "--reference-dt = {dt:e} s must be a finite step > 0 s (at most the case's stable \
             step, and at most 1e7 steps to the end time)"
        )));
    }
    let mut auto = case.clone();
    auto.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    let mut reference = case.clone();
    reference.time.dt = AutoOr::Value(dt);
    reference.specimen.symmetry = Symmetry::None;
    // Both models first, so that a bad reference step is refused before the first run.
    let auto_model = ShpbModel::new(&auto, mesh).map_err(bad)?;
    let reference_model = ShpbModel::new(&reference, mesh)
        .map_err(|e| bad(format!("--reference-dt = {dt:e} s: {e}")))?;
    println!(
        "threads: {}; material points: {} (reference: {})",
        rayon::current_num_threads(),
        auto_model.solver.particles.len(),
        reference_model.solver.particles.len()
    );
    let auto_end = whole_run(auto_model, "dt = \"auto\"")?;
    let reference_end = whole_run(reference_model, &format!("reference dt = {dt:e} s"))?;
    let deviation = |f: fn(&HistoryRow) -> f64| f(&auto_end) / f(&reference_end) - 1.0;
    let (d_i, d_a) = (deviation(|r| r.f_i_n), deviation(|r| r.f_a_n));
    let pass = d_i.abs() <= SOLUTION_GATE && d_a.abs() <= SOLUTION_GATE;
    println!(
        "accuracy gate (final f_i and f_a within {} % of the reference): f_i {:+.3} %, f_a {:+.3} %: {}",
        SOLUTION_GATE * 100.0,
        d_i * 100.0,
        d_a * 100.0,
        if pass { "pass" } else { "FAIL" }
    );
    if pass {
        Ok(())
    } else {
        Err(failed("the dt = \"auto\" run misses the accuracy gate"))
    }
}

/// Run `model` to its end time, timing the step loop; print and return the last forces.
fn whole_run(mut model: ShpbModel, label: &str) -> Result<HistoryRow, super::CliError> {
    let clock = Instant::now();
    let steps = model.n_steps as u32; // at most limits::MAX_STEPS
    advance(&mut model, steps).map_err(|e| failed(format!("{label}: {e}")))?;
    let wall = clock.elapsed().as_secs_f64();
    let end = model.record();
    println!(
        "{label}: {} steps of {:.4e} s in {wall:.2} s wall; final f_i {:.1} N, f_a {:.1} N",
        model.n_steps, model.solver.dt, end.f_i_n, end.f_a_n
    );
    print_phases(&model.solver.timers);
    Ok(end)
}

/// Warm up, time, report.
fn bench(args: &BenchArgs, case: &Case, model: &mut ShpbModel) -> CliResult {
    let n = model.solver.particles.len();
    println!("threads: {}", rayon::current_num_threads());
    let m = &case.material;
    let law = if m.plasticity {
        format!("J2 plasticity, rate_law {:?}, thermal_law {:?}", m.rate_law, m.thermal_law)
    } else {
        "elastic".to_string()
    };
    println!(
        "material points: {n} (mesh {}, symmetry {}, grid {}, {law}, friction {}, {}, timed dt = {:.4e} s)",
        args.mesh,
        args.symmetry,
        args.grid,
        args.friction,
        if args.bars { "loaded by bars" } else { "prescribed velocity" },
        model.solver.dt
    );
    let clock = Instant::now();
    let (dt, dt_auto) =
        (model.solver.dt, model.stable_dt.step(case.time.safety, case.contact.points));
    model.solver.dt = dt_auto;
    let warmup = (args.warmup_time / dt_auto).ceil() as u32;
    advance(model, warmup).map_err(|e| failed(format!("warm-up step failed: {e}")))?;
    model.solver.dt = dt;
    println!(
        "warm-up: {warmup} steps of dt = {dt_auto:.3e} s to t = {:.3e} s in {:.1} s; contact pairs: s_t {}, s_i {}",
        model.solver.time,
        clock.elapsed().as_secs_f64(),
        pairs(model, TRANSMISSION),
        pairs(model, INCIDENT)
    );
    let alpha0: Vec<f64> = model.solver.particles.state.iter().map(|s| s.alpha).collect();
    model.solver.timers = PhaseTimes::default();
    let clock = Instant::now();
    advance(model, args.steps).map_err(|e| failed(format!("timed step failed: {e}")))?;
    let wall = clock.elapsed();
    let yielding =
        model.solver.particles.state.iter().zip(&alpha0).filter(|(s, a)| s.alpha > **a).count();
    println!(
        "timed: {} steps in {:.3} s; points yielding during them: {yielding} of {n}",
        args.steps,
        wall.as_secs_f64()
    );
    print_phases(&model.solver.timers);
    let material = case.material.build().map_err(bad)?;
    let elastic_ns = stress_update_cost_ns(material.as_ref(), false, PROBE_CALLS);
    if !case.material.plasticity {
        println!(
            "stress update cost: elastic step {elastic_ns:.0} ns/call (no plastic steps: elastic)"
        );
    } else {
        let plastic_ns = stress_update_cost_ns(material.as_ref(), true, PROBE_CALLS);
        println!(
            "stress update cost: elastic step {elastic_ns:.0} ns/call, plastic step {plastic_ns:.0} ns/call"
        );
    }
    match peak_memory_bytes() {
        Some(bytes) => {
            println!("peak memory: {:.1} MiB (resident, whole process)", bytes / 1048576.0)
        }
        None => println!("peak memory: not available (no /proc/self/status VmHWM on this system)"),
    }
    let throughput = n as f64 * f64::from(args.steps) / wall.as_secs_f64();
    println!("throughput: {throughput:.0} particle-steps/s");
    Ok(())
}

/// The process's peak resident set size (Linux `VmHWM`), bytes.
fn peak_memory_bytes() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Take `steps` solver steps.
fn advance(model: &mut ShpbModel, steps: u32) -> Result<(), shpb_study::mpm::Unstable> {
    (0..steps).try_for_each(|_| model.step())
}

/// Points in contact with plane `k`.
fn pairs(model: &ShpbModel, k: usize) -> usize {
    model.solver.contact.as_ref().map_or(0, |c| c.active_pairs(k))
}

/// The phase table: name, ms, % of the phase total.
fn print_phases(t: &PhaseTimes) {
    let phases: [(&str, Duration); 5] = [
        ("contact", t.contact),
        ("particle_to_grid", t.particle_to_grid),
        ("grid_solution", t.grid_solution),
        ("grid_to_particle", t.grid_to_particle),
        ("stress_update", t.stress_update),
    ];
    let total: f64 =
        phases.iter().map(|(_, d)| d.as_secs_f64()).sum::<f64>().max(f64::MIN_POSITIVE);
    println!("{:<18} {:>10} {:>8}", "phase", "time_ms", "share_%");
    for (name, d) in phases {
        let s = d.as_secs_f64();
        println!("{name:<18} {:>10.1} {:>8.1}", s * 1e3, 100.0 * s / total);
    }
}
