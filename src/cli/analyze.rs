//! `shpb-study analyze SIGNALS [--setup setup.toml] [--waves] [-o DIR]`: bar signals to a
//! stress–strain curve (section 3.2, Eq. 8); SIGNALS is one record, or a folder or glob pattern
//! of records (a test campaign, analysed into one table with a `test` column). A record is the
//! two gauge records, or (`--waves`, or a run's history.csv) the three waves at the faces.

use std::path::{Path, PathBuf};

use super::{bad, failed, read, CliResult};
use shpb_study::output::csv;
use shpb_study::output::frame::{labelled_frame, write_csv, write_parquet};
use shpb_study::output::plot::{plot_panels, scaled, Panel, Series};
use shpb_study::shpb::analysis::{analysis_panels, case_setup};
use shpb_study::shpb::case::Format;
use shpb_study::shpb::Case;
use shpb_study::signal::faces::is_history;
use shpb_study::signal::{
    analyze, analyze_faces, Analysis, Delimiter, FaceWaves, GaugeSignals, Setup, SignalColumns,
    Summary, Table, TimeUnit, WaveColumns, STRESS_STRAIN_COLUMNS,
};

/// Arguments of `analyze`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A record with columns time_s, incident, transmitted (gauge strains, tension positive; or
    /// bridge voltages when the setup gives a gauge factor); with --waves the three waves at
    /// the specimen's faces (time_s, incident, reflected, transmitted); or a folder of records
    /// (every .csv, .txt, .dat and .tsv file in it) or a glob pattern in quotes
    /// ("shots/*.csv"): a test campaign, analysed into one table with a `test` column (the
    /// file stem). A bar-loaded run's history.csv (strain_incident, strain_reflected,
    /// strain_transmitted) is read as the waves at the faces without options.
    signals: PathBuf,
    /// The record holds the three waves at the specimen's faces, already separated and
    /// aligned (a lab's processed record): strains, tension positive, columns named by --time,
    /// --incident, --reflected, --transmitted (matched ignoring case; other columns, such as
    /// an unnamed index, are ignored). The setup's filter smooths them, the incident pulse is
    /// detected as in a gauge record (a record that starts or ends inside the pulse is the
    /// window there), the three are cut over that window with no delays, then Eq. 8.
    #[arg(long)]
    waves: bool,
    /// Rig description (TOML: [bars], [gauges], [specimen], [filter], [pulse]); defaults to the
    /// seed's rig.
    #[arg(long)]
    setup: Option<PathBuf>,
    /// Output directory: stress_strain.csv, summary.csv and stress_strain.png for one record;
    /// for a campaign stress_strain.csv/.parquet and summary.csv/.parquet with a `test` column,
    /// overlay.png and records/<test>.png.
    #[arg(short, long, default_value = "results/analysis")]
    output: PathBuf,
    /// What separates the cells of the records: comma, semicolon, tab, or whitespace (any run of
    /// spaces and tabs, as oscilloscopes write fixed-width text).
    #[arg(long, value_enum, default_value = "comma")]
    delimiter: DelimiterArg,
    /// Unit of the time column: s, ms or us (µs).
    #[arg(long, value_enum, default_value = "s")]
    time_unit: TimeUnitArg,
    /// Name of the time column.
    #[arg(long = "time", default_value = "time_s", value_name = "COL")]
    time_column: String,
    /// Name of the incident-bar gauge column (with --waves: the incident wave).
    #[arg(long = "incident", default_value = "incident", value_name = "COL")]
    incident_column: String,
    /// Name of the transmitter-bar gauge column (with --waves: the transmitted wave).
    #[arg(long = "transmitted", default_value = "transmitted", value_name = "COL")]
    transmitted_column: String,
    /// With --waves: name of the reflected wave's column.
    #[arg(long = "reflected", default_value = "reflected", value_name = "COL", requires = "waves")]
    reflected_column: String,
}

/// `--delimiter` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum DelimiterArg {
    Comma,
    Semicolon,
    Tab,
    Whitespace,
}

/// `--time-unit` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum TimeUnitArg {
    S,
    Ms,
    #[value(alias = "µs")]
    Us,
}

