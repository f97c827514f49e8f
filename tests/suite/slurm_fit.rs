//! A campaign fitted through the model with its runs on a real SLURM (`calibrate --campaign
//! --slurm`; `bash .ci/slurm.sh up` starts a one-node one): one velocity-loaded shot of B0 on G1
//! (20 µs at 40 m/s, about 0.5 s a run), its target made by the tool itself, y0 fitted from 20 %
//! away. Every round of runs goes out as one job array, and the fit must give the same fit.toml
//! as the same fit run here with the same threads per run (the solver is deterministic for a
//! given thread count); a second call resumes from the finished runs without submitting
//! anything. In CI (CI=true) a SLURM that cannot be reached fails the test; elsewhere it is
//! skipped with the reason printed. Bad SLURM options exit 2 before anything is read or run.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::common::{scratch, shpb_study, slurm_available};

/// Table 1's y0, Pa.
const Y0: f64 = 625.95e6;

/// The fast case (B0 on G1, 20 µs at 40 m/s, μ = 0.1, Table 1's law but y0 = `y0`).
fn case_text(name: &str, y0: f64) -> String {
    format!(
        "name = \"{name}\"\nspecimen = {{ mesh = \"B0\" }}\ngrid = {{ preset = \"G1\" }}\n\
         contact = {{ friction = 0.1 }}\ntime = {{ dt = \"auto\" }}\noutput = {{ snapshots = 0 }}\n\
         [material]\nyield_stress = {y0:e}\n[loading]\nvelocity = 40.0\nend_time = 20e-6\n"
    )
}

