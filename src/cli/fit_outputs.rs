//! The outputs of a fit through the model (`calibrate --model`, `calibrate --campaign`):
//! fit.toml, uncertainty.toml, iterations.csv, per shot fit.csv and fit.png, per curve its
//! fit.csv and fit.png, report.html, and the summary on the terminal.

use std::path::{Path, PathBuf};

use shpb_study::calibrate::model_fit::noise::NOISE_FLOOR;
use shpb_study::calibrate::model_fit::one_wave::{covered_curves, one_wave};
use shpb_study::calibrate::model_fit::params::Bound;
use shpb_study::calibrate::model_fit::target::Signal;
use shpb_study::calibrate::model_fit::verdict::{RecordCheck, EXPLAINED_RATIO};
use shpb_study::calibrate::model_fit::{ModelFit, ShotFit};
use shpb_study::export::FittedRange;
use shpb_study::material::MaterialParams;
use shpb_study::output::csv;
use shpb_study::output::html::{Block, Page};
use shpb_study::output::number::readable;
use shpb_study::output::plot::{plot_panels, Panel, Series};
use shpb_study::shpb::case::ContactSpec;

use super::{failed, CliResult};

/// Where each shot's fit.csv and fit.png go: the output folder itself (one shot of
/// `--model`), or `shots/<name>/` (a campaign).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `calibrate --model`: fit.csv and fit.png in the output folder.
    OneShot,
    /// `calibrate --campaign`: shots/<name>/ and curves/<name>/.
    Campaign,
}

/// The files of the output folder itself (shots/ and curves/ aside).
pub const OUTPUTS: [&str; 10] = [
    "fit.toml",
    "fit.calculix.inp",
    "fit.abaqus.inp",
    "fit.k",
    "uncertainty.toml",
    "iterations.csv",
    "fit.csv",
    "fit.png",
    "law.png",
    "report.html",
];

/// fit.toml: the fitted first shot's `[material]` and `[contact]` tables.
#[derive(serde::Serialize)]
struct FitTables<'a> {
    material: &'a MaterialParams,
    contact: &'a ContactSpec,
}

/// uncertainty.toml.
#[derive(serde::Serialize)]
struct UncertaintyTable {
    parameters: Vec<String>,
    names: Vec<String>,
    units: Vec<String>,
    start: Vec<f64>,
    value: Vec<f64>,
    std_error: Vec<f64>,
    at_bound: Vec<String>,
    correlation: Vec<Vec<f64>>,
    not_separable: Vec<Vec<String>>,
}

/// Write every output of `fit` into `dir`, described as coming from `source`.
pub fn write_all(dir: &Path, fit: &ModelFit, source: &str, layout: Layout) -> CliResult {
    let material = &fit.case().material;
    let range = FittedRange::of_curves(&covered_curves(fit), material);
    write_fit_toml(dir, fit, source, &range)?;
    super::export::cards_beside(dir, material, Some(&range))?;
    super::write(&dir.join("uncertainty.toml"), uncertainty_toml(fit)?.as_bytes())?;
    super::write(&dir.join("iterations.csv"), iterations_csv(fit).as_bytes())?;
    for shot in &fit.shots {
        let folder = shot_dir(dir, &shot.name, layout)?;
        super::write(&folder.join("fit.csv"), shot_csv(shot).as_bytes())?;
        plot(&folder.join("fit.png"), &shot_panels(shot))?;
    }
    for (test, start, end) in &fit.curves {
        let folder = dir.join("curves").join(&test.name);
        super::output_dir(&folder)?;
        let names = ["strain", "stress_measured_Pa", "stress_start_Pa", "stress_fit_Pa"];
        let columns: [&[f64]; 4] = [&test.curve.strain, &test.curve.stress, start, end];
        super::write(&folder.join("fit.csv"), csv::columns_text(&names, &columns).as_bytes())?;
        plot(
            &folder.join("fit.png"),
            &[curve_panel(&test.name, &test.curve.strain, [&test.curve.stress, start, end])],
        )?;
    }
    report_html(dir, fit, source, layout)
}

/// The folder of shot `name`'s fit.csv and fit.png.
fn shot_dir(dir: &Path, name: &str, layout: Layout) -> CliResult<PathBuf> {
    match layout {
        Layout::OneShot => Ok(dir.to_path_buf()),
        Layout::Campaign => {
            let folder = dir.join("shots").join(name);
            super::output_dir(&folder)?;
            Ok(folder)
        }
    }
}