/// Column names of summary.csv: the windows at the gauges (record time), the equilibrium RMS
/// over the plateau, the plateau strain rate, the final strain and the peak 1-wave stress.
const SUMMARY_COLUMNS: [&str; 10] = [
    "incident_start_s",
    "incident_end_s",
    "reflected_start_s",
    "reflected_end_s",
    "transmitted_start_s",
    "transmitted_end_s",
    "equilibrium_rms",
    "strain_rate_plateau_1_s",
    "strain_final",
    "stress_peak_Pa",
];

/// Run `analyze`.
pub fn run(args: &Args) -> CliResult {
    let setup = match &args.setup {
        Some(path) => setup(path)?,
        None => Setup::default(),
    };
    for warning in setup.warnings() {
        eprintln!("warning: {warning}");
    }
    let records = records(&args.signals)?;
    super::output_dir(&args.output)?;
    let mut analysed = Vec::new();
    let mut errors = Vec::new();
    for path in &records {
        match analyse(path, args, &setup) {
            Ok(analysis) => analysed.push((stem(path), analysis)),
            Err(e) => errors.push(e.to_string()),
        }
    }
    if !errors.is_empty() {
        return Err(bad(errors.join("\n")));
    }
    if records.len() == 1 && !is_campaign(&args.signals) {
        let analysis = &analysed[0].1;
        write_one(analysis, &args.output)?;
        report(analysis, &args.output);
        return Ok(());
    }
    write_campaign(&analysed, &args.output)
}

/// True if `signals` names a folder or a glob pattern rather than one file.
fn is_campaign(signals: &Path) -> bool {
    signals.is_dir() || signals.to_string_lossy().contains(['*', '?', '['])
}

/// The records SIGNALS names: the file itself, the record files of a folder (sorted), or the
/// files a glob pattern matches (sorted); two records with one stem are refused.
fn records(signals: &Path) -> CliResult<Vec<PathBuf>> {
    let shown = signals.display();
    let mut paths: Vec<PathBuf> = if signals.is_dir() {
        let entries = std::fs::read_dir(signals)
            .map_err(|e| bad(format!("cannot read folder {shown}: {e}")))?;
        entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && is_record(p))
            .collect()
    } else if is_campaign(signals) {
        let pattern = signals.to_string_lossy();
        let matches = glob::glob(&pattern).map_err(|e| bad(format!("pattern {shown}: {e}")))?;
        matches.filter_map(Result::ok).filter(|p| p.is_file()).collect()
    } else {
        return Ok(vec![signals.to_path_buf()]);
    };
    paths.sort();
    if paths.is_empty() {
        return Err(bad(format!("{shown}: no records (.csv, .txt, .dat, .tsv files) found")));
    }
    let mut seen = std::collections::HashMap::new();
    for path in &paths {
        if let Some(other) = seen.insert(stem(path), path) {
            return Err(bad(format!(
                "{} and {} have the same test name `{}`: rename one",
                other.display(),
                path.display(),
                stem(path)
            )));
        }
    }
    Ok(paths)
}

/// A file a folder's campaign includes: extension csv, txt, dat or tsv (any case).
fn is_record(path: &Path) -> bool {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    matches!(ext.as_deref(), Some("csv" | "txt" | "dat" | "tsv"))
}

/// The test name of a record: its file stem.
fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Read and analyse one record with the format flags: gauge records, or the waves at the
/// faces with --waves or for a run's history.csv.
fn analyse(path: &Path, args: &Args, setup: &Setup) -> CliResult<Analysis> {
    let delimiter = match args.delimiter {
        DelimiterArg::Comma => Delimiter::Comma,
        DelimiterArg::Semicolon => Delimiter::Semicolon,
        DelimiterArg::Tab => Delimiter::Tab,
        DelimiterArg::Whitespace => Delimiter::Whitespace,
    };
    let time_unit = match args.time_unit {
        TimeUnitArg::S => TimeUnit::Seconds,
        TimeUnitArg::Ms => TimeUnit::Milliseconds,
        TimeUnitArg::Us => TimeUnit::Microseconds,
    };
    let name = path.display();
    let located = |e: &dyn std::fmt::Display| bad(format!("{name}: {e}"));
    let table = Table::parse_with(&read(path)?, delimiter).map_err(|e| located(&e))?;
    if args.waves || is_history(&table) {
        let columns = WaveColumns {
            time: args.time_column.clone(),
            time_unit,
            incident: args.incident_column.clone(),
            reflected: args.reflected_column.clone(),
            transmitted: args.transmitted_column.clone(),
        };
        let record = FaceWaves::from_columns(&table, &columns).map_err(|e| located(&e))?;
        return analyze_faces(&record, setup).map_err(|e| located(&e));
    }
    let columns = SignalColumns {
        time: args.time_column.clone(),
        time_unit,
        incident: args.incident_column.clone(),
        transmitted: args.transmitted_column.clone(),
    };
    let raw = GaugeSignals::from_columns(&table, &columns).map_err(|e| located(&e))?;
    analyze(&raw, setup).map_err(|e| located(&e))
}

