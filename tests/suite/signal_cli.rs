//! `shpb-study analyze` end to end: writes the documented columns, and bad input exits with 2.

use std::path::Path;
use std::process::Command;

use crate::common::scratch;
use shpb_study::signal::synthetic::{gauge_signals, Loading};
use shpb_study::signal::{Setup, Table};

fn write_signals(path: &Path) {
    let loading = Loading { strain_rate: 2000.0, rise_time: 10e-6, duration: 100e-6 };
    let law = |e: f64| 700e6 * (184e9 * e / 700e6).tanh();
    let s = gauge_signals(&Setup::default(), &loading, &law, (0.2e-6, 2500, 40e-6), (2e-6, 1));
    let mut text = String::from("time_s,incident,transmitted\n");
    for i in 0..s.time.len() {
        text += &format!("{:e},{:e},{:e}\n", s.time[i], s.incident[i], s.transmitted[i]);
    }
    std::fs::write(path, text).unwrap();
}

/// Run `shpb-study analyze ARGS`: the exit code and stdout + stderr.
pub fn analyze(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shpb-study")).arg("analyze").args(args).output();
    let out = out.unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

#[test]
fn writes_stress_strain_csv_with_units_in_the_names() {
    let dir = scratch("ok");
    let signals = dir.join("signals.csv");
    write_signals(&signals);
    let out = dir.join("out");
    let (code, text) = analyze(&[signals.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    let table =
        Table::parse(&std::fs::read_to_string(out.join("stress_strain.csv")).unwrap()).unwrap();
    for name in ["time_s", "strain_rate_1_s", "strain_eng", "stress_eng_Pa", "strain_true"] {
        assert!(table.has(name), "{name}");
    }
    let stress = table.column("stress_eng_Pa").unwrap();
    let peak = stress.iter().fold(0.0_f64, |m, s| m.max(*s));
    // The known law saturates at 700 MPa (tanh); noise 2e-6 strain is ~0.5 % of the pulse.
    assert!((peak / 700e6 - 1.0).abs() < 0.01, "peak {peak}");
    assert!(table.column("force_back_N").unwrap().len() == table.len());
}

#[test]
fn bad_input_exits_with_2_and_says_why() {
    let dir = scratch("bad");
    let missing = dir.join("missing.csv");
    std::fs::write(&missing, "time_s,incident\n0,0\n").unwrap();
    let (code, text) = analyze(&[missing.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(text.contains("missing column `transmitted`"), "{text}");
    let cell = dir.join("cell.csv");
    std::fs::write(&cell, "time_s,incident,transmitted\n0,0,0\n1e-7,0,x\n").unwrap();
    let (code, text) = analyze(&[cell.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(text.contains("line 3") && text.contains("`x` is not a number"), "{text}");
    let (code, text) = analyze(&[dir.join("nothing.csv").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(text.contains("cannot read"), "{text}");
}

#[test]
fn a_labs_processed_record_of_the_waves_is_analysed_with_waves() {
    // The three waves at the faces as a lab keeps them: an unnamed index column, time in ms,
    // headers with spaces and capitals, a column of the lab's own curve, cut inside the pulse
    // (from 20 µs after its front). From the 1D wave relations (Eq. 8): ε_R = ε̇ l0 / (2 c0),
    // ε_T = −σ A0 / (E A), ε_I = ε_T − ε_R. The analysis must give back σ(t) and, as the
    // record is its own window, the strain gained from its first sample on.
    let loading = Loading { strain_rate: 2300.0, rise_time: 10e-6, duration: 100e-6 };
    let law = |e: f64| 500e6 + 1e9 * e;
    let setup_text = "[bars]\nyoungs_modulus = 200e9\nwave_speed = 4953.0\ndiameter = 9.5e-3\n\
                      [specimen]\ndiameter = 6.4e-3\nlength = 6.4e-3\n";
    let setup = Setup::from_toml(setup_text).unwrap();
    let (c0, e_a) = (setup.wave_speed(), setup.bars.youngs_modulus * setup.bar_area());
    let (l0, a0) = (setup.specimen.length, setup.specimen_area());
    let (cut, dt) = (20e-6, 0.1e-6);
    let mut text = String::from(",Time (ms),Incident,Reflected,Transmitted,True Stress 1W\n");
    let samples = ((loading.duration - cut) / dt) as usize;
    for k in 0..samples {
        let tau = cut + k as f64 * dt;
        let reflected = loading.rate(tau) * l0 / (2.0 * c0);
        let transmitted = -loading.stress(tau, &law) * a0 / e_a;
        let incident = transmitted - reflected;
        text += &format!("{k},{:e},{incident:e},{reflected:e},{transmitted:e},0\n", tau * 1e3);
    }
    let dir = scratch("waves");
    let (record, setup_file, out) = (dir.join("lab.csv"), dir.join("setup.toml"), dir.join("out"));
    std::fs::write(&record, text).unwrap();
    std::fs::write(&setup_file, setup_text).unwrap();
    let (code, output) = analyze(&[
        record.to_str().unwrap(),
        "--waves",
        "--time",
        "Time (ms)",
        "--time-unit",
        "ms",
        "--setup",
        setup_file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{output}");
    let table =
        Table::parse(&std::fs::read_to_string(out.join("stress_strain.csv")).unwrap()).unwrap();
    let (time, strain, stress) = (
        table.column("time_s").unwrap(),
        table.column("strain_eng").unwrap(),
        table.column("stress_eng_Pa").unwrap(),
    );
    assert!(
        time.len() + 5 >= samples,
        "the whole record is the window: {} of {samples}",
        time.len()
    );
    let peak = law(loading.strain(loading.duration));
    let (mut worst_stress, mut worst_strain) = (0.0_f64, 0.0_f64);
    for i in 0..time.len() {
        let tau = cut + time[i];
        if tau > loading.duration - loading.rise_time {
            break;
        }
        worst_stress = worst_stress.max((stress[i] - loading.stress(tau, &law)).abs() / peak);
        let gained = loading.strain(tau) - loading.strain(cut);
        worst_strain =
            worst_strain.max((strain[i] - gained).abs() / loading.strain(loading.duration));
    }
    println!("lab record: worst stress error {worst_stress:.2e} of the peak, strain {worst_strain:.2e} of the final");
    // Measured: 2.5e-4 of the peak in stress (the filter at the ramps), 5.4e-7 in strain.
    assert!(worst_stress < 3e-3 && worst_strain < 1e-5, "{worst_stress} {worst_strain}");
    // Without --waves the same file is not a pair of gauge records.
    let (code, output) =
        analyze(&[record.to_str().unwrap(), "--time-unit", "ms", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{output}");
    assert!(output.contains("missing column `time_s`"), "{output}");
}

#[test]
fn bad_wave_records_exit_with_2_naming_the_line_or_the_key() {
    let dir = scratch("bad_waves");
    let out = dir.join("out");
    let mut text = String::from("time_s,incident,reflected,transmitted\n");
    for k in 0..200 {
        let t = if k < 100 { k as f64 * 1e-7 } else { (k + 50) as f64 * 1e-7 };
        text += &format!("{t:e},-1e-4,5e-5,-5e-5\n");
    }
    let gap = dir.join("gap.csv");
    std::fs::write(&gap, &text).unwrap();
    let (code, output) = analyze(&[gap.to_str().unwrap(), "--waves", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{output}");
    assert!(
        output.contains("gap.csv: line 102") && output.contains("twice the record's mean step"),
        "{output}"
    );
    let micro = dir.join("micro.csv");
    std::fs::write(&micro, text.replace("-1e-4,", "-100,")).unwrap();
    let (code, output) =
        analyze(&[micro.to_str().unwrap(), "--waves", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{output}");
    assert!(output.contains("incident") && output.contains("microstrain"), "{output}");
    let setup = dir.join("setup.toml");
    std::fs::write(&setup, "[filter]\ndispersion = \"bancroft\"\n").unwrap();
    let uniform = dir.join("uniform.csv");
    let rows: String =
        (0..200).map(|k| format!("{:e},-1e-4,5e-5,-5e-5\n", k as f64 * 1e-7)).collect();
    std::fs::write(&uniform, format!("time_s,incident,reflected,transmitted\n{rows}")).unwrap();
    let (code, output) = analyze(&[
        uniform.to_str().unwrap(),
        "--waves",
        "--setup",
        setup.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{output}");
    assert!(output.contains("filter.dispersion places pulses between the gauges"), "{output}");
    let (code, output) =
        analyze(&[gap.to_str().unwrap(), "--reflected", "R", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "--reflected needs --waves: {output}");
}
