//! Hostile but realistic input: every bad value, file or flag makes the CLI exit with
//! code 2 within seconds, without a panic or a signal, and its message names the key (or file
//! and line) and the offending value. The limits come from `src/limits.rs` / docs/limits.md.
//!
//! Table-driven: each entry is (description, command line, files to write, expected
//! substrings). `{dir}` in arguments, file contents and expectations stands for the entry's
//! scratch folder. Self-contained, so it can become a module of a single test binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a bad input may take to be refused.
const TIMEOUT: Duration = Duration::from_secs(10);

/// One hostile input.
struct Hostile {
    what: &'static str,
    args: Vec<String>,
    files: Vec<(&'static str, String)>,
    expect: Vec<String>,
}

/// An entry: `args` and `expect` are whitespace-free pieces, `files` (name, contents).
fn h(
    what: &'static str,
    args: &[&str],
    files: &[(&'static str, &str)],
    expect: &[&str],
) -> Hostile {
    Hostile {
        what,
        args: args.iter().map(|a| a.to_string()).collect(),
        files: files.iter().map(|(n, t)| (*n, t.to_string())).collect(),
        expect: expect.iter().map(|e| e.to_string()).collect(),
    }
}

/// `run {dir}/case.toml -o {dir}/out` on a small fast case (B0, G1, 2 µs) with the lines of
/// `toml` appended; a section `toml` gives replaces that of the small case.
fn run_case(what: &'static str, toml: &str, expect: &[&str]) -> Hostile {
    let mut text = String::from("name = \"hostile\"\n");
    for (section, line) in [
        ("[specimen]", "mesh = \"B0\""),
        ("[grid]", "preset = \"G1\""),
        ("[loading]", "end_time = 2e-6"),
    ] {
        if !toml.contains(section) {
            text += &format!("{section}\n{line}\n");
        }
    }
    text += toml;
    Hostile {
        what,
        args: ["run", "{dir}/case.toml", "-o", "{dir}/out"].map(String::from).to_vec(),
        files: vec![("case.toml", text)],
        expect: expect.iter().map(|e| e.to_string()).collect(),
    }
}

/// A fresh scratch folder for entry `index` of `group`.
fn scratch(group: &str, index: usize) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("shpb_hostile_{}_{group}_{index}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Run every entry; collect what went wrong, and fail once with all of it.
fn check_all(group: &str, entries: Vec<Hostile>) {
    let mut failures = Vec::new();
    for (index, entry) in entries.iter().enumerate() {
        if let Err(message) = check(group, index, entry) {
            failures.push(format!("[{group} #{index}] {}: {message}", entry.what));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} failed:\n{}",
        failures.len(),
        entries.len(),
        failures.join("\n\n")
    );
}

/// Run one entry: exit code 2, no panic, no signal, within [`TIMEOUT`], every expected piece
/// in stderr.
fn check(group: &str, index: usize, entry: &Hostile) -> Result<(), String> {
    let dir = scratch(group, index);
    let fill = |s: &str| s.replace("{dir}", &dir.display().to_string());
    for (name, text) in &entry.files {
        std::fs::write(dir.join(name), fill(text)).map_err(|e| format!("writing {name}: {e}"))?;
    }
    let args: Vec<String> = entry.args.iter().map(|a| fill(a)).collect();
    let (code, stderr, elapsed) = run_cli(&args, &dir)?;
    let shown =
        format!("`shpb-study {}` (exit {code:?}, {elapsed:.2?}):\n{stderr}", args.join(" "));
    if stderr.contains("panicked") {
        return Err(format!("panicked: {shown}"));
    }
    match code {
        Some(2) => {}
        Some(c) => return Err(format!("exit code {c}, expected 2: {shown}")),
        None => return Err(format!("killed by a signal: {shown}")),
    }
    let missing: Vec<String> =
        entry.expect.iter().map(|e| fill(e)).filter(|e| !stderr.contains(e.as_str())).collect();
    if !missing.is_empty() {
        return Err(format!("message lacks {missing:?}: {shown}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// Run the CLI with `args`, output captured in files in `dir` (no pipe can fill up); kill it
/// after [`TIMEOUT`]. Returns the exit code (`None` after a signal), stderr and the time taken.
fn run_cli(args: &[String], dir: &Path) -> Result<(Option<i32>, String, Duration), String> {
    let file = |name: &str| std::fs::File::create(dir.join(name)).map_err(|e| e.to_string());
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shpb-study"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(file("stdout.txt")?)
        .stderr(file("stderr.txt")?)
        .spawn()
        .map_err(|e| format!("cannot start the CLI: {e}"))?;
    let status = loop {
        match child.try_wait().map_err(|e| e.to_string())? {
            Some(status) => break status,
            None if start.elapsed() > TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("still running after {TIMEOUT:?}: killed (a silent hang)"));
            }
            None => std::thread::sleep(Duration::from_millis(10)),
        }
    };
    let elapsed = start.elapsed();
    let stderr = std::fs::read_to_string(dir.join("stderr.txt")).unwrap_or_default();
    Ok((status.code(), stderr, elapsed))
}

/// A Gmsh 4.1 file with one hexahedron, the unit cube scaled by `size` (m).
fn one_hex_msh(size: f64) -> String {
    let mut text = String::from("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n");
    for tag in 1..=8 {
        text += &format!("{tag}\n");
    }
    let corners =
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
    for c in corners {
        text += &format!("{} {} {}\n", c[0] as f64 * size, c[1] as f64 * size, c[2] as f64 * size);
    }
    text + "$EndNodes\n$Elements\n1 1 1 1\n3 1 5 1\n1 1 2 3 4 5 6 7 8\n$EndElements\n"
}

/// Gauge records `time_s,incident,transmitted` of `n` samples 0.2 µs apart: a compressive
/// trapezoid of peak `amplitude` on the incident gauge from sample n/10, quiet otherwise.
fn signals(n: usize, amplitude: f64) -> String {
    let mut text = String::from("time_s,incident,transmitted\n");
    for i in 0..n {
        let x = i as f64 / n as f64;
        let pulse = if (0.1..0.3).contains(&x) { -amplitude } else { 0.0 };
        text += &format!("{:e},{:e},{:e}\n", i as f64 * 2e-7, pulse, 0.1 * pulse);
    }
    text
}

/// A curve file `header` with rows (strain, stress) from `rows`.
fn curve(header: &str, rows: &[(f64, f64)]) -> String {
    let mut text = format!("{header}\n");
    for (e, s) in rows {
        text += &format!("{e},{s}\n");
    }
    text
}

/// Ten points of a plausible curve: strain 0.01..0.1 (1..10 if `percent`), stress 600..690
/// times `stress_scale`.
fn ten_points(percent: bool, stress_scale: f64) -> Vec<(f64, f64)> {
    let strain = |i: usize| if percent { i as f64 } else { i as f64 / 100.0 };
    (1..=10).map(|i| (strain(i), (590.0 + 10.0 * i as f64) * stress_scale)).collect()
}

#[test]
fn bad_case_values_are_refused_with_key_value_and_range() {
    let mut entries = vec![
        run_case("friction 11", "[contact]\nfriction = 11.0\n", &["case.toml, line 9", "contact.friction", "11", "<= 2"]),
        run_case("friction 1e6", "[contact]\nfriction = 1e6\n", &["contact.friction", "1e6", "<= 2"]),
        run_case("negative friction", "[contact]\nfriction = -0.1\n", &["contact.friction", "-0.1", ">= 0"]),
        run_case("NaN friction", "[contact]\nfriction = nan\n", &["contact.friction", "NaN"]),
        run_case("snapshots 1e12", "[output]\nsnapshots = 1000000000000\n", &["output.snapshots", "1000000000000", "10000"]),
        run_case("negative snapshots", "[output]\nsnapshots = -1\n", &["case.toml", "line 9", "snapshots"]),
        run_case("spacing 1e-7", "[grid]\nspacing = [1e-7, 1e-7, 1e-7]\n", &["case.toml, line 7", "grid.spacing.dx", "1e-7", "1e-6"]),
        run_case("spacing 2e-6: 3e10 grid nodes", "[grid]\nspacing = [2e-6, 2e-6, 2e-6]\n", &["grid.spacing", "2e-6", "grid nodes", "2e7"]),
        run_case("1 m specimen on G4", "[specimen]\ndiameter = 1.0\nheight = 1.0\n[grid]\npreset = \"G4\"\n", &["grid nodes", "2e7"]),
        run_case("spacing coarser than the specimen", "[grid]\nspacing = [1.0, 1e-3, 1e-3]\n", &["grid.spacing.dx", "must be <= the extent"]),
        run_case("zero spacing", "[grid]\nspacing = [0.0, 1e-3, 1e-3]\n", &["grid.spacing.dx", "= 0"]),
        run_case("unknown grid preset", "[grid]\npreset = \"G9\"\n", &["grid.preset", "G9"]),
        run_case("E = 1e300", "[material]\nyoungs_modulus = 1e300\n", &["case.toml, line 9", "material.youngs_modulus", "1e300", "1e13"]),
        run_case("E = 1e-300", "[material]\nyoungs_modulus = 1e-300\n", &["material.youngs_modulus", "1e-300", "1e6"]),
        run_case("E in GPa", "[material]\nyoungs_modulus = 184.0\n", &["material.youngs_modulus", "184", "1e6"]),
        run_case("density 1e300", "[material]\ndensity = 1e300\n", &["material.density", "1e300", "3e4"]),
        run_case("density in g/cm³", "[material]\ndensity = 7.85\n", &["material.density", "7.85", "g/cm³"]),
        run_case("yield stress in MPa", "[material]\nyield_stress = 625.95\n", &["material.yield_stress", "625.95", "MPa"]),
        run_case("yield stress above E", "[material]\nyoungs_modulus = 1e9\nyield_stress = 5e9\nsaturation_stress = 6e9\n", &["material.yield_stress", "5e9", "below youngs_modulus"]),
        run_case("Poisson 0.5", "[material]\npoisson_ratio = 0.5\n", &["material.poisson_ratio", "0.5"]),
        run_case("negative Poisson", "[material]\npoisson_ratio = -0.3\n", &["material.poisson_ratio", "-0.3", ">= 0"]),
        run_case("eta 1e9", "[material]\nhardening_exponent = 1e9\n", &["material.hardening_exponent", "1e9", "1e5"]),
        run_case("negative hardening", "[material]\nlinear_hardening = -1.0\n", &["material.linear_hardening", "-1"]),
        run_case("height 1e300", "[specimen]\nheight = 1e300\n", &["specimen.height", "1e300", "<= 1 m"]),
        run_case("diameter in mm", "[specimen]\ndiameter = 4.0\n", &["specimen.diameter", "4", "mm"]),
        run_case("zero height", "[specimen]\nheight = 0.0\n", &["specimen.height", "= 0"]),
        run_case("velocity 1e9", "[loading]\nvelocity = 1e9\n", &["loading.velocity", "1e9", "1e4"]),
        run_case("velocity 0", "[loading]\nvelocity = 0.0\n", &["loading.velocity", "= 0"]),
        run_case("end time 1e300", "[loading]\nend_time = 1e300\n", &["loading.end_time", "1e300"]),
        run_case("negative end time", "[loading]\nend_time = -1.0\n", &["loading.end_time", "-1"]),
        run_case("dt 1e-20", "[time]\ndt = 1e-20\n", &["time.dt", "1e-20", "1e-15"]),
        run_case("dt 1e-13: 2e7 steps", "[time]\ndt = 1e-13\n", &["time.dt", "1e-13", "time steps", "1e7"]),
        run_case("dt longer than the run", "[time]\ndt = 1e-5\n", &["time.dt", "1e-5", "loading.end_time"]),
        run_case("dt not a number", "[time]\ndt = \"fast\"\n", &["case.toml", "line 9", "dt"]),
        run_case("penalty 1e30", "[contact]\npenalty = 1e30\n[time]\ndt = \"auto\"\n", &["contact.penalty", "1e30", "1e16"]),
        run_case("penalty 1e6 × auto", "[contact]\npenalty = 1e14\n[time]\ndt = \"auto\"\n", &["contact.penalty", "1e14", "automatic penalty"]),
        run_case("safety 0", "[time]\nsafety = 0.0\n", &["time.safety", "= 0", "> 0"]),
        run_case("safety 2", "[time]\nsafety = 2.0\n", &["time.safety", "2", "<= 1"]),
        run_case("penalty bound soft", "[contact]\npenalty_bound = \"soft\"\n", &["line 9", "contact.penalty_bound", "\"soft\"", "\"nodal\", \"points\""]),
        run_case("penalty bound grid: a faster wrong answer", "[contact]\npenalty_bound = \"grid\"\n", &["line 9", "contact.penalty_bound = \"grid\" is not accepted", "+16 %", "use \"nodal\"", "specimen.symmetry = \"quarter\""]),
        run_case("penalty bound matched: another model", "[contact]\npenalty_bound = \"matched\"\n", &["line 9", "contact.penalty_bound = \"matched\" is not accepted", "0.5 % accuracy gate", "use \"nodal\""]),
        run_case("history interval 1 s", "[output]\nhistory_interval = 1.0\n", &["output.history_interval", "1", "loading.end_time"]),
        run_case("history interval 1.5e-12 s", "[output]\nhistory_interval = 1.5e-12\n", &["output.history_interval", "1.5e-12", "history rows"]),
        run_case("1 s of simulated time", "[loading]\nend_time = 1.0\n[time]\ndt = \"auto\"\n[output]\nhistory_interval = 1e-3\n", &["time steps", "1e7", "loading.end_time"]),
        run_case("2e11 material-point steps", "[specimen]\nmesh = \"B6\"\n[grid]\npreset = \"G4\"\n[loading]\nend_time = 0.05\n[time]\ndt = 1e-8\n[output]\nhistory_interval = 1e-6\n", &["material-point steps", "1e11", "36556 material points"]),
        run_case("mesh in mm", "[specimen]\nmesh = \"mm.msh\"\n", &["specimen.mesh", "mm.msh", "1000 × too large"]),
        run_case("missing mesh file", "[specimen]\nmesh = \"no_such.msh\"\n", &["no_such.msh"]),
        h("case file is /dev/zero", &["run", "/dev/zero", "-o", "{dir}/out"], &[], &["/dev/zero", "limit"]),
        h("case file missing", &["run", "{dir}/none.toml"], &[], &["{dir}/none.toml"]),
    ];
    for e in &mut entries {
        if e.what == "mesh in mm" {
            e.files.push(("mm.msh", one_hex_msh(4.0)));
        }
    }
    check_all("case", entries);
}

#[test]
fn hostile_mesh_files_and_flags_are_refused_before_allocation() {
    let head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    let nodes_1e19 = format!("{head}$Nodes\n1 10000000000000000000 1 10000000000000000000\n3 1 0 10000000000000000000\n1\n$EndNodes\n");
    let nodes_4e12 = format!(
        "{head}$Nodes\n1 4000000000000 1 4000000000000\n3 1 0 4000000000000\n1\n$EndNodes\n"
    );
    let nodes_5e6 = format!("{head}$Nodes\n1 5000000 1 5000000\n3 1 0 5000000\n1\n$EndNodes\n");
    let block_over_header = format!("{head}$Nodes\n1 2 1 2\n3 1 0 9\n1\n2\n$EndNodes\n");
    let blocks_max = format!("{head}$Nodes\n18446744073709551615 1 1 1\n0 0 0 0\n$EndNodes\n");
    let elements_1e19 = format!("{head}$Nodes\n0 0 0 0\n$EndNodes\n$Elements\n1 10000000000000000000 1 1\n3 1 5 10000000000000000000\n$EndElements\n");
    let elements_block = format!(
        "{head}$Nodes\n0 0 0 0\n$EndNodes\n$Elements\n1 1 1 1\n3 1 5 3000000\n$EndElements\n"
    );
    let beyond_usize = format!("{head}$Nodes\n1 99999999999999999999999 1 1\n$EndNodes\n");
    let entries = vec![
        h(
            "$Nodes claims 1e19 nodes",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &nodes_1e19)],
            &["{dir}/a.msh:5", "10000000000000000000 nodes", "10000000"],
        ),
        h(
            "$Nodes claims 4e12 nodes",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &nodes_4e12)],
            &["{dir}/a.msh:5", "4000000000000 nodes", "at most 10000000"],
        ),
        h(
            "5e6 nodes in a 100-byte file",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &nodes_5e6)],
            &["{dir}/a.msh:5", "5000000 nodes", "rest of the file"],
        ),
        h(
            "node block larger than the header",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &block_over_header)],
            &["{dir}/a.msh:6", "9", "declares 2"],
        ),
        h(
            "2^64-1 node blocks",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &blocks_max)],
            &["{dir}/a.msh:5", "18446744073709551615 node blocks"],
        ),
        h(
            "$Elements claims 1e19",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &elements_1e19)],
            &["{dir}/a.msh:8", "10000000000000000000 elements"],
        ),
        h(
            "element block of 3e6 in a tiny file",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &elements_block)],
            &["{dir}/a.msh:9", "3000000", "declares 1"],
        ),
        h(
            "count beyond 2^64",
            &["mesh", "{dir}/a.msh"],
            &[("a.msh", &beyond_usize)],
            &["{dir}/a.msh:5", "99999999999999999999999"],
        ),
        h(
            "preset diameter 1e300",
            &["mesh", "B0", "--diameter", "1e300"],
            &[],
            &["diameter", "1e300", "<= 1 m"],
        ),
        h("preset height -1", &["mesh", "B0", "--height=-1"], &[], &["height", "-1"]),
        h("preset diameter NaN", &["mesh", "B0", "--diameter", "NaN"], &[], &["diameter", "NaN"]),
    ];
    check_all("mesh", entries);
}

