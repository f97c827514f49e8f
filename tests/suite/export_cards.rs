//! `shpb-study export`: material cards read back by the codes' own readers. CalculiX (`ccx`)
//! loads one element with the exported card and follows the tool's uniaxial curve; an
//! independent LS-DYNA keyword parser (ansys-dyna-core's `Deck`, from PyPI) reads every
//! field back; the exported tables interpolated reproduce the law; bad requests exit 2 with
//! the flag, the value and the range.
//!
//! CalculiX and ansys-dyna-core are installed by .ci/run; outside CI (CI=true) a machine
//! without them skips those tests with a message.

use crate::common::shpb_study;
use shpb_study::material::{uniaxial_curve, MaterialParams, UniaxialLoading};
use std::path::{Path, PathBuf};

/// A fresh folder for one test.
fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("export-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

/// True when `tool` cannot run and the test must be skipped (outside CI); panics in CI.
fn skip(tool: &str, probe: &mut std::process::Command) -> bool {
    let works = probe.output().is_ok_and(|o| o.status.success() || tool == "ccx");
    if works {
        return false;
    }
    assert!(std::env::var("CI").is_err(), "CI needs {tool}; .ci/run installs it");
    eprintln!("skipped: {tool} cannot be started here");
    true
}

/// `[material]` with the given `key = value` lines added to the defaults (Table 1).
fn material_file(dir: &Path, name: &str, lines: &[&str]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("[material]\n{}\n", lines.join("\n"))).expect("write");
    path
}

/// Run `export` on `input` with `args`, the card's text (exit 0 asserted).
fn export(input: &Path, out: &Path, args: &[&str]) -> String {
    let mut all =
        vec!["export", input.to_str().expect("utf-8"), "-o", out.to_str().expect("utf-8")];
    all.extend_from_slice(args);
    let (code, text) = shpb_study(&all);
    assert_eq!(code, 0, "{text}");
    std::fs::read_to_string(out).expect("card")
}

/// The rows of the first `*PLASTIC` table of a card (read by hand: numbers separated by
/// commas until the next keyword).
fn plastic_rows(card: &str) -> Vec<Vec<f64>> {
    card.lines()
        .skip_while(|l| !l.starts_with("*PLASTIC"))
        .skip(1)
        .take_while(|l| !l.starts_with('*'))
        .map(|l| l.split(',').map(|v| v.trim().parse::<f64>().expect("a number")).collect())
        .collect()
}

/// Eq. 10 with Table 1's parameters, written out here (Pa).
fn table1_eq10(a: f64) -> f64 {
    1041.398e6 + (625.95e6 - 1041.398e6) * (-150.402 * a).exp() + 1586.009e6 * a
}

