//! The documentation agrees with the program: docs/case-file.md lists every key the case file
//! accepts with the code's default and range, and the `--help` texts name only keys and values
//! that the table lists.

use shpb_study::limits::{Range, CASE_RANGES, SETUP_RANGES};
use shpb_study::shpb::case::{parse_text, Case, Format};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One row of the key table: key, unit, default, allowed, why.
struct Row {
    key: String,
    unit: String,
    default: String,
    allowed: String,
    why: String,
}

/// The text of a file of the repository.
fn repo_file(path: &str) -> String {
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()))
}

/// The rows of the key table of docs/case-file.md.
fn case_file_rows() -> Vec<Row> {
    let text = repo_file("docs/case-file.md");
    let header = "| key | unit | default | allowed | why you would set it |";
    let start = text.find(header).expect("docs/case-file.md has the key table");
    text[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|line| {
            let cells: Vec<&str> =
                line.trim().trim_matches('|').split(" | ").map(str::trim).collect();
            let [key, unit, default, allowed, why] = cells[..] else {
                panic!("a row of five cells: {line}")
            };
            Row {
                key: key.trim_matches('`').to_string(),
                unit: unit.into(),
                default: default.into(),
                allowed: allowed.into(),
                why: why.into(),
            }
        })
        .collect()
}

/// A case file that sets `key` (dotted) to the TOML value `value`.
fn case_text(key: &str, value: &str) -> String {
    match key.split_once('.') {
        Some((table, leaf)) => format!("[{table}]\n{leaf} = {value}\n"),
        None => format!("{key} = {value}\n"),
    }
}

/// Parse a case file's text (syntax and types only, as the first step of every command).
fn parse(text: &str) -> Result<Case, String> {
    parse_text::<Case>(text, Path::new("probe.toml"), Format::Toml).map_err(|e| e.to_string())
}

/// The names in backticks after "expected" in a parser message, without the probe itself.
fn expected_names(message: &str) -> Vec<String> {
    let Some((_, list)) = message.split_once("expected") else { return Vec::new() };
    // The message quotes the offending line last: "... (in `line`)".
    let list = list.split(" (in `").next().unwrap_or(list);
    list.split('`')
        .skip(1)
        .step_by(2)
        .filter(|name| !name.contains("__probe__"))
        .map(String::from)
        .collect()
}

/// Every key the case file accepts, as the parser lists them: the top-level names, and for each
/// table the names it lists when given a key it does not know.
fn accepted_keys() -> BTreeSet<String> {
    let top = parse("__probe__ = 1\n").expect_err("an unknown key is refused");
    let mut keys = BTreeSet::new();
    for name in expected_names(&top) {
        let leaves = expected_names(&parse(&format!("[{name}]\n__probe__ = 1\n")).unwrap_err());
        if leaves.is_empty() {
            keys.insert(name);
        } else {
            keys.extend(leaves.into_iter().map(|leaf| format!("{name}.{leaf}")));
        }
    }
    keys
}

/// The code's range of each key, by the key's name.
fn ranges() -> BTreeMap<&'static str, Range> {
    let mut map = BTreeMap::new();
    for range in CASE_RANGES.iter().chain(SETUP_RANGES.iter()) {
        for key in range.key.split(", ") {
            map.entry(key).or_insert(*range);
        }
    }
    map
}

/// The values a cell lists: each `"name"`, `true` or `false` in backticks.
fn listed_values(cell: &str) -> Vec<String> {
    cell.split('`')
        .skip(1)
        .step_by(2)
        .filter(|v| {
            (v.len() > 1 && v.starts_with('"') && v.ends_with('"')) || *v == "true" || *v == "false"
        })
        .map(String::from)
        .collect()
}