#[test]
fn hostile_signals_and_setups_are_refused_with_line_or_key() {
    let good = signals(2500, 1e-3);
    let mut uneven: Vec<String> = good.lines().map(String::from).collect();
    uneven[51] = format!("{:e},0,0", 50.5 * 2e-7); // sample 50 (file line 52) half a step late
    let uneven = uneven.join("\n") + "\n";
    let mut decreasing: Vec<String> = good.lines().map(String::from).collect();
    decreasing[301] = "0,0,0".into(); // file line 302 jumps back to t = 0
    let decreasing = decreasing.join("\n") + "\n";
    let nan = good.replacen("\n4e-7,0e0,0e0\n", "\n4e-7,NaN,0e0\n", 1);
    let inf = good.replacen("\n4e-7,0e0,0e0\n", "\n4e-7,0e0,inf\n", 1);
    let huge = good.replacen("\n4e-7,0e0,0e0\n", "\n4e-7,1e400,0e0\n", 1);
    let wide = (0..300_000).map(|i| format!("c{i}")).collect::<Vec<_>>().join(",") + "\n";
    let analyze = |what, setup: Option<&str>, signals: &str, expect: &[&str]| {
        let mut args = vec!["analyze", "{dir}/s.csv", "-o", "{dir}/out"];
        let mut files = vec![("s.csv", signals.to_string())];
        if let Some(text) = setup {
            args.extend(["--setup", "{dir}/setup.toml"]);
            files.push(("setup.toml", text.to_string()));
        }
        Hostile {
            what,
            args: args.into_iter().map(String::from).collect(),
            files,
            expect: expect.iter().map(|e| e.to_string()).collect(),
        }
    };
    let entries = vec![
        analyze(
            "window 100001",
            Some("[filter]\nwindow = 100001\n"),
            &good,
            &["setup.toml", "filter.window = 100001", "1001"],
        ),
        analyze(
            "window 2^63-1",
            Some("[filter]\nwindow = 9223372036854775807\n"),
            &good,
            &["setup.toml", "filter.window = 9223372036854775807", "1001"],
        ),
        analyze(
            "window longer than the record",
            Some("[filter]\nwindow = 501\n"),
            &signals(300, 1e-3),
            &["s.csv", "filter.window = 501", "300 samples"],
        ),
        analyze(
            "order 1000",
            Some("[filter]\norder = 1000\nwindow = 1001\n"),
            &good,
            &["setup.toml", "filter.order = 1000", "12"],
        ),
        analyze(
            "microstrain",
            None,
            &signals(2500, 1000.0),
            &["s.csv", "incident", "-1e3", "microstrain", "data row"],
        ),
        analyze("volts read as strain", None, &signals(2500, 1e8), &["s.csv", "incident", "volts"]),
        analyze("uneven time base", None, &uneven, &["s.csv", "line 52", "line 51"]),
        analyze("time jumps back", None, &decreasing, &["s.csv", "line 302", "time_s = 0e0"]),
        analyze("NaN cell", None, &nan, &["s.csv", "line 4", "incident", "not finite"]),
        analyze("inf cell", None, &inf, &["s.csv", "line 4", "transmitted", "not finite"]),
        analyze("1e400 cell", None, &huge, &["s.csv", "line 4", "incident", "not finite"]),
        analyze(
            "semicolons",
            None,
            "time_s;incident;transmitted\n0;0;0\n",
            &["s.csv", "line 1", "separated by commas"],
        ),
        analyze(
            "duplicate column",
            None,
            "time_s,incident,incident,transmitted\n0,0,0,0\n",
            &["s.csv", "`incident` appears twice"],
        ),
        analyze("empty file", None, "", &["s.csv", "empty"]),
        analyze(
            "300 000 columns",
            None,
            &wide,
            &["s.csv", "missing column `time_s`", "(300000 columns)"],
        ),
        analyze(
            "BOM but wrong column",
            None,
            "\u{feff}time_s,incident,transmited\n0,0,0\n",
            &[
                "s.csv",
                "missing column `transmitted`",
                "(the file has: time_s, incident, transmited)",
            ],
        ),
        analyze(
            "bar density in g/cm³",
            Some("[bars]\ndensity = 7.85\n"),
            &good,
            &["setup.toml", "bars.density = 7.85", "g/cm³"],
        ),
        analyze(
            "bar modulus 1e300",
            Some("[bars]\nyoungs_modulus = 1e300\n"),
            &good,
            &["setup.toml", "bars.youngs_modulus = 1e300"],
        ),
        analyze(
            "gauge factor 1e9",
            Some("[gauges]\ngauge_factor = 1e9\nexcitation = 10.0\n"),
            &good,
            &["setup.toml", "gauges.gauge_factor = 1e9"],
        ),
        analyze(
            "threshold 2",
            Some("[pulse]\nthreshold = 2.0\n"),
            &good,
            &["setup.toml", "pulse.threshold = 2"],
        ),
        analyze(
            "specimen length in mm",
            Some("[specimen]\nlength = 4.0\n"),
            &good,
            &["setup.toml", "specimen.length = 4", "mm"],
        ),
    ];
    check_all("signals", entries);
}

