//! `shpb-study analyze` on a test campaign (a folder or glob of records) and on records as labs
//! store them (other delimiters, time in µs, named columns); bad input exits with 2.

use std::path::Path;

use polars::prelude::*;
use shpb_study::signal::synthetic::{gauge_signals, Loading};
use shpb_study::signal::{GaugeSignals, Setup, Table};

use super::signal_cli::analyze;
use crate::common::scratch;

/// Three shots: plateau strain rate (1/s) and saturation stress σ_s (Pa) of the known law
/// σ = σ_s tanh(E ε / σ_s) + h ε.
const SHOTS: [(&str, f64, f64); 3] =
    [("shot_a", 1500.0, 600e6), ("shot_b", 2500.0, 700e6), ("shot_c", 3500.0, 800e6)];

fn law(saturation: f64) -> impl Fn(f64) -> f64 {
    move |e: f64| saturation * (184e9 * e / saturation).tanh() + 1.0e9 * e
}

fn loading(rate: f64) -> Loading {
    Loading { strain_rate: rate, rise_time: 10e-6, duration: 100e-6 }
}

fn shot(rate: f64, saturation: f64, seed: u64) -> GaugeSignals {
    let timing = (0.2e-6, 2500, 40e-6);
    gauge_signals(&Setup::default(), &loading(rate), &law(saturation), timing, (2e-6, seed))
}