fn plot(path: &Path, panels: &[Panel]) -> CliResult {
    plot_panels(path, panels).map_err(|e| failed(format!("{}: {e}", path.display())))
}

/// fit.toml, with a header that says where it came from, which parameters sit on a bound, the
/// per-shot values and the verdict.
fn write_fit_toml(dir: &Path, fit: &ModelFit, source: &str, range: &FittedRange) -> CliResult {
    let case = fit.case();
    let tables = FitTables { material: &case.material, contact: &case.contact };
    let body = toml::to_string(&tables).map_err(failed)?;
    let c = &fit.coordinates;
    let names: Vec<String> = (0..c.len()).map(|k| c.name(k)).collect();
    let mut header = format!(
        "# Fitted by `shpb-study calibrate` through the model to {source} ({}; {} residual \
         points); objective {:.4e} (start {:.4e}).\n# Paste the [material] and [contact] tables \
         into a case file; uncertainty.toml holds the standard errors.\n",
        names.join(", "),
        fit.points,
        fit.objective.1,
        fit.objective.0
    );
    for k in 0..c.len() {
        if let Some(bound) = fit.at_bound[k] {
            header.push_str(&format!(
                "# {} = {} is at its {} bound: not an estimate (these records cannot place it \
                 inside its range; fix it, or add a test that can).\n",
                c.name(k),
                fit.values[k],
                bound.name()
            ));
        }
        if c.path(k).starts_with("shot.") {
            header.push_str(&format!("# {} = {:e} {}\n", c.path(k), fit.values[k], c.unit(k)));
        }
    }
    let recorded = range.plastic_strain.is_some() || !range.strain_rates.is_empty();
    if recorded {
        header.push_str(&range.comment());
    }
    if !fit.verdict.explains() {
        header.push_str(
            "# VERDICT: the model does not explain every record (uncertainty.toml, report.html).\n",
        );
    }
    if !fit.verdict.chi_square.consistent() {
        header.push_str(&format!("# CAUTION: {}\n", fit.verdict.chi_square.sentence()));
    }
    super::write(&dir.join("fit.toml"), (header + &body).as_bytes())
}

/// uncertainty.toml: per unknown its unit, start, value, standard error (NaN where none: on a
/// bound, or JᵀJ singular) and bound, the correlation matrix and the pairs above 0.95.
fn uncertainty_toml(fit: &ModelFit) -> CliResult<String> {
    let c = &fit.coordinates;
    let n = c.len();
    let u = &fit.uncertainty;
    let correlation = (0..n)
        .map(|i| (0..n).map(|j| u.correlation.as_ref().map_or(f64::NAN, |m| m[(i, j)])).collect())
        .collect();
    let table = UncertaintyTable {
        parameters: (0..n).map(|k| c.path(k)).collect(),
        names: (0..n).map(|k| c.name(k)).collect(),
        units: (0..n).map(|k| c.unit(k).to_string()).collect(),
        start: fit.start.clone(),
        value: fit.values.clone(),
        std_error: u.std_errors.iter().map(|s| s.unwrap_or(f64::NAN)).collect(),
        at_bound: fit.at_bound.iter().map(|b| b.map_or("", Bound::name).to_string()).collect(),
        correlation,
        not_separable: u
            .unidentifiable_pairs()
            .iter()
            .map(|&(i, j, _)| vec![c.name(i), c.name(j)])
            .collect(),
    };
    let header = "# Gauss–Newton standard errors sqrt(diag(s² (JᵀJ)⁻¹)), s² = Σr²/(N − n), and \
                  correlations, from the finite-difference Jacobian J of the noise-weighted \
                  residuals at the fit; an unknown on a bound (at_bound) is held fixed and has \
                  none. not_separable: pairs with |correlation| > 0.95, which these records \
                  cannot tell apart.\n";
    Ok(header.to_string() + &toml::to_string(&table).map_err(failed)?)
}