/// The top-level tables of a setup file, and the keys of its `[specimen]`.
const SETUP_TABLES: [&str; 6] = ["bars", "gauges", "specimen", "filter", "pulse", "striker"];
const SETUP_SPECIMEN_KEYS: [&str; 2] = ["diameter", "length"];

/// The rig of a setup file, or of a case file (YAML, or TOML with a key a setup file has not:
/// `name`, `[material]`, `[specimen] height` …): the case's rig tables with the specimen of its
/// mesh, as the run of that case analyses its own signals.csv.
fn setup(path: &Path) -> CliResult<Setup> {
    let text = read(path)?;
    let shown = path.display();
    if !is_case_file(path, &text) {
        return Setup::from_toml(&text).map_err(|e| bad(format!("{shown}: {e}")));
    }
    let case = Case::from_path(path).map_err(bad)?;
    case_setup(&case).map_err(|e| bad(format!("{shown}: {e}")))
}

/// True for a case file: YAML, or TOML with a table or a specimen key a setup file lacks.
fn is_case_file(path: &Path, text: &str) -> bool {
    if Format::of(path) == Format::Yaml {
        return true;
    }
    let Ok(table) = text.parse::<toml::Table>() else { return false };
    table.iter().any(|(key, value)| match key.as_str() {
        "specimen" => value
            .as_table()
            .is_some_and(|s| s.keys().any(|k| !SETUP_SPECIMEN_KEYS.contains(&k.as_str()))),
        key => !SETUP_TABLES.contains(&key),
    })
}

/// A summary as a row in [`SUMMARY_COLUMNS`] order.
fn summary_row(s: &Summary) -> [f64; 10] {
    let w = &s.windows;
    [
        w.incident[0],
        w.incident[1],
        w.reflected[0],
        w.reflected[1],
        w.transmitted[0],
        w.transmitted[1],
        s.equilibrium_rms,
        s.strain_rate_plateau,
        s.strain_final,
        s.stress_peak,
    ]
}

/// Write stress_strain.csv, summary.csv and the plot of one record into `dir`.
fn write_one(analysis: &Analysis, dir: &Path) -> CliResult {
    let text = csv::columns_text(&STRESS_STRAIN_COLUMNS, &analysis.response.columns());
    super::write(&dir.join("stress_strain.csv"), text.as_bytes())?;
    let summary = csv::rows_text(&SUMMARY_COLUMNS, [summary_row(&analysis.summary())]);
    super::write(&dir.join("summary.csv"), summary.as_bytes())?;
    plot(&dir.join("stress_strain.png"), &analysis_panels(analysis, None))
}