/// Linear interpolation of `(x, y)` points at `x`.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let k = points.partition_point(|p| p.0 <= x).clamp(1, points.len() - 1);
    let ((x0, y0), (x1, y1)) = (points[k - 1], points[k]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// A hardening law written out in a test, in the card's stress unit.
type Law = Box<dyn Fn(f64) -> f64>;

#[test]
fn exported_plastic_tables_interpolate_to_the_law() {
    let dir = fresh("round-trip");
    let eq10 = material_file(&dir, "eq10.toml", &[]);
    let jc = material_file(
        &dir,
        "jc.toml",
        &["hardening = \"johnson_cook\"", "yield_stress = 792e6", "power_law_modulus = 510e6"],
    );
    let laws: [(&Path, &str, Law); 3] = [
        (&eq10, "si", Box::new(table1_eq10)),
        (&eq10, "mm-s-tonne", Box::new(|a| table1_eq10(a) * 1e-6)),
        (&jc, "mm-ms-kg", Box::new(|a: f64| (792e6 + 510e6 * a.powf(0.26)) * 1e-9)),
    ];
    for (input, units, law) in laws {
        let card = export(
            input,
            &dir.join("card.inp"),
            &["--format", "calculix", "--units", units, "--max-plastic-strain", "0.8"],
        );
        let rows = plastic_rows(&card);
        let points: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[0])).collect();
        assert_eq!(points[0].0, 0.0, "the table starts at zero plastic strain");
        assert_eq!(points.last().map(|p| p.0), Some(0.8));
        let worst = (1..=20_000)
            .map(|k| 0.8 * (k as f64 / 20_000.0).powi(3))
            .map(|a| (interpolate(&points, a) / law(a) - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!("{units}: {} points, within {worst:.2e} of the law", points.len());
        // Measured at most 1.0e-3 (the sampling's target is half of the 0.2 % tolerance).
        assert!(
            worst < 0.002,
            "{units}: the table deviates by {worst:e} ({} points)",
            points.len()
        );
        assert!(card.contains(&format!("units: {units}")), "{card}");
    }
}

/// A one-element uniaxial CalculiX model (C3D8 cube of side 1 mm, SI) with `card`, loaded
/// quasi-statically to engineering strain `strain` in `increments` at `temperature`.
fn one_element_deck(
    card: &str,
    strain: f64,
    increments: usize,
    temperature: Option<f64>,
) -> String {
    let l = 1e-3;
    let mut deck = String::from("*HEADING\none element in uniaxial compression\n*NODE\n");
    let corners =
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
    for (k, c) in corners.iter().enumerate() {
        deck +=
            &format!("{}, {}, {}, {}\n", k + 1, c[0] as f64 * l, c[1] as f64 * l, c[2] as f64 * l);
    }
    deck += "*ELEMENT, TYPE=C3D8, ELSET=CUBE\n1, 1, 2, 3, 4, 5, 6, 7, 8\n";
    deck += "*NSET, NSET=X0\n1, 4, 5, 8\n*NSET, NSET=Y0\n1, 2, 5, 6\n*NSET, NSET=Z0\n1, 2, 3, 4\n";
    deck += "*NSET, NSET=TOP\n5, 6, 7, 8\n*NSET, NSET=CORNER\n7\n";
    deck += card;
    let name =
        card.lines().find_map(|l| l.strip_prefix("*MATERIAL, NAME=")).expect("a *MATERIAL card");
    deck += &format!("*SOLID SECTION, ELSET=CUBE, MATERIAL={name}\n");
    if let Some(t) = temperature {
        deck += &format!("*INITIAL CONDITIONS, TYPE=TEMPERATURE\nCUBE_NODES, {t}\n");
        deck = deck.replace(
            "*NSET, NSET=TOP\n",
            "*NSET, NSET=CUBE_NODES\n1, 2, 3, 4, 5, 6, 7, 8\n*NSET, NSET=TOP\n",
        );
    }
    deck += "*BOUNDARY\nX0, 1, 1\nY0, 2, 2\nZ0, 3, 3\n";
    let dt = 1.0 / increments as f64;
    deck += &format!("*STEP, NLGEOM, INC=1000\n*STATIC\n{dt}, 1.0, 1e-6, {dt}\n");
    deck += &format!("*BOUNDARY\nTOP, 3, 3, {:e}\n", -strain * l);
    deck += "*NODE PRINT, NSET=TOP, TOTALS=ONLY\nRF\n*NODE PRINT, NSET=CORNER\nU\n*END STEP\n";
    deck
}

/// The numbers of the first non-blank line after line `k` of `lines`.
fn numbers_after(lines: &[&str], k: usize) -> Vec<f64> {
    let line = lines[k + 1..].iter().find(|l| !l.trim().is_empty()).expect("values");
    line.split_whitespace().map(|v| v.parse::<f64>().expect("a number")).collect()
}

/// Run CalculiX on `deck` in `dir`: per increment the engineering strain and the true
/// (Cauchy) stress, compression positive, from the top face's force and the corner's
/// displacement (the cube stays a box: the lateral faces are free).
fn calculix_curve(dir: &Path, deck: &str) -> Vec<(f64, f64)> {
    std::fs::write(dir.join("one.inp"), deck).expect("deck");
    let out = std::process::Command::new("ccx")
        .args(["-i", "one"])
        .current_dir(dir)
        .output()
        .expect("ccx runs");
    let dat = std::fs::read_to_string(dir.join("one.dat")).unwrap_or_default();
    assert!(
        out.status.success() && !dat.is_empty(),
        "ccx failed: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let lines: Vec<&str> = dat.lines().collect();
    let forces: Vec<f64> = (0..lines.len())
        .filter(|&k| lines[k].contains("total force (fx,fy,fz) for set TOP"))
        .map(|k| numbers_after(&lines, k)[2])
        .collect();
    let corner: Vec<Vec<f64>> = (0..lines.len())
        .filter(|&k| lines[k].contains("displacements (vx,vy,vz) for set CORNER"))
        .map(|k| numbers_after(&lines, k))
        .collect();
    assert_eq!(forces.len(), corner.len(), "a force and a displacement per increment");
    let l = 1e-3;
    forces
        .iter()
        .zip(&corner)
        .map(|(f, u)| {
            let area = (l + u[1]) * (l + u[2]);
            (-u[3] / l, -f / area)
        })
        .collect()
}

/// The largest relative deviation of CalculiX's true stress from the tool's, and of it from
/// the tool's Kirchhoff stress τ = J σ, over the plastic increments (strain >= 0.01).
fn deviations(params: &MaterialParams, fe: &[(f64, f64)], temperature: f64) -> (f64, f64) {
    let law = params.principal_law().expect("law");
    let plastic: Vec<(f64, f64)> = fe.iter().copied().filter(|p| p.0 >= 0.01).collect();
    let strains: Vec<f64> = plastic.iter().map(|p| p.0).collect();
    let loading =
        UniaxialLoading { initial_temperature: temperature, ..UniaxialLoading::default() };
    let curve = uniaxial_curve(&law, &strains, &loading).expect("curve");
    let (mut true_stress, mut kirchhoff) = (0.0_f64, 0.0_f64);
    for (p, c) in plastic.iter().zip(&curve) {
        let j = (1.0 - c.strain_eng) * c.lateral_stretch * c.lateral_stretch;
        true_stress = true_stress.max((p.1 / c.stress_true - 1.0).abs());
        kirchhoff = kirchhoff.max((p.1 / (j * c.stress_true) - 1.0).abs());
    }
    assert!(plastic.len() >= 20, "{} plastic increments", plastic.len());
    (true_stress, kirchhoff)
}

#[test]
fn calculix_follows_the_tools_curve_with_the_exported_card() {
    if skip("ccx", std::process::Command::new("ccx").arg("-v")) {
        return;
    }
    let dir = fresh("calculix");
    let input = material_file(&dir, "paper.toml", &[]);
    let card = export(
        &input,
        &dir.join("paper.inp"),
        &["--format", "calculix", "--max-plastic-strain", "0.4"],
    );
    // 30 % engineering strain: 36 % true strain.
    let fe = calculix_curve(&dir, &one_element_deck(&card, 0.30, 100, None));
    let (true_stress, kirchhoff) = deviations(&MaterialParams::default(), &fe, 673.15);
    eprintln!(
        "CalculiX against curve: true stress within {true_stress:.4}, Kirchhoff {kirchhoff:.5}"
    );
    // Measured -0.69 % at 36 % true strain (100 increments; -0.84 % with 30, -0.66 % with
    // 200), of which 0.43 % is the stress measure the card's header states (CalculiX bounds
    // the Cauchy stress by the table, the tool the Kirchhoff stress J σ: against J σ CalculiX
    // is within 0.26 %); the bound is the 1 % asked of the card.
    assert!(true_stress < 0.01, "true stress {true_stress:.4} off the tool's curve");
    // The header's estimate y/(3K) at the table's end, 3K = E/(1 - 2ν).
    let estimate = 100.0 * table1_eq10(0.4) / (184e9 / (1.0 - 2.0 * 0.25));
    let stated = format!("{estimate:.2} % below");
    assert!(card.contains(&stated), "the header states `{stated}`: {card}");
}

#[test]
fn calculix_follows_the_thermal_law_at_two_tabulated_temperatures() {
    if skip("ccx", std::process::Command::new("ccx").arg("-v")) {
        return;
    }
    let dir = fresh("calculix-thermal");
    // Isothermal (β = 0): CalculiX has no adiabatic heating, so the tool's curve must not heat.
    let lines = ["thermal_law = \"johnson_cook\"", "taylor_quinney = 0.0"];
    let input = material_file(&dir, "hot.toml", &lines);
    let temperatures = [673.15, 1000.0];
    let card = export(
        &input,
        &dir.join("hot.inp"),
        &["--format", "calculix", "--max-plastic-strain", "0.3", "--temperatures", "673.15,1000"],
    );
    let rows = plastic_rows(&card);
    assert!(rows.iter().all(|r| r.len() == 3), "stress, plastic strain, temperature");
    let params = MaterialParams {
        thermal_law: shpb_study::material::ThermalLaw::JohnsonCook,
        taylor_quinney: 0.0,
        ..MaterialParams::default()
    };
    for t in temperatures {
        let fe = calculix_curve(&dir, &one_element_deck(&card, 0.2, 100, Some(t)));
        let (true_stress, _) = deviations(&params, &fe, t);
        eprintln!("CalculiX at {t} K: true stress within {true_stress:.4}");
        // Measured 0.53 % at 673.15 K and 0.39 % at 1000 K (100 increments; mostly the stress
        // measure, as above).
        assert!(true_stress < 0.01, "at {t} K the true stress is {true_stress:.4} off the tool's");
    }
}

/// The fields ansys-dyna-core's `Deck` reads from the LS-DYNA deck at `path`, as JSON.
fn dyna_fields(path: &Path) -> serde_json::Value {
    let script = r#"
import sys, json
from ansys.dyna.core import Deck
deck = Deck()
deck.loads(open(sys.argv[1]).read())
out = {}
for kw in deck.keywords:
    name = type(kw).__name__
    if name == "MatPiecewiseLinearPlasticity":
        out["mat024"] = {k: float(getattr(kw, k)) for k in ["mid", "ro", "e", "pr", "sigy", "c", "p", "lcss", "vp"]}
    elif name == "MatJohnsonCook":
        out["mat015"] = {k: float(getattr(kw, k)) for k in ["mid", "ro", "g", "e", "pr", "vp", "a", "b", "n", "c", "m", "tm", "tr", "epso", "cp"]}
    elif name == "DefineCurve":
        out.setdefault("curves", {})[str(int(kw.lcid))] = kw.curves[["a1", "o1"]].values.tolist()
    elif name == "DefineTable":
        out["table"] = {"tbid": int(kw.tbid), "rates": [float(v) for v in kw.points]}
print(json.dumps(out))
"#;
    let out = std::process::Command::new("python3")
        .args(["-c", script, path.to_str().expect("utf-8")])
        .output()
        .expect("python3 runs");
    assert!(out.status.success(), "the parser failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// `value` within the 10-character field's rounding (6 significant digits) of `expected`.
fn field_eq(value: &serde_json::Value, expected: f64, what: &str) {
    let v = value.as_f64().unwrap_or_else(|| panic!("{what}: not a number: {value}"));
    let close = if expected == 0.0 { v == 0.0 } else { (v / expected - 1.0).abs() < 5e-6 };
    assert!(close, "{what}: read {v}, expected {expected}");
}

#[test]
fn an_independent_keyword_parser_reads_every_field_of_the_ls_dyna_decks() {
    let mut probe = std::process::Command::new("python3");
    probe.args(["-c", "import ansys.dyna.core"]);
    if skip("python3 with ansys-dyna-core (pip install ansys-dyna-core)", &mut probe) {
        return;
    }
    let dir = fresh("ls-dyna");
    // Eq. 10, rate-independent, mm-s-tonne (MPa, t/mm³).
    let eq10 = material_file(&dir, "eq10.toml", &[]);
    let deck = dir.join("eq10.k");
    export(
        &eq10,
        &deck,
        &["--format", "ls-dyna", "--units", "mm-s-tonne", "--max-plastic-strain", "0.5"],
    );
    let read = dyna_fields(&deck);
    let m = &read["mat024"];
    field_eq(&m["mid"], 1.0, "MID");
    field_eq(&m["ro"], 7850.0 * 1e-12, "RO (t/mm³)");
    field_eq(&m["e"], 184.0e9 * 1e-6, "E (MPa)");
    field_eq(&m["pr"], 0.25, "PR");
    field_eq(&m["sigy"], 625.95, "SIGY (MPa)");
    field_eq(&m["lcss"], 100.0, "LCSS");
    let curve = read["curves"]["100"].as_array().expect("curve 100");
    for point in curve {
        let (a, y) = (point[0].as_f64().expect("a"), point[1].as_f64().expect("y"));
        assert!((y / (table1_eq10(a) * 1e-6) - 1.0).abs() < 1e-12, "curve point ({a}, {y})");
    }
    assert_eq!(curve.last().and_then(|p| p[0].as_f64()), Some(0.5));

    // Eq. 10 with the Johnson–Cook rate factor, mm-ms-kg (GPa, 1/ms): a table of two rates.
    let rate = material_file(
        &dir,
        "rate.toml",
        &["rate_law = \"johnson_cook\"", "rate_sensitivity = 0.02"],
    );
    let deck = dir.join("rate.k");
    export(&rate, &deck, &["--format", "ls-dyna", "--units", "mm-ms-kg", "--rates", "1e4,1e3"]);
    let read = dyna_fields(&deck);
    field_eq(&read["mat024"]["lcss"], 200.0, "LCSS (the table)");
    field_eq(&read["mat024"]["vp"], 1.0, "VP");
    field_eq(&read["mat024"]["e"], 184.0, "E (GPa)");
    let rates = read["table"]["rates"].as_array().expect("rates");
    assert_eq!(rates.len(), 2);
    field_eq(&rates[0], 1.0, "rate 1 (1/ms)");
    field_eq(&rates[1], 10.0, "rate 2 (1/ms)");
    for (lcid, r) in [("201", 1e3), ("202", 1e4)] {
        // 1 + C ln(r/r0) above r0 = 2661.9 1/s, else 1.
        let factor = if r > 2661.9 { 1.0 + 0.02 * (r / 2661.9_f64).ln() } else { 1.0 };
        for point in read["curves"][lcid].as_array().expect("rate curve") {
            let (a, y) = (point[0].as_f64().expect("a"), point[1].as_f64().expect("y"));
            let expected = table1_eq10(a) * factor * 1e-9;
            assert!((y / expected - 1.0).abs() < 1e-12, "curve {lcid} point ({a}, {y} GPa)");
        }
    }

    // Johnson–Cook throughout, mm-s-tonne: *MAT_JOHNSON_COOK.
    let jc = material_file(
        &dir,
        "jc.toml",
        &[
            "hardening = \"johnson_cook\"",
            "yield_stress = 792e6",
            "rate_law = \"johnson_cook\"",
            "thermal_law = \"johnson_cook\"",
            "reference_temperature = 293.15",
            "initial_temperature = 293.15",
        ],
    );
    let deck = dir.join("jc.k");
    let text = export(&jc, &deck, &["--format", "ls-dyna", "--units", "mm-s-tonne"]);
    assert!(text.contains("equation of state: left to the user"), "{text}");
    let m = &dyna_fields(&deck)["mat015"];
    for (key, expected) in [
        ("mid", 1.0),
        ("ro", 7.85e-9),
        ("g", 184e3 / 2.5),
        ("e", 184e3),
        ("pr", 0.25),
        ("vp", 1.0),
        ("a", 792.0),
        ("b", 510.0),
        ("n", 0.26),
        ("c", 0.014),
        ("m", 1.03),
        ("tm", 1793.0),
        ("tr", 293.15),
        ("epso", 2661.9),
        // c_p / β = 460 / 0.9 J/(kg K) in N mm/(t K).
        ("cp", 460.0 / 0.9 * 1e6),
    ] {
        field_eq(&m[key], expected, key);
    }
}

#[test]
fn bad_requests_exit_2_naming_the_flag_the_value_and_the_range() {
    let dir = fresh("bad");
    let paper = material_file(&dir, "paper.toml", &[]);
    let rate = material_file(&dir, "rate.toml", &["rate_law = \"johnson_cook\""]);
    let hot = material_file(&dir, "hot.toml", &["thermal_law = \"johnson_cook\""]);
    let elastic = material_file(&dir, "elastic.toml", &["plasticity = false"]);
    let garbled = dir.join("fit.toml");
    std::fs::write(&garbled, "# fitted\n# fitted range: strain_rate_1_s 1e3, fast\n[material]\n")
        .expect("write");
    let out = dir.join("card.txt");
    let o = out.to_str().expect("utf-8");
    let p = |path: &PathBuf| path.to_str().expect("utf-8").to_string();
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec![p(&paper), "--format".into(), "nastran".into()],
            vec!["--format nastran", "calculix, abaqus, ls-dyna"],
        ),
        (
            vec![p(&paper), "--format".into(), "abaqus".into(), "--units".into(), "inch".into()],
            vec!["--units inch", "si, mm-ms-kg, mm-s-tonne"],
        ),
        (
            vec![p(&rate), "--format".into(), "abaqus".into(), "--rates=-5".into()],
            vec!["--rates -5", ">= 0", "1e8"],
        ),
        (
            vec![p(&paper), "--format".into(), "abaqus".into(), "--rates".into(), "100".into()],
            vec!["--rates 100", "rate-independent"],
        ),
        (
            vec![
                p(&hot),
                "--format".into(),
                "abaqus".into(),
                "--temperatures".into(),
                "2000".into(),
            ],
            vec!["--temperatures 2000", "melting_temperature = 1793"],
        ),
        (
            vec![
                p(&paper),
                "--format".into(),
                "calculix".into(),
                "--max-plastic-strain".into(),
                "0".into(),
            ],
            vec!["--max-plastic-strain 0", "> 0", "<= 10"],
        ),
        (vec![p(&elastic), "--format".into(), "calculix".into()], vec!["plasticity = false"]),
        (
            vec![
                p(&rate),
                "--format".into(),
                "calculix".into(),
                "--rates".into(),
                "1e3,1e4".into(),
            ],
            vec!["calculix: *PLASTIC", "2 rates"],
        ),
        (
            vec![p(&rate), "--format".into(), "calculix".into()],
            vec!["calculix: *PLASTIC", "--rates"],
        ),
        (
            vec![
                p(&hot),
                "--format".into(),
                "ls-dyna".into(),
                "--temperatures".into(),
                "700".into(),
            ],
            vec!["ls-dyna: *MAT_PIECEWISE_LINEAR_PLASTICITY", "thermal"],
        ),
        (
            vec![p(&hot), "--format".into(), "abaqus".into()],
            vec!["abaqus: *PLASTIC", "--temperatures"],
        ),
        (
            vec![p(&dir.join("missing.toml")), "--format".into(), "abaqus".into()],
            vec!["missing.toml"],
        ),
    ];
    for (args, needles) in cases {
        let mut all: Vec<&str> = vec!["export"];
        all.extend(args.iter().map(String::as_str));
        all.extend(["-o", o]);
        let (code, text) = shpb_study(&all);
        assert_eq!(code, 2, "{all:?}: {text}");
        for needle in needles {
            assert!(text.contains(needle), "{all:?} lacks `{needle}`: {text}");
        }
        assert!(!out.exists(), "{all:?} wrote a card");
    }
}

#[test]
fn calibrate_writes_the_cards_and_export_warns_outside_the_fitted_range() {
    let dir = fresh("calibrate");
    let curve = dir.join("curve.csv");
    let c = curve.to_str().expect("utf-8");
    let (code, text) = shpb_study(&["curve", "--to", "0.2", "--points", "41", "-o", c]);
    assert_eq!(code, 0, "{text}");
    let fit_dir = dir.join("fit");
    let f = fit_dir.to_str().expect("utf-8");
    let (code, text) = shpb_study(&["calibrate", c, "--fit", "y0,y_inf", "-o", f]);
    assert_eq!(code, 0, "{text}");
    let fit = std::fs::read_to_string(fit_dir.join("fit.toml")).expect("fit.toml");
    let range = fit.lines().find(|l| l.starts_with("# fitted range:")).expect("the range comment");
    // 20 % engineering strain of the Table 1 law: about 0.21 plastic strain.
    let reached: f64 = range
        .trim_start_matches("# fitted range: plastic_strain 0 to ")
        .split(';')
        .next()
        .and_then(|v| v.trim().parse().ok())
        .expect("the plastic strain reached");
    assert!(reached > 0.2 && reached < 0.23, "{range}");
    for file in ["fit.calculix.inp", "fit.abaqus.inp", "fit.k"] {
        let card = std::fs::read_to_string(fit_dir.join(file)).expect(file);
        assert!(card.contains("fitted over: plastic strain 0 to 0.2"), "{file}: {card}");
    }
    let out = dir.join("far.inp");
    let fit_toml = fit_dir.join("fit.toml");
    let args = ["--format", "abaqus", "--max-plastic-strain", "0.6"];
    let mut all =
        vec!["export", fit_toml.to_str().expect("utf-8"), "-o", out.to_str().expect("utf-8")];
    all.extend(args);
    let (code, text) = shpb_study(&all);
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("warning: --max-plastic-strain 0.6 is beyond the fitted range"),
        "{text}"
    );
    let card = std::fs::read_to_string(&out).expect("card");
    assert!(card.contains("** warning: --max-plastic-strain 0.6"), "{card}");
}