/// iterations.csv: iteration, the unknowns, objective, gradient norm, runs asked for, runs
/// simulated, wall time.
fn iterations_csv(fit: &ModelFit) -> String {
    let c = &fit.coordinates;
    let columns: Vec<String> = (0..c.len()).map(|k| c.column(k)).collect();
    let mut names: Vec<&str> = vec!["iteration"];
    names.extend(columns.iter().map(String::as_str));
    names.extend(["objective", "gradient_norm", "evaluations", "runs", "wall_s"]);
    let rows = fit.iterations.iter().map(|it| {
        let mut row = vec![it.iteration as f64];
        row.extend(&it.values);
        row.extend([
            it.objective,
            it.gradient_norm,
            it.evaluations as f64,
            it.runs as f64,
            it.wall_s,
        ]);
        row
    });
    csv::rows_text(&names, rows)
}

/// Column name of `signal` in `role` (target, start, fit), with the signal's unit.
fn fit_column(signal: Signal, role: &str) -> String {
    match signal.unit() {
        "N" => format!("{}_{role}_N", signal.symbol()),
        _ => format!("{}_{role}", signal.symbol()),
    }
}

/// A shot's fit.csv: time_s, then per signal the target, the model at the start and at the fit.
fn shot_csv(shot: &ShotFit) -> String {
    let mut names = vec!["time_s".to_string()];
    let mut columns: Vec<&[f64]> = vec![&shot.target.time];
    for (k, (signal, values)) in shot.target.signals.iter().enumerate() {
        names.extend(["target", "start", "fit"].map(|role| fit_column(*signal, role)));
        columns.extend([values.as_slice(), &shot.curves.0.values[k], &shot.curves.1.values[k]]);
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    csv::columns_text(&names, &columns)
}

/// One panel per signal (target, start, fit) and one of the residuals at the fit, in % of each
/// signal's peak.
fn shot_panels(shot: &ShotFit) -> Vec<Panel> {
    let t_us: Vec<f64> = shot.target.time.iter().map(|t| t * 1e6).collect();
    let series = |label: &str, y: Vec<f64>| Series::new(label, t_us.clone(), y);
    let mut panels: Vec<Panel> = Vec::new();
    let mut residuals = Vec::new();
    for (k, (signal, target)) in shot.target.signals.iter().enumerate() {
        let (factor, unit) = if signal.unit() == "N" { (1e-3, "kN") } else { (1.0, "1") };
        let scaled = |v: &[f64]| v.iter().map(|x| x * factor).collect::<Vec<f64>>();
        let name = signal.symbol();
        panels.push(Panel {
            title: format!("{}: {name}, record and model", shot.name),
            x_label: "time t (µs)".into(),
            y_label: format!("{name} ({unit})"),
            series: vec![
                series("record", scaled(target)),
                series("model at the start", scaled(&shot.curves.0.values[k])),
                series("model at the fit", scaled(&shot.curves.1.values[k])),
            ],
            ..Panel::default()
        });
        let peak = target.iter().fold(0.0_f64, |m, y| m.max(y.abs())).max(f64::MIN_POSITIVE);
        let model = &shot.curves.1.values[k];
        let r = model.iter().zip(target).map(|(m, y)| 100.0 * (m - y) / peak).collect();
        residuals.push(series(name, r));
    }
    panels.push(Panel {
        title: "Residual (model at the fit − record) / peak |record|".into(),
        x_label: "time t (µs)".into(),
        y_label: "residual (%)".into(),
        series: residuals,
        ..Panel::default()
    });
    panels
}

/// A curve's panel: measured, start and fit stress against strain.
fn curve_panel(name: &str, strain: &[f64], stresses: [&[f64]; 3]) -> Panel {
    let labels = ["measured", "law at the start", "law at the fit"];
    Panel {
        title: format!("{name}: homogeneous test and law"),
        x_label: "strain (1)".into(),
        y_label: "stress (MPa)".into(),
        series: labels
            .iter()
            .zip(stresses)
            .map(|(label, s)| {
                Series::new(*label, strain.to_vec(), s.iter().map(|v| v * 1e-6).collect())
            })
            .collect(),
        ..Panel::default()
    }
}

/// report.html: the parameter table, the verdict per record, the shots' and curves' figures.
fn report_html(dir: &Path, fit: &ModelFit, source: &str, layout: Layout) -> CliResult {
    let c = &fit.coordinates;
    let rows = (0..c.len())
        .map(|k| {
            let se = match (fit.at_bound[k], fit.uncertainty.std_errors[k]) {
                (Some(b), _) => format!("at its {} bound", b.name()),
                (None, Some(se)) => format!("{se:.3e}"),
                (None, None) => "not identifiable".into(),
            };
            vec![
                c.name(k),
                c.path(k),
                format!("{:.6e}", fit.values[k]),
                se,
                c.unit(k).into(),
                format!("{:.6e}", fit.start[k]),
            ]
        })
        .collect();
    let mut blocks = vec![
        Block::Text(format!(
            "Fitted through the model to {source}: {} residual points, objective {:.4e} (start \
             {:.4e}); {} runs; stopped: {}.",
            fit.points, fit.objective.1, fit.objective.0, fit.work.runs, fit.stop
        )),
        Block::Heading("Parameters".into()),
        Block::Table {
            header: ["name", "key", "value", "standard error", "unit", "start"]
                .map(String::from)
                .to_vec(),
            rows,
        },
        Block::Heading("Residual against noise".into()),
        Block::Text(verdict_text(fit)),
        Block::Table {
            header: [
                "record",
                "signal",
                "RMS residual",
                "noise",
                "noise from",
                "ratio",
                "worst part",
            ]
            .map(String::from)
            .to_vec(),
            rows: fit.verdict.checks.iter().map(check_row).collect(),
        },
    ];
    let mut figures = Vec::new();
    for shot in &fit.shots {
        let png = shot_dir(dir, &shot.name, layout)?.join("fit.png");
        figures.push((format!("shot {}", shot.name), read_png(&png)?));
    }
    for (test, _, _) in &fit.curves {
        let png = dir.join("curves").join(&test.name).join("fit.png");
        figures.push((format!("curve {}", test.name), read_png(&png)?));
    }
    blocks.push(Block::Heading("Records and model".into()));
    blocks.push(Block::Figures(figures));
    blocks.push(Block::Heading("The fitted law and the classical 1-wave curves".into()));
    let (panels, notes) = law_panels(fit);
    blocks.extend(notes.into_iter().map(Block::Text));
    if !panels.is_empty() {
        let png = dir.join("law.png");
        plot(&png, &panels)?;
        blocks.push(Block::Figures(vec![(
            "fitted law over the 1-wave curves".into(),
            read_png(&png)?,
        )]));
    }
    let page = Page { title: "Fit through the model".into(), blocks };
    let path = dir.join("report.html");
    page.write(&path).map_err(|e| failed(format!("cannot write {}: {e}", path.display())))
}

fn read_png(path: &Path) -> CliResult<Vec<u8>> {
    std::fs::read(path).map_err(|e| failed(format!("cannot read {}: {e}", path.display())))
}

/// Per shot with gauge records, its 1-wave curve (Eq. 8) beside the fitted law at the shot's
/// plateau strain rate and temperature; and a note for each shot that has none.
fn law_panels(fit: &ModelFit) -> (Vec<Panel>, Vec<String>) {
    let mut panels = Vec::new();
    let mut notes = vec![
        "The 1-wave analysis assumes a homogeneous, frictionless, inertia-free specimen; where its \
         curve and the fitted law part, friction and inertia bias the classical route."
            .to_string(),
    ];
    for shot in &fit.shots {
        match one_wave(shot) {
            Ok(w) => {
                let mpa = |v: &[f64]| v.iter().map(|s| s * 1e-6).collect::<Vec<f64>>();
                panels.push(Panel {
                    title: format!("{}: 1-wave curve and the fitted law", shot.name),
                    x_label: "true strain (1)".into(),
                    y_label: "true stress (MPa)".into(),
                    series: vec![
                        Series::new(
                            "1-wave curve of the record",
                            w.strain_true.clone(),
                            mpa(&w.stress_true),
                        ),
                        Series::new(
                            format!(
                                "fitted law at {}, {}",
                                readable(w.strain_rate, "1/s"),
                                readable(w.temperature, "K")
                            ),
                            w.strain_true.clone(),
                            mpa(&w.law),
                        ),
                    ],
                    ..Panel::default()
                });
            }
            Err(why) => notes.push(format!("shot {}: no 1-wave curve ({why}).", shot.name)),
        }
    }
    (panels, notes)
}

/// A verdict row: record, signal, RMS, noise, its source, ratio, worst part.
fn check_row(c: &RecordCheck) -> Vec<String> {
    let abscissa = if c.signal == "stress" { "strain" } else { "s" };
    vec![
        c.record.clone(),
        c.signal.clone(),
        format!("{:.3e} {}", c.rms, c.unit),
        format!("{:.3e} {}", c.noise.sigma, c.unit),
        c.noise.source.name().into(),
        format!("{:.2}", c.ratio),
        format!("{:.4e} to {:.4e} {abscissa}", c.worst.0, c.worst.1),
    ]
}

/// The verdict in a sentence or a few.
pub fn verdict_text(fit: &ModelFit) -> String {
    let failures = fit.verdict.failures();
    if failures.is_empty() {
        return format!(
            "The model explains every record: each RMS residual is within {EXPLAINED_RATIO} × \
             the record's noise. {}",
            fit.verdict.chi_square.sentence()
        );
    }
    let worst = failures[0];
    let abscissa = if worst.signal == "stress" { "strain" } else { "s" };
    let mut text = format!(
        "The model cannot explain the records: {} record(s) leave a residual above \
         {EXPLAINED_RATIO} × their noise; worst {} {} at {:.1} × its noise, between {:.4e} and \
         {:.4e} {abscissa}. Common causes: the contact mode (contact.points), the specimen's \
         dimensions, the law (hardening, rate or thermal form), a trigger delay \
         (time_offset = true in the shot).",
        failures.len(),
        worst.record,
        worst.signal,
        worst.ratio,
        worst.worst.0,
        worst.worst.1
    );
    if fit.verdict.any_floor() {
        text.push_str(&format!(
            " Some records looked noise-free (noise from the floor, {NOISE_FLOOR:e} of the \
                 peak, a 14-bit digitiser's resolution): give their `noise` to judge against \
                 the measurement's."
        ));
    }
    text
}

/// Print the unknowns with standard errors or bounds, the correlations, the verdict, the work
/// and why the fit stopped.
pub fn print_summary(fit: &ModelFit, seconds: f64, dir: &Path, layout: Layout) {
    let c = &fit.coordinates;
    println!("fitted {} unknowns to {} residual points:", c.len(), fit.points);
    for k in 0..c.len() {
        let se = match (fit.at_bound[k], fit.uncertainty.std_errors[k]) {
            (Some(b), _) => format!("at its {} bound (not an estimate)", b.name()),
            (None, Some(se)) => format!("± {se:.4e}"),
            (None, None) => "± n/a (not identifiable)".into(),
        };
        println!(
            "  {:<22} {:<32} = {:.6e} {se} {}  (start {:.6e})",
            c.name(k),
            c.path(k),
            fit.values[k],
            c.unit(k),
            fit.start[k]
        );
    }
    for (i, j, r) in fit.uncertainty.unidentifiable_pairs() {
        println!(
            "  {} and {} are not separable by these records (correlation {r:+.3})",
            c.name(i),
            c.name(j)
        );
    }
    let (scheme, step) = fit.fd;
    let noise =
        fit.noise.map_or("given by --fd-step".to_string(), |e| format!("run noise {e:.2e}"));
    println!(
        "{}; finite differences: {} with step {step:.2e} ({noise})",
        fit.method.name(),
        scheme.name()
    );
    for f in &fit.failed {
        let values: Vec<String> = f.values.iter().map(|v| format!("{v:.6e}")).collect();
        println!("  failed evaluation at ({}): {}", values.join(", "), f.reason);
    }
    if !fit.reused.is_empty() {
        println!("reused {} finished runs from an earlier call (evals/cases/)", fit.reused.len());
    }
    let iterations = fit.iterations.len().saturating_sub(1);
    println!(
        "objective {:.4e} (start {:.4e}); {iterations} iterations, {} runs asked for, {} simulated, {seconds:.1} s",
        fit.objective.1, fit.objective.0, fit.work.evaluations, fit.work.runs
    );
    println!("stopped: {}", fit.stop);
    for check in &fit.verdict.checks {
        println!(
            "  {:<16} {:<12} RMS residual {:.3e} {} = {:.2} × noise ({})",
            check.record,
            check.signal,
            check.rms,
            check.unit,
            check.ratio,
            check.noise.source.name()
        );
    }
    println!("{}", verdict_text(fit));
    let per_shot = match layout {
        Layout::OneShot => "fit.csv, fit.png",
        Layout::Campaign => "shots/<name>/ and curves/<name>/ (fit.csv, fit.png)",
    };
    println!(
        "wrote fit.toml, uncertainty.toml, iterations.csv, report.html and {per_shot} in {} (runs in evals/)",
        dir.display()
    );
}
