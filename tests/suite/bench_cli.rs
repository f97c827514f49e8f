//! `shpb-study bench`: report layout (thread count, point count of the preset, phase shares
//! summing to 100 %, the throughput as the last line) and exit codes for bad input.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_shpb-study")).arg("bench").args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

#[test]
fn reports_threads_points_phases_and_throughput_last() {
    let args = ["--mesh", "B3", "--grid", "G3", "--steps", "3", "--warmup-time", "2e-7"];
    let (code, out, err) = run(&[&args[..], &["--threads", "1"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(out.lines().any(|l| l == "threads: 1"), "{out}");
    // B3: n = 10, m = 2, L = 15 → 15 · (100 + 80) = 2700 elements (Table 2)
    assert!(out.lines().any(|l| l.starts_with("material points: 2700 ")), "{out}");
    let phases =
        ["contact", "particle_to_grid", "grid_solution", "grid_to_particle", "stress_update"];
    let share: f64 = out
        .lines()
        .filter(|l| phases.iter().any(|p| l.split_whitespace().next() == Some(p)))
        .map(|l| l.split_whitespace().nth(2).unwrap().parse::<f64>().unwrap())
        .sum();
    // five shares printed to 0.1 % each
    assert!((share - 100.0).abs() <= 0.3, "phase shares sum to {share} %\n{out}");
    let last = out.lines().last().unwrap();
    let n: f64 = last
        .strip_prefix("throughput: ")
        .and_then(|r| r.strip_suffix(" particle-steps/s"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("last line `{last}`"));
    assert!(n > 0.0 && n.is_finite());
}

#[test]
fn bad_input_exits_with_2() {
    for bad in [
        &["--threads", "0"][..],
        &["--mesh", "B9"],
        &["--grid", "G9"],
        &["--warmup-time", "-1"],
        &["--friction", "-0.1"],
        &["--steps", "0"],
    ] {
        let (code, _, err) = run(bad);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert!(!err.is_empty(), "{bad:?} says why");
    }
    // A material file that is missing or holds a bad law or value: exit 2, naming the key.
    let dir = crate::common::scratch("material");
    let law = dir.join("law.toml");
    std::fs::write(&law, "[material]\nrate_law = \"fast\"\n").unwrap();
    let value = dir.join("value.toml");
    std::fs::write(&value, "[material]\nrate_sensitivity = -0.1\n").unwrap();
    let missing = dir.join("missing.toml");
    for (file, expected) in
        [(&law, "rate_law"), (&value, "rate_sensitivity"), (&missing, "missing.toml")]
    {
        let (code, _, err) = run(&["--material", file.to_str().unwrap()]);
        assert_eq!(code, 2, "{file:?}: {err}");
        assert!(err.contains(expected), "{file:?}: {err}");
    }
}
