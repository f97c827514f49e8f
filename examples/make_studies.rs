//! Regenerate the example data `studies/experiment.csv`, `studies/signals.csv` and
//! `studies/multi-rate.csv` from the model (no experimental data of the seed paper is public):
//!
//! ```text
//! cargo run --release --example make_studies
//! ```
//!
//! - experiment.csv: the uniaxial true stress–strain curve of the J2 law with the Table 1
//!   parameters (42CrMo4, 400 °C) at 500 true strains 0.0006 … 0.30, plus Gaussian noise of
//!   5 MPa standard deviation (seed 2021). Columns: strain (true), stress_MPa (true).
//! - signals.csv: bar gauge strains of the seed's rig (default setup: E = 210 GPa, ρ = 7850
//!   kg/m³, bars Ø 14 mm, gauges 0.75 m from the specimen, specimen Ø 4 × 4 mm) for a specimen
//!   following the same law in engineering measures at 2661.9 1/s (10 µs half-cosine ramps, 150 µs
//!   pulse), sampled at 5 MHz, plus Gaussian noise of 5e-6 strain (seed 2021).
//! - multi-rate.csv: uniaxial true stress–strain curves of the rate- and temperature-dependent
//!   law of studies/multi-rate.toml (Table 1 hardening as the curve at 1e-3 1/s and 293.15 K,
//!   Johnson–Cook rate factor C = 0.02 above 1e-3 1/s, Johnson–Cook softening m = 1.03 with
//!   T_melt = 1793 K, adiabatic heating β = 0.9, c_p = 460 J/(kg K)) at constant true strain
//!   rates 1e-3, 1e2 and 1e4 1/s at 293.15 K and at 2661.9 1/s at 673.15 K (the paper's test),
//!   each at 150 true strains 0.002 … 0.30, plus Gaussian noise of 5 MPa (seed 2021). Columns:
//!   strain (true), stress_MPa (true), strain_rate_1_s, initial_temperature_K.

use std::fmt::Write as _;
use std::path::Path;

use shpb_study::material::{uniaxial_curve, MaterialParams, UniaxialLoading};
use shpb_study::shpb::Case;
use shpb_study::signal::synthetic::{gauge_signals, Gaussian, Loading};
use shpb_study::signal::Setup;

const SEED: u64 = 2021;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let law = MaterialParams::default().principal_law()?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    std::fs::create_dir_all(&dir)?;

    let strain: Vec<f64> = (1..=500).map(|i| 0.3 * i as f64 / 500.0).collect();
    let eng: Vec<f64> = strain.iter().map(|e| 1.0 - (-e).exp()).collect();
    let points = uniaxial_curve(&law, &eng, &UniaxialLoading::default())?;
    let mut rng = Gaussian::new(SEED);
    let mut text = String::from("strain,stress_MPa\n");
    for (e, p) in strain.iter().zip(&points) {
        writeln!(text, "{e:.6},{:.4}", (p.stress_true + 5e6 * rng.sample()) / 1e6)?;
    }
    std::fs::write(dir.join("experiment.csv"), text)?;

    // Engineering stress on a fine grid, interpolated linearly for the forward model.
    let grid: Vec<f64> = (0..=5000).map(|i| 0.5 * i as f64 / 5000.0).collect();
    let table: Vec<f64> = uniaxial_curve(&law, &grid, &UniaxialLoading::default())?
        .iter()
        .map(|p| p.stress_eng)
        .collect();
    let stress_of_strain = |e: f64| {
        let x = (e.clamp(0.0, 0.5) / 0.5 * 5000.0).min(4999.999);
        let i = x.floor() as usize;
        table[i] + (x - i as f64) * (table[i + 1] - table[i])
    };
    let loading = Loading { strain_rate: 2661.9, rise_time: 10e-6, duration: 150e-6 };
    let signals = gauge_signals(
        &Setup::default(),
        &loading,
        &stress_of_strain,
        (0.2e-6, 2600, 50e-6),
        (5e-6, SEED),
    );
    let mut text = String::from("time_s,incident,transmitted\n");
    for i in 0..signals.time.len() {
        writeln!(
            text,
            "{:.8e},{:.6e},{:.6e}",
            signals.time[i], signals.incident[i], signals.transmitted[i]
        )?;
    }
    std::fs::write(dir.join("signals.csv"), text)?;
    std::fs::write(dir.join("multi-rate.csv"), multi_rate(&dir)?)?;
    println!("wrote {}/experiment.csv, signals.csv and multi-rate.csv", dir.display());
    Ok(())
}

/// The conditions of multi-rate.csv: (true strain rate 1/s, initial temperature K).
const CONDITIONS: [(f64, f64); 4] =
    [(1e-3, 293.15), (1e2, 293.15), (1e4, 293.15), (2661.9, 673.15)];

/// The text of multi-rate.csv, from the law of studies/multi-rate.toml.
fn multi_rate(dir: &Path) -> Result<String, Box<dyn std::error::Error>> {
    let material = Case::from_path(&dir.join("multi-rate.toml"))?.material;
    let law = material.principal_law()?;
    let strain: Vec<f64> = (1..=150).map(|i| 0.3 * i as f64 / 150.0).collect();
    let eng: Vec<f64> = strain.iter().map(|e| 1.0 - (-e).exp()).collect();
    let mut rng = Gaussian::new(SEED);
    let mut text = String::from("strain,stress_MPa,strain_rate_1_s,initial_temperature_K\n");
    for (rate, temperature) in CONDITIONS {
        let loading = UniaxialLoading {
            strain_rate: Some(rate),
            initial_temperature: temperature,
            ..UniaxialLoading::default()
        };
        for (e, p) in strain.iter().zip(uniaxial_curve(&law, &eng, &loading)?) {
            let stress = (p.stress_true + 5e6 * rng.sample()) / 1e6;
            writeln!(text, "{e:.6},{stress:.4},{rate:e},{temperature}")?;
        }
    }
    Ok(text)
}