#[test]
fn hostile_curves_and_flags_are_refused_with_hints() {
    let calibrate = |what, text: String, extra: &[&'static str], expect: &[&str]| {
        let mut args = vec!["calibrate", "{dir}/c.csv", "-o", "{dir}/out"];
        args.extend(extra);
        Hostile {
            what,
            args: args.into_iter().map(String::from).collect(),
            files: vec![("c.csv", text), ("m.toml", "[material]\ndensity = 1e300\n".into())],
            expect: expect.iter().map(|e| e.to_string()).collect(),
        }
    };
    let mpa = ten_points(false, 1.0);
    let long_curve: Vec<(f64, f64)> =
        (1..=200_000).map(|i| (i as f64 * 1e-6, 600.0 + i as f64 * 1e-3)).collect();
    let mut nan = curve("strain,stress_MPa", &mpa);
    nan = nan.replacen("0.03,620", "0.03,NaN", 1);
    let both_stress = "strain,stress_Pa,stress_MPa\n0.01,6e8,600\n0.02,6.1e8,610\n".to_string();
    let both_strain =
        "strain,strain_true,stress_true_Pa\n0.01,0.01,6e8\n0.02,0.02,6.1e8\n".to_string();
    let entries = vec![
        calibrate(
            "both stress_Pa and stress_MPa",
            both_stress,
            &[],
            &["c.csv", "`stress_Pa`", "`stress_MPa`", "both"],
        ),
        calibrate(
            "both strain and strain_true",
            both_strain,
            &[],
            &["c.csv", "`strain`", "`strain_true`", "both"],
        ),
        calibrate(
            "strain in percent",
            curve("strain,stress_MPa", &ten_points(true, 1.0)),
            &[],
            &["c.csv", "line 4", "`strain` = 3", "percent"],
        ),
        calibrate(
            "Pa under an MPa header",
            curve("strain,stress_MPa", &ten_points(false, 1e6)),
            &[],
            &["c.csv", "line 2", "`stress_MPa` = 6e8", "Pa under an MPa header"],
        ),
        calibrate(
            "MPa under a Pa header",
            curve("strain,stress_Pa", &mpa),
            &[],
            &["c.csv", "`stress_Pa`", "690", "MPa under a Pa header"],
        ),
        calibrate("NaN stress", nan, &[], &["c.csv", "line 4", "stress_MPa", "not finite"]),
        calibrate(
            "2e5 points × 100 starts",
            curve("strain,stress_MPa", &long_curve),
            &["--starts", "100", "--fit", "y0"],
            &["c.csv", "200000 curve points × 100 starts", "10000000"],
        ),
        calibrate(
            "a million starts",
            curve("strain,stress_MPa", &mpa),
            &["--starts", "1000000"],
            &["c.csv", "--starts 1000000", "1000"],
        ),
        calibrate(
            "base density 1e300",
            curve("strain,stress_MPa", &mpa),
            &["--material", "{dir}/m.toml"],
            &["m.toml", "density", "1e300"],
        ),
        h(
            "curve --points 1e11",
            &["curve", "--points", "100000000000", "-o", "{dir}/c.csv"],
            &[],
            &["--points 100000000000", "1000000"],
        ),
        h("curve --to NaN", &["curve", "--to", "NaN", "-o", "{dir}/c.csv"], &[], &["--to NaN"]),
        h(
            "curve material E = 1e300",
            &["curve", "--material", "{dir}/m.toml", "-o", "{dir}/c.csv"],
            &[("m.toml", "[material]\nyoungs_modulus = 1e300\n")],
            &["m.toml, line 2", "youngs_modulus", "1e300"],
        ),
    ];
    check_all("curves", entries);
}

