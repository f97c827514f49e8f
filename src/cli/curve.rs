//! `shpb-study curve`: the uniaxial-stress compression curve of the material law, as CSV.

use super::{bad, failed, CliResult};
use shpb_study::limits::MAX_CURVE_POINTS;
use shpb_study::material::{
    uniaxial_curve, MaterialParams, RateMeasure, UniaxialLoading, CURVE_COLUMNS,
};
use shpb_study::output::csv;
use std::path::PathBuf;

/// Uniaxial-stress compression curve of the material law, as CSV (SI units, compression positive).
///
/// Writes the homogeneous response of the finite J2 plasticity law (Eq. 9–13 of Maassen et al.
/// 2021). One material point is compressed along its axis while the lateral stresses stay zero, using
/// the same stress update the MPM solver runs. Compression is positive.
///
/// A rate- or temperature-dependent law (rate_law, thermal_law) is driven at the constant true
/// strain rate --strain-rate (needed with a rate_law) from --temperature, in substeps of at
/// most 1e-4 true strain; the point heats up adiabatically by β q Δα / (ρ c_p) in every case.
///
/// Output columns (SI units):
///   strain_eng      axial engineering strain 1 − l/l0 (dimensionless)
///   stress_eng_Pa   force / initial area (Pa)
///   strain_true     axial logarithmic strain ln(l0/l) (dimensionless)
///   stress_true_Pa  axial Cauchy stress, force / current area (Pa)
///   plastic_strain  accumulated plastic arc length α of Eq. 10 (dimensionless)
///   temperature_K   temperature after adiabatic heating (K)
///
/// The material file holds a [material] table; omitted keys keep the defaults (Table 1,
/// 42CrMo4 at 400 °C):
///
///   [material]
///   youngs_modulus = 184.0e9        # Pa
///   poisson_ratio = 0.25            # 1
///   density = 7850.0                # kg/m³
///   yield_stress = 625.95e6         # y0, Pa
///   saturation_stress = 1041.398e6  # y_inf, Pa
///   linear_hardening = 1586.009e6   # h, Pa
///   hardening_exponent = 150.402    # eta, 1
///   elastic_law = "neo_hooke"       # or "hencky"
///   plasticity = true               # false = purely elastic
///   rate_law = "none"               # or "johnson_cook", "cowper_symonds" (see studies/paper.toml)
///   thermal_law = "none"            # or "johnson_cook"
///
/// Examples:
///   shpb-study curve --to 0.3 --points 301 -o curve.csv
///   shpb-study curve --material studies/multi-rate.toml --strain-rate 1e4 -o fast.csv
#[derive(clap::Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct CurveArgs {
    /// TOML file with a [material] table (SI units); without it, the Table 1 defaults.
    #[arg(long, value_name = "FILE.toml")]
    material: Option<PathBuf>,
    /// Final axial engineering compression strain, dimensionless, 0 < TO < 1 (0.4 = 40 %).
    #[arg(long, default_value_t = 0.4)]
    to: f64,
    /// Number of curve points, evenly spaced in engineering strain from 0 to TO (at least 2).
    #[arg(long, default_value_t = 201)]
    points: usize,
    /// Constant axial true strain rate, 1/s, finite and > 0 (needed with a rate_law; ignored
    /// by a rate-independent law).
    #[arg(long, value_name = "1/s")]
    strain_rate: Option<f64>,
    /// Temperature at zero strain, K, finite, > 0 and below melting_temperature [default: the
    /// material's initial_temperature].
    #[arg(long, value_name = "K")]
    temperature: Option<f64>,
    /// Output CSV file (written atomically).
    #[arg(short = 'o', long = "output", value_name = "curve.csv")]
    output: PathBuf,
}

/// Run `shpb-study curve`.
pub fn run(args: &CurveArgs) -> CliResult {
    if !(args.to > 0.0 && args.to < 1.0) {
        return Err(bad(format!("--to {} must satisfy 0 < to < 1", args.to)));
    }
    if args.points < 2 || args.points > MAX_CURVE_POINTS {
        return Err(bad(format!(
            "--points {} must be at least 2 and at most {MAX_CURVE_POINTS}",
            args.points
        )));
    }
    let params = super::material(args.material.as_deref())?;
    let law = params.principal_law().map_err(bad)?;
    let loading = loading(args, &params)?;
    if law.rate.is_some() && loading.strain_rate.is_none() {
        return Err(bad("the material's rate_law needs --strain-rate (1/s, > 0)"));
    }
    super::output_file(&args.output)?;
    let last = (args.points - 1) as f64;
    let strains: Vec<f64> = (0..args.points).map(|i| args.to * i as f64 / last).collect();
    let points = uniaxial_curve(&law, &strains, &loading)
        .map_err(|e| failed(format!("the material-point driver failed: {e}")))?;
    let text = csv::rows_text(&CURVE_COLUMNS, points.iter().map(|p| p.values()));
    super::write(&args.output, text.as_bytes())?;
    println!(
        "wrote {} points (strain_eng 0 … {}) to {}",
        points.len(),
        args.to,
        args.output.display()
    );
    Ok(())
}

/// The driver's loading from --strain-rate and --temperature (checked: bad input, exit 2).
fn loading(args: &CurveArgs, params: &MaterialParams) -> CliResult<UniaxialLoading> {
    let range = &shpb_study::limits::CURVE_STRAIN_RATE;
    if let Some(rate) = args.strain_rate.filter(|r| !range.contains(*r)) {
        let allowed = range.allowed();
        return Err(bad(format!("--strain-rate {rate:e} 1/s {allowed}")));
    }
    let temperature = args.temperature.unwrap_or(params.initial_temperature);
    let melting = params.melting_temperature;
    if !(temperature.is_finite() && temperature > 0.0 && temperature < melting) {
        return Err(bad(format!(
            "--temperature {temperature} must be finite, > 0 and below melting_temperature = {melting} K"
        )));
    }
    Ok(UniaxialLoading {
        strain_rate: args.strain_rate,
        rate_measure: RateMeasure::True,
        initial_temperature: temperature,
    })
}
