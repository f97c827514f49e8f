//! `shpb-study curve`: output columns, exit codes, and errors that name file, line and key.

use std::process::Command;

fn curve(args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_shpb-study")).arg("curve").args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

fn temp(name: &str, contents: &str) -> std::path::PathBuf {
    let path = crate::common::scratch(name).join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn writes_the_documented_columns() {
    let mat = temp("m.toml", "[material]\nyield_stress = 7.0e8\n");
    let out = temp("c.csv", "");
    let (code, _, err) = curve(&[
        "--material",
        mat.to_str().unwrap(),
        "--to",
        "0.1",
        "--points",
        "11",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<_> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "strain_eng,stress_eng_Pa,strain_true,stress_true_Pa,plastic_strain,temperature_K"
    );
    assert_eq!(lines.len(), 12);
    let last: Vec<f64> = lines[11].split(',').map(|v| v.parse().unwrap()).collect();
    assert!((last[0] - 0.1).abs() < 1e-15 && (last[2] - (1.0f64 / 0.9).ln()).abs() < 1e-15);
    // Beyond yield the true stress exceeds the yield stress of the file, 7e8 Pa.
    assert!(last[3] > 7.0e8 && last[4] > 0.0);
}

#[test]
fn bad_files_and_options_exit_2_with_file_line_key() {
    let out = temp("x.csv", "");
    let out = out.to_str().unwrap();
    for (contents, line, key) in [
        ("[material]\nyield_stress = 7e8\nyoungs_modulu = 1\n", "line 3", "youngs_modulu"),
        ("[material]\nyield_stress = \"abc\"\n", "line 2", "yield_stress"),
        ("[material]\n\npoisson_ratio = 0.7\n", "line 3", "poisson_ratio"),
    ] {
        let mat = temp("bad.toml", contents);
        let (code, _, err) = curve(&["--material", mat.to_str().unwrap(), "-o", out]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("bad.toml") && err.contains(line) && err.contains(key), "{err}");
    }
    assert_eq!(curve(&["--to", "1.5", "-o", out]).0, 2);
    assert_eq!(curve(&["--points", "1", "-o", out]).0, 2);
    assert_eq!(curve(&["--material", "/nonexistent/m.toml", "-o", out]).0, 2);
}

#[test]
fn rate_and_thermal_keys_and_flags_refuse_bad_values_with_exit_2() {
    let out = temp("r.csv", "");
    let out = out.to_str().unwrap();
    // Each new [material] key out of its range, or an unknown law: the error names the file,
    // the line, the key and (for a value) the allowed range.
    for (contents, line, key, range) in [
        ("[material]\nrate_law = \"fast\"\n", "line 2", "rate_law", "johnson_cook"),
        ("[material]\nthermal_law = \"arrhenius\"\n", "line 2", "thermal_law", "johnson_cook"),
        ("[material]\nhardening = \"voce\"\n", "line 2", "hardening", "eq10"),
        ("[material]\nrate_sensitivity = -0.1\n", "line 2", "rate_sensitivity", "0 <= C <= 1"),
        ("[material]\nreference_strain_rate = 0.0\n", "line 2", "reference_strain_rate", "> 0 1/s"),
        ("[material]\ncowper_symonds_rate = -4.0\n", "line 2", "cowper_symonds_rate", "> 0 1/s"),
        ("[material]\ncowper_symonds_exponent = 0.0\n", "line 2", "cowper_symonds_exponent", "> 0"),
        (
            "[material]\nthermal_softening_exponent = -1.0\n",
            "line 2",
            "thermal_softening_exponent",
            "> 0",
        ),
        ("[material]\npower_law_exponent = 1.5\n", "line 2", "power_law_exponent", "0 < n <= 1"),
        ("[material]\npower_law_modulus = -1e6\n", "line 2", "power_law_modulus", ">= 0 Pa"),
        ("[material]\nreference_temperature = -3.0\n", "line 2", "reference_temperature", "> 0 K"),
        ("[material]\ninitial_temperature = 0.0\n", "line 2", "initial_temperature", "> 0 K"),
        (
            "[material]\n\nmelting_temperature = 500.0\n",
            "line 3",
            "melting_temperature",
            "> reference_temperature",
        ),
        ("[material]\nspecific_heat = 0.0\n", "line 2", "specific_heat", "> 0 J/(kg K)"),
        ("[material]\ntaylor_quinney = 1.5\n", "line 2", "taylor_quinney", "0 <= β <= 1"),
        ("[material]\nspecific_heat = \"460\"\n", "line 2", "specific_heat", "f64"),
    ] {
        let mat = temp("rate.toml", contents);
        let (code, _, err) = curve(&["--material", mat.to_str().unwrap(), "-o", out]);
        assert_eq!(code, 2, "{contents}: {err}");
        for part in ["rate.toml", line, key, range] {
            assert!(err.contains(part), "{contents}: `{part}` missing in {err}");
        }
    }
    // The flags: a rate law needs --strain-rate; rate and temperature must be finite and
    // positive, the temperature below melting.
    let jc = temp("jc.toml", "[material]\nrate_law = \"johnson_cook\"\n");
    let jc = jc.to_str().unwrap();
    for (args, expected) in [
        (vec!["--material", jc], "--strain-rate"),
        (vec!["--material", jc, "--strain-rate", "0"], "--strain-rate 0"),
        (vec!["--strain-rate=-5"], "--strain-rate -5"),
        (vec!["--strain-rate", "inf"], "--strain-rate inf"),
        (vec!["--strain-rate", "NaN"], "--strain-rate NaN"),
        (vec!["--temperature=-1"], "--temperature -1"),
        (vec!["--temperature", "2000"], "melting_temperature"),
        (vec!["--strain-rate", "fast"], "invalid value"),
    ] {
        let (code, _, err) = curve(&[&args[..], &["-o", out]].concat());
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn strain_rate_and_temperature_drive_the_rate_law() {
    // With the rate law the stress rises with the rate, falls with the temperature, and the
    // temperature column rises from --temperature.
    let mat = temp(
        "law.toml",
        "[material]\nrate_law = \"johnson_cook\"\nreference_strain_rate = 1.0\nthermal_law = \"johnson_cook\"\nreference_temperature = 293.15\n",
    );
    let run = |rate: &str, temperature: &str| -> Vec<f64> {
        let out = temp(&format!("c{rate}_{temperature}.csv"), "");
        let args = ["--material", mat.to_str().unwrap(), "--to", "0.2", "--points", "3"];
        let flags =
            ["--strain-rate", rate, "--temperature", temperature, "-o", out.to_str().unwrap()];
        let (code, _, err) = curve(&[&args[..], &flags].concat());
        assert_eq!(code, 0, "{err}");
        let csv = std::fs::read_to_string(&out).unwrap();
        csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect()
    };
    let (slow, fast, hot) = (run("1", "293.15"), run("1e4", "293.15"), run("1", "673.15"));
    // Johnson–Cook C = 0.014: 1 + C ln(1e4) = 1.129 at the same state (the heating differs).
    assert!(fast[3] / slow[3] > 1.08 && fast[3] / slow[3] < 1.15, "{} vs {}", fast[3], slow[3]);
    assert!(hot[3] < 0.8 * slow[3], "{} vs {}", hot[3], slow[3]);
    assert!(slow[5] > 293.15 + 20.0 && hot[5] > 673.15 + 10.0, "{} {}", slow[5], hot[5]);
}