#[test]
fn case_file_md_lists_every_key_with_its_default_and_range() {
    let rows = case_file_rows();
    let documented: BTreeSet<String> = rows.iter().map(|r| r.key.clone()).collect();
    assert_eq!(documented.len(), rows.len(), "a key listed twice");
    let accepted = accepted_keys();
    assert!(accepted.len() > 60, "the probe found the keys: {accepted:?}");
    let missing: Vec<_> = accepted.difference(&documented).collect();
    let unknown: Vec<_> = documented.difference(&accepted).collect();
    assert!(
        missing.is_empty(),
        "keys the case file accepts but docs/case-file.md lacks: {missing:?}"
    );
    assert!(
        unknown.is_empty(),
        "keys docs/case-file.md lists but the case file refuses: {unknown:?}"
    );
    let ranges = ranges();
    let empty = Case::default();
    for row in &rows {
        let key = &row.key;
        assert!(!row.why.is_empty() && !row.unit.is_empty(), "{key}: unit and reason");
        // The default: setting the key to it gives the empty file's case.
        match row.default.as_str() {
            "unset" => {
                let err = parse(&case_text(key, "{}")).expect_err("a table is no value here");
                assert!(!err.contains("unknown field"), "{key}: {err}");
            }
            cell => {
                let value = cell.strip_prefix('`').and_then(|c| c.strip_suffix('`'));
                let value = value.unwrap_or_else(|| panic!("{key}: default {cell} in backticks"));
                let case = parse(&case_text(key, value)).unwrap_or_else(|e| panic!("{key}: {e}"));
                assert_eq!(case, empty, "{key} = {value} is not the default");
            }
        }
        // The range the code checks, with its unit.
        if let Some(range) = ranges.get(key.as_str()) {
            assert_eq!(row.unit, range.unit, "{key}: unit");
            assert!(
                row.allowed.contains(&range.bounds()),
                "{key}: {} lacks {}",
                row.allowed,
                range.bounds()
            );
        }
        // Every value listed is accepted; a value the parser lists is listed.
        for value in listed_values(&row.allowed) {
            parse(&case_text(key, &value)).unwrap_or_else(|e| panic!("{key} = {value}: {e}"));
        }
        if let Err(err) = parse(&case_text(key, "\"__probe__\"")) {
            let names = if err.contains("unknown variant") {
                expected_names(&err)
            } else if let Some((_, list)) = err.split_once("is not one of") {
                let list = list.split(" (in `").next().unwrap_or(list);
                list.split('"').skip(1).step_by(2).map(String::from).collect()
            } else {
                Vec::new()
            };
            for name in names {
                assert!(row.allowed.contains(&format!("`\"{name}\"`")), "{key}: {name} not listed");
            }
        }
    }
}

/// A key a `--help` text names: a dotted `table.key` path, or a bare `key = "value"` with the
/// last `[table]` named before it, and the value it gives, if any.
struct HelpKey {
    table: Option<String>,
    key: String,
    value: Option<String>,
}

/// The case keys a `--help` text names.
fn keys_in_help(text: &str) -> Vec<HelpKey> {
    const TABLES: [&str; 12] = [
        "specimen", "grid", "material", "loading", "contact", "time", "output", "bars", "gauges",
        "striker", "filter", "pulse",
    ];
    const FILES: [&str; 10] =
        ["png", "pvd", "vtu", "csv", "json", "toml", "md", "rs", "parquet", "html"];
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut table: Option<String> = None;
    let mut found = Vec::new();
    for (i, raw) in words.iter().enumerate() {
        let keep = |c: char| c.is_alphanumeric() || "_.[]".contains(c);
        let word = raw.trim_matches(|c: char| !keep(c));
        if let Some(name) = word.strip_prefix('[').and_then(|w| w.strip_suffix(']')) {
            table = TABLES.contains(&name).then(|| name.to_string());
            continue;
        }
        let value = (words.get(i + 1) == Some(&"="))
            .then(|| words.get(i + 2).map(|v| v.trim_end_matches([',', ';', ')', ':', '.'])))
            .flatten()
            .filter(|v| v.len() > 1 && v.starts_with('"') && v.ends_with('"'))
            .map(String::from);
        match word.split_once('.') {
            Some((t, leaf))
                if TABLES.contains(&t) && !leaf.is_empty() && !FILES.contains(&leaf) =>
            {
                found.push(HelpKey { table: None, key: word.to_string(), value });
            }
            None if value.is_some() && word.chars().all(|c| c.is_ascii_lowercase() || c == '_') => {
                found.push(HelpKey { table: table.clone(), key: word.to_string(), value });
            }
            _ => {}
        }
    }
    found
}