/// The record as text: header `names`, cells joined by `sep`, time multiplied by `time_scale`.
fn record_text(s: &GaugeSignals, names: [&str; 3], sep: &str, time_scale: f64) -> String {
    let mut text = names.join(sep) + "\n";
    for i in 0..s.time.len() {
        let cells = [s.time[i] * time_scale, s.incident[i], s.transmitted[i]];
        text += &cells.map(|c| format!("{c:e}")).join(sep);
        text.push('\n');
    }
    text
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Column `name` of `frame` as numbers.
fn numbers(frame: &DataFrame, name: &str) -> Vec<f64> {
    frame.column(name).unwrap().f64().unwrap().into_no_null_iter().collect()
}

#[test]
fn a_campaign_of_three_shots_recovers_each_known_curve() {
    let dir = scratch("three");
    let shots = dir.join("shots");
    std::fs::create_dir_all(&shots).unwrap();
    for (k, (name, rate, saturation)) in SHOTS.iter().enumerate() {
        let text = record_text(
            &shot(*rate, *saturation, k as u64 + 1),
            ["time_s", "incident", "transmitted"],
            ",",
            1.0,
        );
        std::fs::write(shots.join(format!("{name}.csv")), text).unwrap();
    }
    std::fs::write(shots.join("notes.md"), "not a record").unwrap();
    let out = dir.join("out");
    let (code, text) = analyze(&[s(&shots), "-o", s(&out)]);
    assert_eq!(code, 0, "{text}");
    for file in ["stress_strain.csv", "summary.csv", "summary.parquet", "overlay.png"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let file = std::fs::File::open(out.join("stress_strain.parquet")).unwrap();
    let curves = ParquetReader::new(file).finish().unwrap();
    let csv_rows = std::fs::read_to_string(out.join("stress_strain.csv")).unwrap().lines().count();
    assert_eq!(curves.height() + 1, csv_rows);
    let file = std::fs::File::open(out.join("summary.parquet")).unwrap();
    let summary = ParquetReader::new(file).finish().unwrap();
    assert_eq!(summary.height(), 3);
    let tests: Vec<String> =
        curves.column("test").unwrap().str().unwrap().iter().flatten().map(String::from).collect();
    let (strain, stress) = (numbers(&curves, "strain_eng"), numbers(&curves, "stress_eng_Pa"));
    let rates = numbers(&summary, "strain_rate_plateau_1_s");
    for (k, (name, rate, saturation)) in SHOTS.iter().enumerate() {
        assert!(out.join("records").join(format!("{name}.png")).is_file());
        let rows: Vec<usize> = (0..tests.len()).filter(|&i| tests[i] == *name).collect();
        let l = loading(*rate);
        let (lo, hi) = (l.strain(l.rise_time), l.strain(l.duration - 15e-6));
        let peak = law(*saturation)(l.strain(l.duration));
        let worst = rows
            .iter()
            .filter(|&&i| strain[i] > lo && strain[i] < hi)
            .map(|&i| (stress[i] - law(*saturation)(strain[i])).abs() / peak)
            .fold(0.0_f64, f64::max);
        println!(
            "{name}: plateau stress error {:.2} % of the peak, plateau rate {:.1} 1/s",
            worst * 100.0,
            rates[k]
        );
        // Noise of 2e-6 strain: within 1 % of the peak as for one record (signal_cli).
        assert!(rows.len() > 400 && worst < 0.01, "{name}: {} rows, {worst}", rows.len());
        // The plateau (mean force ≥ half its peak) includes part of the ramps: below the rate,
        // within 10 %, and in the order of the shots.
        assert!(rates[k] < *rate && rates[k] > 0.9 * rate, "{name}: {}", rates[k]);
    }
    // A glob picks the matching records only.
    let pattern = format!("{}/shot_[ab].csv", s(&shots));
    let (code, text) = analyze(&[&pattern, "-o", s(&dir.join("glob"))]);
    assert_eq!(code, 0, "{text}");
    let file = std::fs::File::open(dir.join("glob").join("summary.parquet")).unwrap();
    let summary = ParquetReader::new(file).finish().unwrap();
    let names: Vec<&str> =
        summary.column("test").unwrap().str().unwrap().iter().flatten().collect();
    assert_eq!(names, ["shot_a", "shot_b"]);
}

#[test]
fn oscilloscope_text_in_microseconds_with_named_columns_gives_the_same_curve() {
    let dir = scratch("formats");
    let record = shot(2500.0, 700e6, 3);
    let csv = dir.join("shot.csv");
    std::fs::write(&csv, record_text(&record, ["time_s", "incident", "transmitted"], ",", 1.0))
        .unwrap();
    let (code, text) = analyze(&[s(&csv), "-o", s(&dir.join("csv"))]);
    assert_eq!(code, 0, "{text}");
    let reference = std::fs::read_to_string(dir.join("csv/stress_strain.csv")).unwrap();
    let reference = Table::parse(&reference).unwrap();
    for (name, sep, delimiter) in [
        ("scope.txt", "   ", "whitespace"),
        ("scope.csv", ";", "semicolon"),
        ("scope.tsv", "\t", "tab"),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, record_text(&record, ["t_us", "CH1", "CH2"], sep, 1e6)).unwrap();
        let out = dir.join(format!("out_{delimiter}"));
        let args = [s(&path), "-o", s(&out), "--delimiter", delimiter, "--time-unit", "us"];
        let columns = ["--time", "t_us", "--incident", "CH1", "--transmitted", "CH2"];
        let (code, text) = analyze(&[&args[..], &columns[..]].concat());
        assert_eq!(code, 0, "{delimiter}: {text}");
        let table =
            Table::parse(&std::fs::read_to_string(out.join("stress_strain.csv")).unwrap()).unwrap();
        let (a, b) =
            (table.column("stress_eng_Pa").unwrap(), reference.column("stress_eng_Pa").unwrap());
        assert_eq!(a.len(), b.len(), "{delimiter}");
        // Times in µs carry one more rounding (t · 1e6 · 1e-6): the same curve to 1e-9.
        let worst = a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(worst < 1e-9 * 1e9, "{delimiter}: {worst}");
    }
}

#[test]
fn bad_campaigns_formats_and_setups_exit_with_2_and_say_why() {
    let dir = scratch("bad");
    let good = dir.join("good.csv");
    std::fs::write(
        &good,
        record_text(&shot(2500.0, 700e6, 4), ["time_s", "incident", "transmitted"], ",", 1.0),
    )
    .unwrap();
    let out = s(&dir.join("out")).to_string();
    let expect = |args: &[&str], needle: &str| {
        let (code, text) = analyze(args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(needle), "{args:?}: {text}");
    };
    expect(&[s(&good), "-o", &out, "--delimiter", "colon"], "invalid value 'colon'");
    expect(&[s(&good), "-o", &out, "--time-unit", "ns"], "invalid value 'ns'");
    expect(&[s(&good), "-o", &out, "--incident", "CH9"], "missing column `CH9`");
    expect(&[s(&good), "-o", &out, "--delimiter", "semicolon"], "is not a number");
    // A campaign with one bad record: the file is named, nothing is written.
    let shots = dir.join("shots");
    std::fs::create_dir_all(&shots).unwrap();
    std::fs::copy(&good, shots.join("one.csv")).unwrap();
    std::fs::write(shots.join("two.csv"), "time_s,incident,transmitted\n0,0,0\n1e-7,0,oops\n")
        .unwrap();
    let campaign_out = dir.join("campaign");
    expect(&[s(&shots), "-o", s(&campaign_out)], "two.csv: line 3, column `transmitted`");
    assert!(!campaign_out.join("summary.csv").exists());
    // Two records with one test name.
    std::fs::remove_file(shots.join("two.csv")).unwrap();
    std::fs::copy(&good, shots.join("one.txt")).unwrap();
    expect(&[s(&shots), "-o", &out], "the same test name `one`");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    expect(&[s(&empty), "-o", &out], "no records");
    expect(&[&format!("{}/nothing_*.csv", s(&dir)), "-o", &out], "no records");
    // Setup keys of this issue: the key, the value and the allowed range or choices.
    for (toml, needle) in [
        ("[bars]\npoisson_ratio = 0.6\n", "bars.poisson_ratio = 0.6: must be > 0 and < 0.5"),
        ("[filter]\ndispersion = \"pochhammer\"\n", "unknown variant `pochhammer`"),
        ("[pulse]\nalign = \"guess\"\n", "unknown variant `guess`"),
        ("[pulse]\nincident_start = 2.0\n", "pulse.incident_start = 2e0 s lies outside the record"),
        (
            "[pulse]\nincident_start = 5e-5\nincident_end = 4e-5\n",
            "must be after pulse.incident_start",
        ),
    ] {
        let setup = dir.join("setup.toml");
        std::fs::write(&setup, toml).unwrap();
        expect(&[s(&good), "--setup", s(&setup), "-o", &out], needle);
    }
}