#[test]
fn hostile_studies_are_refused_before_expanding() {
    let sweep = |what, text: &str, expect: &[&str]| {
        h(what, &["sweep", "{dir}/study.toml", "--dry-run"], &[], expect)
            .with_file("study.toml", text)
    };
    let three_axes = "name = \"big\"\n[sweep]\n\"contact.friction\" = { linspace = [0.0, 0.5, 100] }\n\"loading.velocity\" = { linspace = [5.0, 20.0, 100] }\n\"material.yield_stress\" = { linspace = [5e8, 7e8, 100] }\n";
    let overflow = "name = \"huge\"\n[sweep]\n\"contact.friction\" = { linspace = [0.0, 0.5, 10000] }\n\"loading.velocity\" = { linspace = [5.0, 20.0, 10000] }\n\"material.yield_stress\" = { linspace = [5e8, 7e8, 10000] }\n\"material.density\" = { linspace = [7000.0, 8000.0, 10000] }\n\"material.poisson_ratio\" = { linspace = [0.2, 0.3, 10000] }\n";
    let entries = vec![
        sweep("1e6 cases", three_axes, &["{dir}/study.toml", "1000000 cases", "100 × 100 × 100", "100000"]),
        sweep("1e20 cases", overflow, &["{dir}/study.toml", "more than 2^64 cases", "100000"]),
        sweep("axis value out of range", "name = \"x\"\n[sweep]\n\"contact.friction\" = [0.1, 11.0]\n", &["{dir}/study.toml", "line 3", "contact.friction", "11"]),
        sweep("a refused penalty bound on an axis", "name = \"x\"\n[sweep]\n\"contact.penalty_bound\" = [\"nodal\", \"grid\"]\n", &["{dir}/study.toml", "contact.penalty_bound = \"grid\" is not accepted", "use \"nodal\""]),
        sweep("base snapshots 1e12", "name = \"x\"\n[base.output]\nsnapshots = 1000000000000\n", &["study.toml", "output.snapshots", "1000000000000"]),
        sweep("range step 1e-300", "name = \"x\"\n[sweep]\n\"contact.friction\" = { start = 0.0, stop = 1.0, step = 1e-300 }\n", &["{dir}/study.toml", "line 3", "at most 10000"]),
        sweep(
            "history interval beyond the base's end time",
            "name = \"x\"\n[base.loading]\nend_time = 2e-6\n[sweep]\n\"output.history_interval\" = [1e-7, 1e-5]\n",
            &["{dir}/study.toml", "case 2 of the expansion", "output.history_interval", "1e-5"],
        ),
    ];
    check_all("studies", entries);
}

