//! Regenerate the records of the small campaign `studies/campaign/` with the tool itself:
//!
//! ```text
//! cargo run --release --example make_campaign
//! ```
//!
//! The truth is each shot's case file (studies/campaign/shot-*.toml) with Table 1's Eq. 10
//! hardening, the Johnson–Cook rate factor C = 0.02 above 1e-3 1/s and μ = 0.12. Each shot is
//! run as a bar-loaded case; its gauge record (signals.csv) is written as shot-*.csv with
//! Gaussian noise of 2e-6 strain and a trigger delay (the record is late by 1.5, −2.0 and
//! 2.5 µs). quasi-static.csv is the law's uniaxial true curve at 1e-3 1/s with 5 MPa noise.

use std::fmt::Write as _;
use std::path::Path;

use shpb_study::calibrate::objective::curve_stress;
use shpb_study::calibrate::{Curve, CurveKind};
use shpb_study::material::MaterialParams;
use shpb_study::shpb::{run_case, Case};
use shpb_study::signal::synthetic::Gaussian;
use shpb_study::signal::Table;

const SEED: u64 = 2021;
/// (case file stem, trigger delay in s).
const SHOTS: [(&str, f64); 3] = [("shot-12", 1.5e-6), ("shot-17", -2.0e-6), ("shot-24", 2.5e-6)];
const GAUGE_NOISE: f64 = 2e-6;
const CURVE_NOISE_PA: f64 = 5e6;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/campaign");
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
