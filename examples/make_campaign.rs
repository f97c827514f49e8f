//! Regenerate the records of the small campaign `studies/campaign/` with the tool itself, or
//! write the campaign benchmark (the same three shots on the paper's B5/G4, quarter model):
//!
//! ```text
//! cargo run --release --example make_campaign
//! cargo run --release --example make_campaign -- --benchmark
//! cargo run --release --example make_campaign -- --whole-pulse
//! /usr/bin/time shpb-study calibrate --campaign results/campaign-benchmark/campaign.toml -j 2 \
//!     -o results/campaign-benchmark/fit
//! ```
//!
//! The truth is each shot's case file (studies/campaign/shot-*.toml) with Table 1's Eq. 10
//! hardening, the Johnson–Cook rate factor C = 0.02 above 1e-3 1/s and μ = 0.12. Each shot is
//! run as a bar-loaded case; its gauge record (signals.csv) is written as shot-*.csv with
//! Gaussian noise of 2e-6 strain and a trigger delay (the record is late by 1.5, −2.0 and
//! 2.5 µs). quasi-static.csv is the law's uniaxial true curve at 1e-3 1/s with 5 MPa noise.
//! `--benchmark` writes the start cases on B5/G4 (`specimen.symmetry = "quarter"`, 100 µs, the
//! rig's 0.33 m striker), their records and campaign.toml into results/campaign-benchmark/;
//! `--whole-pulse` the study with a 0.15 m striker and 80 µs records into
//! results/campaign-whole-pulse/.

use std::fmt::Write as _;
use std::path::Path;

use shpb_study::calibrate::curve_stress;
use shpb_study::calibrate::{Curve, CurveKind};
use shpb_study::material::MaterialParams;
use shpb_study::mesh::Symmetry;
use shpb_study::shpb::{run_case, Case};
use shpb_study::signal::synthetic::Gaussian;
use shpb_study::signal::Table;

const SEED: u64 = 2021;
/// (case file stem, trigger delay in s).
const SHOTS: [(&str, f64); 3] = [("shot-12", 1.5e-6), ("shot-17", -2.0e-6), ("shot-24", 2.5e-6)];
const GAUGE_NOISE: f64 = 2e-6;
const CURVE_NOISE_PA: f64 = 5e6;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = root.join("studies/campaign");
    let variant =
        VARIANTS.iter().find(|v| std::env::args().any(|a| a.strip_prefix("--") == Some(v.name)));
    let dir = match variant {
        Some(v) => root.join(format!("results/campaign-{}", v.name)),
        None => study.clone(),
    };
    std::fs::create_dir_all(&dir)?;
    if let Some(v) = variant {
        write_variant(&study, &dir, v)?;
    }
    let mut rng = Gaussian::new(SEED);
    let mut truth_material = None;
    for (stem, delay) in SHOTS {
        let mut case = Case::from_path(&dir.join(format!("{stem}.toml")))?;
        set_truth(&mut case);
        let run = std::env::temp_dir().join(format!("shpb-make-campaign-{stem}"));
        std::fs::create_dir_all(&run)?;
        let summary = run_case(&case, &run, &|_| {})?;
        if let Some(e) = summary.error {
            return Err(format!("{stem}: {e}").into());
        }
        let table = Table::parse(&std::fs::read_to_string(run.join("signals.csv"))?)?;
        let (time, incident, transmitted) =
            (table.column("time_s")?, table.column("incident")?, table.column("transmitted")?);
        let mut text = String::from("time_s,incident,transmitted\n");
        for i in 0..time.len() {
            let (a, b) = (rng.sample(), rng.sample());
            writeln!(
                text,
                "{:.8e},{:.6e},{:.6e}",
                time[i] + delay,
                incident[i] + GAUGE_NOISE * a,
                transmitted[i] + GAUGE_NOISE * b
            )?;
        }
        std::fs::write(dir.join(format!("{stem}.csv")), text)?;
        truth_material = Some(case.material);
    }
    let material = truth_material.ok_or("no shot")?;
    let strain: Vec<f64> = (1..=100).map(|k| 0.002 * k as f64).collect();
    let curve = Curve::new(CurveKind::True, strain.clone(), vec![1.0; strain.len()])?
        .at(Some(1e-3), None)?;
    let mut text = String::from("strain,stress_MPa\n");
    for (e, s) in strain.iter().zip(curve_stress(&material, &curve)?) {
        writeln!(text, "{e:.6},{:.4}", (s + CURVE_NOISE_PA * rng.sample()) / 1e6)?;
    }
    std::fs::write(dir.join("quasi-static.csv"), text)?;
    println!("wrote the records of {}", dir.display());
    Ok(())
}

/// A variant of the study written into results/: its start cases and campaign.toml.
struct Variant {
    /// Flag and folder under results/.
    name: &'static str,
    /// Mesh and grid presets, or the study's.
    mesh: Option<(&'static str, &'static str)>,
    /// Record length, s.
    end_time: f64,
    /// Striker length, m.
    striker: f64,
    /// End of every shot's window, s.
    window_end: f64,
}

/// `--benchmark`: the study's shots on B5/G4, quarter model, 100 µs, the rig's 0.33 m striker
/// (a 128 µs pulse), the windows ending 3 µs before the records do. `--whole-pulse`: the study
/// with a 0.15 m striker (a 58 µs pulse) and 80 µs records, which hold the whole pulse; from the
/// study's start its first Gauss–Newton start ends on μ's bound (docs/calibration.md).
const VARIANTS: [Variant; 2] = [
    Variant {
        name: "benchmark",
        mesh: Some(("B5", "G4")),
        end_time: 100e-6,
        striker: 0.33,
        window_end: 3.97e-4,
    },
    Variant {
        name: "whole-pulse",
        mesh: None,
        end_time: 80e-6,
        striker: 0.15,
        window_end: 3.75e-4,
    },
];

/// The variant's start cases and campaign.toml in `dir`.
fn write_variant(study: &Path, dir: &Path, v: &Variant) -> Result<(), Box<dyn std::error::Error>> {
    for (stem, _) in SHOTS {
        let mut case = Case::from_path(&study.join(format!("{stem}.toml")))?;
        if let Some((mesh, grid)) = v.mesh {
            case.specimen.mesh = mesh.into();
            case.grid.preset = grid.into();
            case.specimen.symmetry = Symmetry::Quarter;
        }
        case.loading.end_time = v.end_time;
        case.striker.length = v.striker;
        std::fs::write(dir.join(format!("{stem}.toml")), toml::to_string(&case)?)?;
    }
    let campaign = std::fs::read_to_string(study.join("campaign.toml"))?;
    let window = format!("window = [3.05e-4, {:.3e}]", v.window_end);
    std::fs::write(
        dir.join("campaign.toml"),
        campaign.replace("window = [3.05e-4, 3.55e-4]", &window),
    )?;
    Ok(())
}

/// The law and friction that made the records: Table 1's Eq. 10, C = 0.02, μ = 0.12.
fn set_truth(case: &mut Case) {
    let t1 = MaterialParams::default();
    let m = &mut case.material;
    m.yield_stress = t1.yield_stress;
    m.saturation_stress = t1.saturation_stress;
    m.linear_hardening = t1.linear_hardening;
    m.hardening_exponent = t1.hardening_exponent;
    m.rate_sensitivity = 0.02;
    case.contact.friction = 0.12;
}
