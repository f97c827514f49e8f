//! `shpb-study export FIT_OR_CASE.toml --format calculix|abaqus|ls-dyna [...] -o FILE`: the
//! law as a material card of a finite-element code; and the cards `calibrate` writes beside
//! fit.toml.

use super::{bad, CliResult};
use shpb_study::export::{export, Card, FittedRange, Format, Request, UnitSystem};
use shpb_study::material::MaterialParams;
use std::path::{Path, PathBuf};

/// Write the material law as a material card of CalculiX, Abaqus or LS-DYNA.
///
/// Reads the [material] table of a fit.toml (written by `calibrate`, with the range it was
/// fitted over in its `# fitted range:` comment line) or of a case file, and writes:
///   calculix   *MATERIAL, *ELASTIC, *DENSITY, *PLASTIC (true stress against equivalent
///              plastic strain, with a temperature column for a thermal law), *SPECIFIC HEAT;
///              a rate law tabulated at the one rate of --rates
///   abaqus     the same with *RATE DEPENDENT (TYPE=JOHNSON COOK or POWER LAW, exact),
///              *PLASTIC, HARDENING=JOHNSON COOK where the law is Johnson–Cook with thermal
///              softening, *INELASTIC HEAT FRACTION
///   ls-dyna    *MAT_PIECEWISE_LINEAR_PLASTICITY with *DEFINE_CURVE (Cowper–Symonds via C, P;
///              a Johnson–Cook rate factor via *DEFINE_TABLE at --rates), or *MAT_JOHNSON_COOK
///              for a Johnson–Cook law with thermal softening (equation of state left to you)
/// The table samples the hardening so that linear interpolation stays within 0.2 % of the
/// law. The header comment names the law, the units, the stress measure of the table and
/// the fitted range; a request outside that range warns. A law the format holds only as a
/// table says so; a combination it cannot hold is refused (exit 2) naming the card.
///
/// Units (--units): si (m, s, kg, N, Pa), mm-ms-kg (mm, ms, kg, kN, GPa), mm-s-tonne (mm, s,
/// tonne, N, MPa); temperatures in K in all of them. Flag values are SI (1/s, K).
///
/// Examples:
///   shpb-study export results/calibration/fit.toml --format calculix -o steel.inp
///   shpb-study export fit.toml --format ls-dyna --units mm-s-tonne --rates 1e-3,1e3,1e4 -o steel.k
///   shpb-study export studies/multi-rate.toml --format abaqus --temperatures 293,673 -o steel.inp
#[derive(clap::Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct ExportArgs {
    /// fit.toml written by `calibrate`, or a case file (its [material] table).
    #[arg(value_name = "FIT_OR_CASE.toml")]
    input: PathBuf,
    /// The code: calculix, abaqus or ls-dyna.
    #[arg(long, value_name = "calculix|abaqus|ls-dyna")]
    format: String,
    /// Largest equivalent plastic strain of the table, dimensionless, > 0 and <= 10
    /// [default: the fitted range's, else 1].
    #[arg(long = "max-plastic-strain", value_name = "E")]
    max_plastic_strain: Option<f64>,
    /// Equivalent plastic strain rates to tabulate a rate law at, 1/s, comma separated,
    /// >= 0 and <= 1e8 [default: the fitted curves' rates].
    #[arg(long, value_delimiter = ',', value_name = "R1,R2,...")]
    rates: Option<Vec<f64>>,
    /// Temperatures to tabulate a thermal law at, K, comma separated, > 0 and below the
    /// melting temperature [default: the fitted curves' temperatures].
    #[arg(long, value_delimiter = ',', value_name = "T1,T2,...")]
    temperatures: Option<Vec<f64>>,
    /// Unit system of the card: si, mm-ms-kg or mm-s-tonne.
    #[arg(long, default_value = "si", value_name = "si|mm-ms-kg|mm-s-tonne")]
    units: String,
    /// Output file (written atomically).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: PathBuf,
}

/// Run `shpb-study export`.
pub fn run(args: &ExportArgs) -> CliResult {
    let format: Format = args.format.parse().map_err(bad)?;
    let units: UnitSystem = args.units.parse().map_err(bad)?;
    let (material, range) = read_law(&args.input)?;
    super::output_file(&args.output)?;
    let request = Request {
        format,
        units,
        max_plastic_strain: args.max_plastic_strain,
        rates: args.rates.clone(),
        temperatures: args.temperatures.clone(),
        name: material_name(&args.input),
        source: args.input.display().to_string(),
    };
    let card = export(&material, range.as_ref(), &request).map_err(bad)?;
    write_card(&args.output, &card)?;
    println!(
        "wrote the {} card ({} units) to {}",
        format.name(),
        units.name(),
        args.output.display()
    );
    Ok(())
}

/// The [material] table of a fit.toml or case file and the range in its comment line.
fn read_law(path: &Path) -> CliResult<(MaterialParams, Option<FittedRange>)> {
    let text = super::read(path)?;
    let range =
        FittedRange::from_comment(&text).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    Ok((super::material(Some(path))?, range))
}

/// The material's name: the file's folder for a fit.toml, else the file's stem.
fn material_name(path: &Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let folder = || path.parent()?.file_name().map(|s| s.to_string_lossy().into_owned());
    if stem == "fit" {
        folder().unwrap_or(stem)
    } else {
        stem
    }
}

/// Write `card` to `path`, its warnings to the terminal.
fn write_card(path: &Path, card: &Card) -> CliResult {
    for warning in &card.warnings {
        eprintln!("warning: {warning}");
    }
    super::write(path, card.text.as_bytes())
}

/// The cards `calibrate` writes beside fit.toml in `dir` (SI units, the fitted range's
/// plastic strain, rates and temperatures): `fit.calculix.inp`, `fit.abaqus.inp`, `fit.k`.
/// A format that cannot hold the law gets no card, and the reason is printed.
pub fn cards_beside(
    dir: &Path,
    material: &MaterialParams,
    range: Option<&FittedRange>,
) -> CliResult {
    for (format, file) in [
        (Format::Calculix, "fit.calculix.inp"),
        (Format::Abaqus, "fit.abaqus.inp"),
        (Format::LsDyna, "fit.k"),
    ] {
        let request = Request {
            format,
            units: UnitSystem::Si,
            max_plastic_strain: None,
            rates: None,
            temperatures: None,
            name: material_name(&dir.join("fit.toml")),
            source: dir.join("fit.toml").display().to_string(),
        };
        let path = dir.join(file);
        match export(material, range, &request) {
            Ok(card) => super::write(&path, card.text.as_bytes())?,
            Err(e) => {
                shpb_study::output::remove_files(dir, [file])
                    .map_err(|e| super::failed(format!("cannot remove {}: {e}", path.display())))?;
                println!("no {file}: {e} (see `shpb-study export --help`)");
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use shpb_study::export::{FORMAT_NAMES, UNIT_NAMES};

    #[test]
    fn the_names_in_the_help_are_the_names_parsed() {
        for name in FORMAT_NAMES {
            assert!(name.parse::<Format>().is_ok(), "{name}");
        }
        for name in UNIT_NAMES {
            assert!(name.parse::<UnitSystem>().is_ok(), "{name}");
        }
        assert_eq!(material_name(Path::new("results/steel-fit/fit.toml")), "steel-fit");
        assert_eq!(material_name(Path::new("studies/paper.toml")), "paper");
    }
}