#[test]
fn help_texts_name_only_documented_keys_and_values() {
    let rows = case_file_rows();
    let by_key: BTreeMap<&str, &Row> = rows.iter().map(|r| (r.key.as_str(), r)).collect();
    let mut checked = 0;
    for command in ["run", "sweep", "calibrate", "analyze", "bench", "fe-reference", "mesh"] {
        let (code, help) = crate::common::shpb_study(&[command, "--help"]);
        assert_eq!(code, 0, "{command} --help: {help}");
        for found in keys_in_help(&help) {
            // A bare key belongs to the table named before it, else to the one table that has it.
            let dotted = match &found.table {
                None if found.key.contains('.') => Some(found.key.clone()),
                table => table
                    .as_ref()
                    .map(|t| format!("{t}.{}", found.key))
                    .filter(|k| by_key.contains_key(k.as_str()))
                    .or_else(|| {
                        let suffix = format!(".{}", found.key);
                        let mut rows = by_key.keys().filter(|k| k.ends_with(&suffix));
                        let only = rows.next().map(|k| k.to_string());
                        if rows.next().is_some() {
                            None
                        } else {
                            only
                        }
                    }),
            };
            // A bare key before any table that no table has is not a case key (a study's `base`).
            if dotted.is_none() && found.table.is_none() {
                continue;
            }
            let key = dotted.unwrap_or_else(|| found.key.clone());
            let row = by_key.get(key.as_str()).unwrap_or_else(|| {
                panic!("`{command} --help` names {key}, which docs/case-file.md lacks")
            });
            // Values are checked where the table lists them (not for names and file paths).
            let enumerated = !listed_values(&row.allowed).is_empty();
            if let Some(value) =
                found.value.as_ref().filter(|v| enumerated && !v.contains(['/', '.']))
            {
                let listed = row.allowed.contains(&format!("`{value}`"))
                    || row.default == format!("`{value}`");
                assert!(
                    listed,
                    "`{command} --help`: {key} = {value}, not in docs/case-file.md: {}",
                    row.allowed
                );
            }
            checked += 1;
        }
    }
    eprintln!("{checked} mentions of case keys checked");
    // Measured: 29 mentions (run names contact.points and its three values, specimen.symmetry,
    // loading.kind; sweep its example paths; bench and fe-reference their keys).
    assert!(checked >= 10, "the help texts name case keys: {checked} found");
}

/// The `sh` blocks of a markdown text, in order.
fn sh_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_end()) {
            (None, "```sh") => current = Some(String::new()),
            (Some(block), "```") => {
                blocks.push(std::mem::take(block));
                current = None;
            }
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            (None, _) => {}
        }
    }
    blocks
}