/// The campaign of one shot in `dir`: the truth's run as the target, the start 20 % away.
fn campaign(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("truth.toml"), case_text("truth", Y0)).unwrap();
    std::fs::write(dir.join("start.toml"), case_text("start", 1.2 * Y0)).unwrap();
    let truth = dir.join("truth");
    let (code, text) = shpb_study(&[
        "run",
        dir.join("truth.toml").to_str().unwrap(),
        "-o",
        truth.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let file = dir.join("campaign.toml");
    let campaign = "[fit]\nparameters = [\"y0\"]\nsignal = \"f_i,f_a\"\n\
         [[shot]]\nname = \"v40\"\ncase = \"start.toml\"\ntarget = \"truth/history.csv\"\n";
    std::fs::write(&file, campaign).unwrap();
    file
}

/// fit.toml's tables (its comment header names the campaign file, the same for both fits).
fn fitted(dir: &Path) -> toml::Table {
    let text = std::fs::read_to_string(dir.join("fit.toml")).unwrap();
    toml::from_str(&text).unwrap()
}

/// The round scripts written into `out/evals/slurm/`.
fn rounds(out: &Path) -> usize {
    let entries = std::fs::read_dir(out.join("evals/slurm")).unwrap().flatten();
    entries.filter(|e| e.file_name().to_string_lossy().ends_with(".sbatch")).count()
}

fn calibrate(file: &Path, out: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec!["calibrate", "--campaign", file.to_str().unwrap()];
    args.extend(["--max-iterations", "3", "-o", out.to_str().unwrap()]);
    args.extend(extra);
    shpb_study(&args)
}

#[test]
fn a_campaign_fitted_on_slurm_equals_the_same_fit_run_here() {
    if !slurm_available() {
        return;
    }
    let dir = scratch("same");
    let file = campaign(&dir);
    // One run at a time here gets every core; each SLURM task gets as many CPUs.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()).to_string();
    let (local, slurm) = (dir.join("local"), dir.join("slurm"));
    let clock = Instant::now();
    let (code_local, text_local) = calibrate(&file, &local, &["-j", "1"]);
    let local_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let slurm_args = ["--slurm", "--cpus-per-task", &cores, "--time", "00:05:00"];
    let (code_slurm, text_slurm) = calibrate(&file, &slurm, &slurm_args);
    let slurm_s = clock.elapsed().as_secs_f64();
    println!("local ({local_s:.1} s):\n{text_local}\nSLURM ({slurm_s:.1} s):\n{text_slurm}");
    assert!(code_local == 0 || code_local == 1, "{text_local}");
    assert_eq!(code_slurm, code_local, "{text_slurm}");
    let got = fitted(&slurm);
    assert_eq!(got, fitted(&local), "SLURM's fit.toml differs from the local one");
    let uncertainty = |dir: &Path| -> toml::Table {
        toml::from_str(&std::fs::read_to_string(dir.join("uncertainty.toml")).unwrap()).unwrap()
    };
    assert_eq!(uncertainty(&slurm), uncertainty(&local), "uncertainty.toml differs");
    // The fit itself is right: noise-free, y0 comes back from 20 % away (measured: 2.9e-6
    // relative; the bound is 10 × that).
    let y0 = got["material"]["yield_stress"].as_float().unwrap();
    assert!((y0 / Y0 - 1.0).abs() < 3e-5, "y0 = {y0} for {Y0}");
    // Every run went through SLURM: a round list, a script and a log per task.
    let submitted = rounds(&slurm);
    assert!(submitted >= 3, "{submitted} rounds");
    let logs = std::fs::read_dir(slurm.join("evals/slurm/logs")).unwrap().count();
    assert!(logs >= submitted, "{logs} logs for {submitted} rounds");
    // A second call reads every run back: nothing is submitted, the same fit comes out.
    let (code_again, text_again) = calibrate(&file, &slurm, &slurm_args);
    assert_eq!(code_again, code_slurm, "{text_again}");
    assert_eq!(rounds(&slurm), submitted, "{text_again}");
    assert_eq!(fitted(&slurm), got);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_slurm_options_exit_2_before_anything_is_read_or_run() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let missing = dir.join("no-such-campaign.toml");
    let campaign = missing.to_str().unwrap();
    let model = ["calibrate", "--model", campaign, "target.csv"];
    let cases: [(Vec<&str>, &str); 6] = [
        (vec!["calibrate", "--campaign", campaign, "--slurm", "--time", "1:00"], "--time"),
        (vec!["calibrate", "--campaign", campaign, "--slurm", "--time", "00:61:00"], "--time"),
        (vec!["calibrate", "--campaign", campaign, "--slurm", "--cpus-per-task", "0"], "--cpus"),
        (vec!["calibrate", "--campaign", campaign, "--slurm", "--partition", "a b"], "partition"),
        ([&model[..], &["--slurm", "--array-limit", "0"]].concat(), "--array-limit"),
        (vec!["calibrate", "--campaign", campaign, "--slurm", "-j", "2"], "--jobs"),
    ];
    for (mut args, named) in cases {
        args.extend(["-o", out.to_str().unwrap()]);
        let (code, text) = shpb_study(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(named), "{args:?} should name {named}: {text}");
        assert!(!text.contains("panicked"), "{text}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // The SLURM flags need --slurm, and --slurm needs a fit through the model.
    let (code, text) = shpb_study(&["calibrate", "--campaign", campaign, "--partition", "p"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--slurm"), "{text}");
    let (code, text) = shpb_study(&["calibrate", "curve.csv", "--slurm"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--slurm needs --model"), "{text}");
}

#[test]
fn task_i_of_a_round_runs_the_case_file_of_row_i_in_its_own_folder() {
    use shpb_study::shpb::Case;
    use shpb_study::study::slurm::{write_round, RoundInputs, SlurmOptions};
    use shpb_study::study::StudyCase;
    let dir = scratch("round script");
    // A stand-in for shpb-study that says how it was called.
    let exe = dir.join("fake shpb-study");
    std::fs::write(&exe, "#!/bin/sh\necho \"threads=$RAYON_NUM_THREADS $*\"\n").unwrap();
    let executable = std::os::unix::fs::PermissionsExt::from_mode(0o755);
    std::fs::set_permissions(&exe, executable).unwrap();
    let cases: Vec<StudyCase> = ["00000000000000aa", "00000000000000bb"]
        .iter()
        .map(|id| StudyCase { id: id.to_string(), case: Case::default(), params: Vec::new() })
        .collect();
    let inputs = RoundInputs {
        name: "fit",
        round: 3,
        plan_dir: dir.join("evals/slurm"),
        runs_dir: dir.join("evals"),
        exe: exe.clone(),
        cases: &cases,
    };
    let options = SlurmOptions { cpus_per_task: 2, array_limit: Some(1), ..Default::default() };
    let plan = write_round(&inputs, &options).unwrap();
    assert_eq!(plan.script, dir.join("evals/slurm/round-0003.sbatch"));
    let script = std::fs::read_to_string(&plan.script).unwrap();
    assert!(script.contains("#SBATCH --array=0-1%1\n"), "{script}");
    assert!(script.contains("#SBATCH --cpus-per-task=2\n"), "{script}");
    assert!(script.contains("logs/round-0003-%a.out"), "{script}");
    let tsv = std::fs::read_to_string(&plan.cases).unwrap();
    assert_eq!(tsv.lines().count(), 3, "{tsv}");
    let sh = |task: &str| {
        let out = Command::new("bash")
            .arg(&plan.script)
            .env("SLURM_ARRAY_TASK_ID", task)
            .env_remove("RAYON_NUM_THREADS")
            .output()
            .unwrap();
        let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
        (out.status.code(), text(&out.stdout) + &text(&out.stderr))
    };
    let cases_dir = dir.join("evals/cases");
    for (task, id) in [("0", "00000000000000aa"), ("1", "00000000000000bb")] {
        let folder = cases_dir.join(id);
        let expected =
            format!("threads=2 run {}/case.toml --output {}\n", folder.display(), folder.display());
        assert_eq!(sh(task), (Some(0), expected));
    }
    let (code, text) = sh("2");
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("no case at index 2"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