impl Hostile {
    fn with_file(mut self, name: &'static str, text: &str) -> Hostile {
        self.files.push((name, text.to_string()));
        self
    }
}

#[test]
fn bom_and_crlf_signal_and_case_files_are_accepted() {
    // The same inputs that must be refused above are accepted when they are only encoded the
    // way spreadsheet programs and Windows editors write them.
    let dir = scratch("accepted", 0);
    let case = "\u{feff}name = \"bom\"\r\n[specimen]\r\nmesh = \"B0\"\r\n[grid]\r\npreset = \"G1\"\r\n[loading]\r\nend_time = 1e-7\r\n[output]\r\nsnapshots = 0\r\nhistory_interval = 1e-8\r\n";
    std::fs::write(dir.join("case.toml"), case).expect("write");
    let args = ["run", "case.toml", "-o", "out"].map(String::from);
    let (code, stderr, elapsed) = run_cli(&args, &dir).expect("runs");
    assert_eq!(code, Some(0), "BOM + CRLF case file: {stderr}");
    assert!(elapsed < TIMEOUT);
    let curve_text = "\u{feff}strain,stress_MPa\r\n".to_string()
        + &ten_points(false, 1.0).iter().map(|(e, s)| format!("{e},{s}\r\n")).collect::<String>();
    std::fs::write(dir.join("c.csv"), curve_text).expect("write");
    let args = ["calibrate", "c.csv", "--fit", "y0", "-o", "fit"].map(String::from);
    let (code, stderr, _) = run_cli(&args, &dir).expect("runs");
    assert_ne!(code, Some(2), "BOM + CRLF curve must parse: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cross_checks_use_the_study_base_not_the_default_case() {
    // history_interval 5e-4 s and E = 3e8 Pa are wrong for the paper's default case (150 µs,
    // y0 = 626 MPa) but right for this base; the sweep must accept them.
    let dir = scratch("cross", 0);
    let study = "name = \"cross\"\n[base.loading]\nend_time = 1e-3\n[base.material]\nyield_stress = 2e7\nsaturation_stress = 3e7\n[sweep]\n\"output.history_interval\" = [5e-4]\n\"material.youngs_modulus\" = [3e8]\n";
    std::fs::write(dir.join("study.toml"), study).expect("write");
    let args = ["sweep", "study.toml", "--dry-run"].map(String::from);
    let (code, stderr, _) = run_cli(&args, &dir).expect("runs");
    assert_eq!(code, Some(0), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hostile_thread_counts_step_counts_and_endless_files_are_refused() {
    let study = "name = \"s\"\n[sweep]\n\"contact.friction\" = [0.1]\n";
    check_all(
        "workers",
        vec![
            h(
                "bench 100000 threads",
                &["bench", "--threads", "100000"],
                &[],
                &["--threads", "1024"],
            ),
            h(
                "bench endless warm-up",
                &["bench", "--warmup-time", "1e300"],
                &[],
                &["--warmup-time", "1e300"],
            ),
            h(
                "bench 4e9 steps",
                &["bench", "--steps", "4000000000"],
                &[],
                &["--steps", "4000000000"],
            ),
            h(
                "run-case 100000 threads",
                &[
                    "run-case",
                    "{dir}/s.toml",
                    "--index",
                    "0",
                    "--threads",
                    "100000",
                    "-o",
                    "{dir}/o",
                ],
                &[("s.toml", study)],
                &["threads = 100000", "1024"],
            ),
            h(
                "bench reference step 0",
                &["bench", "--solution", "--mesh", "B0", "--grid", "G2", "--reference-dt", "0"],
                &[],
                &["--reference-dt", "0e0 s", "> 0"],
            ),
            h(
                "bench reference step NaN",
                &["bench", "--solution", "--mesh", "B0", "--grid", "G2", "--reference-dt", "nan"],
                &[],
                &["--reference-dt", "NaN", "> 0"],
            ),
            h(
                "bench reference step above the stable one",
                &["bench", "--solution", "--mesh", "B0", "--grid", "G2", "--reference-dt", "1e-6"],
                &[],
                &["--reference-dt = 1e-6 s", "exceeds the stable time step"],
            ),
            h(
                "bench reference step of 1e11 steps",
                &["bench", "--solution", "--mesh", "B0", "--grid", "G2", "--reference-dt", "1e-15"],
                &[],
                &["--reference-dt = 1e-15 s", "time steps", "1e7"],
            ),
            h("sweep /dev/zero", &["sweep", "/dev/zero", "--dry-run"], &[], &["/dev/zero"]),
            h("run /dev/zero", &["run", "/dev/zero"], &[], &["/dev/zero"]),
        ],
    );
}

#[test]
fn hostile_figure_inputs_are_refused_before_reading_everything() {
    // A snapshot whose only array header declares ~3.6e16 bytes in one zlib block.
    let huge = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid><Piece NumberOfPoints=\"1\" NumberOfCells=\"0\"><Points><DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points></Piece></UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n   _\u{1}\0\0\0\0\0\0\0\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\0\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\u{7f}\0\u{10}\0\0\0\0\0\0\0\n</AppendedData>\n</VTKFile>\n";
    let tiny = "name = \"t\"\n[specimen]\nmesh = \"B0\"\n[grid]\npreset = \"G1\"\n[loading]\nend_time = 2e-6\n";
    check_all(
        "figures",
        vec![
            h("render /dev/zero", &["render", "/dev/zero"], &[], &["/dev/zero", "not a folder"]),
            h(
                "run --compare /dev/zero",
                &["run", "{dir}/t.toml", "-o", "{dir}/o", "--compare", "/dev/zero"],
                &[("t.toml", tiny)],
                &["--compare", "/dev/zero", "limit"],
            ),
            h(
                "render a snapshot declaring 3.6e16 bytes",
                &["render", "{dir}"],
                &[("snapshot_0000.vtu", huge)],
                &["snapshot_0000.vtu", "declares"],
            ),
            h(
                "render a pvd that is not one",
                &["render", "{dir}"],
                &[
                    ("specimen.pvd", "<DataSet timestep=\"1e400\" file=\"a.vtu\"/>"),
                    ("history.csv", "time_s\n0\n"),
                ],
                &["specimen.pvd", "timestep"],
            ),
            h(
                "run --force-axis 1e300",
                &["run", "{dir}/t.toml", "--force-axis", "1e300"],
                &[("t.toml", tiny)],
                &["--force-axis", "1e300", "time, onset, strain"],
            ),
        ],
    );
}

#[test]
fn points_larger_than_the_cells_are_warned_with_both_sizes() {
    use shpb_study::mesh::specimen_mesh;
    use shpb_study::shpb::model::DOMAIN_CELL_RATIO;
    use shpb_study::shpb::{Case, ShpbModel};
    // B1's points are (π 2² 4 mm³ / 924)^(1/3) = 0.379 mm: 0.76 × G3's 0.5 mm cells (no
    // warning), 1.52 × 0.25 mm cells (f_i −14 % against the referee at μ = 0.2: warned).
    let mesh = specimen_mesh("B1", 4e-3, 4e-3).expect("mesh");
    let mut case = Case::default();
    case.specimen.mesh = "B1".into();
    case.grid.preset = "G3".into();
    assert!(ShpbModel::new(&case, &mesh).expect("model").warnings.is_empty());
    case.grid.spacing = Some([2.5e-4; 3]);
    let warnings = ShpbModel::new(&case, &mesh).expect("model").warnings;
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    eprintln!("{}", warnings[0]);
    let size = (std::f64::consts::PI * 4e-6 * 4e-3 / 924.0).cbrt();
    assert!(size / 2.5e-4 > DOMAIN_CELL_RATIO);
    // The warning names the point size (the O-grid mesh's volume is a little below π r² h),
    // the ratio and the spacing.
    let w = &warnings[0];
    let named = |after: &str, before: &str| -> f64 {
        let start = w.find(after).expect(after) + after.len();
        w[start..start + w[start..].find(before).expect(before)].parse().expect("a number")
    };
    let (named_size, ratio) = (named("points (", " m,"), named("are ", " ×"));
    assert!((named_size / size - 1.0).abs() < 0.01, "size {named_size} vs {size}: {w}");
    assert!((ratio - named_size / 2.5e-4).abs() < 0.01, "ratio {ratio}: {w}");
    assert!(w.contains("(2.5e-4 m)") && w.contains("refine the mesh"), "{w}");
}