#[test]
fn the_tutorial_runs_as_written() {
    // Each sh block of docs/tutorial.md in turn, with bash -eu -o pipefail, in a fresh folder
    // that has the repository's studies/ and the built shpb-study first on the PATH; then the
    // outputs the text tells the reader to open exist, and the model fit found the truth it
    // states (saturation stress 1.1e9 Pa, hardening 1.4e9 Pa; measured 1.5e-9 and 1.1e-8
    // relative after 3 iterations, 13 runs, about 15 s on 2 cores).
    let blocks = sh_blocks(&repo_file("docs/tutorial.md"));
    assert!(blocks.len() >= 5, "the tutorial's sh blocks: {}", blocks.len());
    let dir = crate::common::scratch("tutorial");
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    std::os::unix::fs::symlink(&studies, dir.join("studies")).expect("studies/ in the folder");
    let bin = Path::new(env!("CARGO_BIN_EXE_shpb-study")).parent().expect("the binary's folder");
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    for (i, block) in blocks.iter().enumerate() {
        let out = std::process::Command::new("bash")
            .args(["-eu", "-o", "pipefail", "-c", block])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .expect("bash runs");
        let text = String::from_utf8_lossy(&out.stdout) + String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "sh block {} of docs/tutorial.md failed:\n{block}\n{text}",
            i + 1
        );
    }
    for file in [
        "lab/signals.csv",
        "lab/forces.png",
        "lab/analysis.png",
        "analysis/stress_strain.png",
        "analysis/summary.csv",
        "example/stress_strain.csv",
        "curve-fit/fit.toml",
        "curve-fit/fit.png",
        "model-fit/fit.toml",
        "model-fit/uncertainty.toml",
        "model-fit/iterations.csv",
        "model-fit/fit.png",
    ] {
        assert!(dir.join(file).is_file(), "the tutorial opens {file}, which is missing");
    }
    let fit: toml::Value =
        toml::from_str(&std::fs::read_to_string(dir.join("model-fit/fit.toml")).unwrap())
            .expect("fit.toml is TOML");
    for (key, truth) in [("saturation_stress", 1.1e9), ("linear_hardening", 1.4e9)] {
        let value = fit["material"][key].as_float().expect("a number");
        eprintln!("{key}: relative error {:.2e}", value / truth - 1.0);
        // Noise-free records: measured 9.3e-11 (linear hardening).
        assert!((value / truth - 1.0).abs() < 1e-9, "{key} = {value}, not {truth}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_shipped_study_expands_and_opens_with_its_header() {
    // The user studies open with what they show, how long they take, how to run them and what
    // to open; the numerics experiments with what they decide; every one expands.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    // Case and material files, not studies.
    let not_studies = ["paper.toml", "multi-rate.toml"];
    let mut count = 0;
    for (folder, first) in [("", "# What it shows:"), ("numerics", "# Decides:")] {
        let dir = root.join(folder);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .expect("studies/")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for path in files {
            let text = std::fs::read_to_string(&path).expect("study file");
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            assert!(text.starts_with(first), "{} opens with {first:?}", path.display());
            for line in ["# How long:", "# Run:", "# Open:"] {
                assert!(text.contains(line), "{} has {line:?}", path.display());
            }
            if not_studies.contains(&name) {
                continue;
            }
            let spec = shpb_study::study::StudySpec::from_path(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let cases = shpb_study::study::expand(&spec).unwrap_or_else(|e| panic!("{e}"));
            assert!(!cases.is_empty(), "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 12, "{count} studies expanded");
    let campaign = root.join("campaign/campaign.toml");
    let text = std::fs::read_to_string(&campaign).expect("campaign file");
    for line in ["# What it shows:", "# How long:", "# Run:", "# Open:"] {
        assert!(text.contains(line), "{} has {line:?}", campaign.display());
    }
    let spec = shpb_study::calibrate::model_fit::CampaignSpec::read(&campaign, None)
        .unwrap_or_else(|e| panic!("{}: {e}", campaign.display()));
    assert_eq!((spec.campaign.shots.len(), spec.campaign.curves.len()), (3, 1));
}

#[test]
fn the_study_paths_the_text_names_exist() {
    // Every studies/... file named in README.md, docs/ and studies/ is there.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = vec![("README.md".to_string(), repo_file("README.md"))];
    for folder in ["docs", "studies", "studies/numerics"] {
        for entry in std::fs::read_dir(root.join(folder)).expect("folder").flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "md" || e == "toml") {
                let name = path.strip_prefix(root).unwrap_or(&path).display().to_string();
                texts.push((name, std::fs::read_to_string(&path).expect("text")));
            }
        }
    }
    let mut checked = 0;
    for (file, text) in &texts {
        for (i, _) in text.match_indices("studies/") {
            let rest = &text[i..];
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || "/._-".contains(c)))
                .unwrap_or(rest.len());
            let path = rest[..end].trim_end_matches(['.', '/']);
            let named = path.ends_with(".toml")
                || path.ends_with(".csv")
                || path.ends_with(".md")
                || path.ends_with(".yaml");
            if named && !path.contains("NAME") {
                assert!(root.join(path).is_file(), "{file} names {path}, which does not exist");
                checked += 1;
            }
        }
    }
    assert!(checked > 20, "{checked} paths checked");
}