/// Write the campaign's tables (CSV and Parquet, `test` first), its overlay and one plot per
/// record into `dir`, and print one line per test.
fn write_campaign(analysed: &[(String, Analysis)], dir: &Path) -> CliResult {
    let curves: Vec<(&str, Vec<&[f64]>)> =
        analysed.iter().map(|(t, a)| (t.as_str(), a.response.columns().to_vec())).collect();
    let rows: Vec<[f64; 10]> = analysed.iter().map(|(_, a)| summary_row(&a.summary())).collect();
    let summaries: Vec<(&str, Vec<&[f64]>)> = analysed
        .iter()
        .zip(&rows)
        .map(|((t, _), row)| (t.as_str(), row.iter().map(std::slice::from_ref).collect()))
        .collect();
    for (name, names, groups) in [
        ("stress_strain", &STRESS_STRAIN_COLUMNS[..], &curves),
        ("summary", &SUMMARY_COLUMNS[..], &summaries),
    ] {
        let mut frame = labelled_frame("test", names, groups)
            .map_err(|e| failed(format!("{name} table: {e}")))?;
        write_csv(&dir.join(format!("{name}.csv")), &mut frame).map_err(failed)?;
        write_parquet(&dir.join(format!("{name}.parquet")), &mut frame).map_err(failed)?;
    }
    plot(&dir.join("overlay.png"), &overlay(analysed))?;
    for (test, analysis) in analysed {
        plot(&dir.join("records").join(format!("{test}.png")), &analysis_panels(analysis, None))?;
    }
    println!(
        "{:<24} {:>12} {:>12} {:>14} {:>12}",
        "test", "rate 1/s", "final strain", "peak MPa", "equilibrium"
    );
    for ((test, _), row) in analysed.iter().zip(&rows) {
        println!(
            "{test:<24} {:>12.1} {:>12.4} {:>14.1} {:>11.2} %",
            row[7],
            row[8],
            row[9] / 1e6,
            row[6] * 100.0
        );
    }
    println!(
        "wrote {} tests to {} (stress_strain.csv/.parquet, summary.csv/.parquet, overlay.png, records/)",
        analysed.len(),
        dir.display()
    );
    Ok(())
}

/// Draw `panels` into `path`, a failure naming it.
fn plot(path: &Path, panels: &[Panel]) -> CliResult {
    plot_panels(path, panels).map_err(|e| failed(format!("{}: {e}", path.display())))
}

/// The campaign's curves over each other: stress–strain and strain rate.
fn overlay(analysed: &[(String, Analysis)]) -> [Panel; 2] {
    let curve = |(test, a): &(String, Analysis)| {
        Series::new(test, a.response.strain_eng.clone(), scaled(&a.response.stress_eng, 1e-6))
    };
    let rate = |(test, a): &(String, Analysis)| {
        Series::new(test, scaled(&a.response.time, 1e6), a.response.strain_rate.clone())
    };
    [
        Panel {
            title: "Stress–strain, 1-wave (Eq. 8)".into(),
            x_label: "engineering strain (1)".into(),
            y_label: "stress (MPa)".into(),
            series: analysed.iter().map(curve).collect(),
            ..Panel::default()
        },
        Panel {
            title: "Strain rate, 1-wave".into(),
            x_label: "time at specimen (µs)".into(),
            y_label: "strain rate (1/s)".into(),
            series: analysed.iter().map(rate).collect(),
            ..Panel::default()
        },
    ]
}

/// Print a short summary of the analysed window.
fn report(analysis: &Analysis, dir: &Path) {
    let r = &analysis.response;
    let n = r.time.len();
    let peak = r.stress_eng.iter().fold(0.0_f64, |m, s| m.max(*s));
    let mean_rate = r.strain_rate.iter().sum::<f64>() / n.max(1) as f64;
    println!(
        "analysed {n} samples ({:.1} µs): final strain {:.4}, peak stress {:.1} MPa, mean strain rate {:.1} 1/s",
        r.time.last().copied().unwrap_or(0.0) * 1e6,
        r.strain_eng.last().copied().unwrap_or(0.0),
        peak / 1e6,
        mean_rate
    );
    let w = &analysis.windows;
    if w.reflected == w.incident && w.transmitted == w.incident {
        // The waves at the faces (--waves): one window for the three.
        println!(
            "window of the waves at the faces: {:.2}–{:.2} µs of the record",
            w.incident[0] * 1e6,
            w.incident[1] * 1e6
        );
    } else {
        println!(
            "windows at the gauges: incident {:.2}–{:.2} µs, reflected {:.2}–{:.2} µs, transmitted {:.2}–{:.2} µs of the record",
            w.incident[0] * 1e6,
            w.incident[1] * 1e6,
            w.reflected[0] * 1e6,
            w.reflected[1] * 1e6,
            w.transmitted[0] * 1e6,
            w.transmitted[1] * 1e6
        );
    }
    println!(
        "equilibrium: RMS of 2 (F_front − F_back) / (F_front + F_back) over the plateau {:.2} %",
        r.equilibrium_rms() * 100.0
    );
    println!(
        "wrote {}, summary.csv and stress_strain.png",
        dir.join("stress_strain.csv").display()
    );
}
