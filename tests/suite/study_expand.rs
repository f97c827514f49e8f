//! Study files: expansion counts (product, zip, sugar, extra cases), dotted paths into nested
//! tables, and case ids that do not depend on TOML vs YAML.

use shpb_study::shpb::Case;
use shpb_study::study::{case_id, expand, StudyCase, StudySpec};
use std::path::Path;

fn cases_of(text: &str, file: &str) -> Vec<StudyCase> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let spec = StudySpec::from_text(text, &dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
    expand(&spec).unwrap_or_else(|e| panic!("{e}"))
}

const PRODUCT: &str = r#"
name = "p"
[base.loading]
end_time = 20e-6
[sweep]
"contact.friction" = [0.0, 0.1, 0.3]
"specimen.mesh" = ["B0", "B1"]
"material.yield_stress" = [500e6, 600e6]
"#;

#[test]
fn product_expands_to_every_combination_first_axis_slowest() {
    let cases = cases_of(PRODUCT, "p.toml");
    assert_eq!(cases.len(), 3 * 2 * 2);
    let first: Vec<f64> = cases.iter().map(|c| c.case.contact.friction).collect();
    assert_eq!(&first[..4], &[0.0; 4]);
    assert_eq!(first[4], 0.1);
    // Dotted paths reach nested tables; untouched fields keep the base's values.
    let c = &cases[5];
    assert_eq!(
        (c.case.contact.friction, c.case.specimen.mesh.as_str(), c.case.material.yield_stress),
        (0.1, "B0", 600e6)
    );
    assert_eq!(c.case.loading.end_time, 20e-6);
    assert_eq!(c.case.material.youngs_modulus, Case::default().material.youngs_modulus);
    let paths: Vec<&str> = c.params.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(paths, ["contact.friction", "specimen.mesh", "material.yield_stress"]);
}

#[test]
fn zip_pairs_the_axes() {
    let text = r#"
name = "z"
[sweep]
mode = "zip"
"specimen.mesh" = ["B0", "B1", "B2"]
"grid.preset" = ["G1", "G2", "G3"]
"#;
    let cases = cases_of(text, "z.toml");
    let pairs: Vec<(&str, &str)> = cases
        .iter()
        .map(|c| (c.case.specimen.mesh.as_str(), c.case.grid.preset.as_str()))
        .collect();
    assert_eq!(pairs, [("B0", "G1"), ("B1", "G2"), ("B2", "G3")]);
}

#[test]
fn range_sugar_gives_the_written_values() {
    let text = r#"
name = "s"
[sweep]
"contact.friction" = { linspace = [0.05, 0.35, 7] }
"output.snapshots" = { start = 0, stop = 4, step = 2 }
"#;
    let cases = cases_of(text, "s.toml");
    assert_eq!(cases.len(), 7 * 3);
    let mu: Vec<f64> = cases.iter().step_by(3).map(|c| c.case.contact.friction).collect();
    assert_eq!(mu, [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35]);
    let snaps: Vec<usize> = cases[..3].iter().map(|c| c.case.output.snapshots).collect();
    assert_eq!(snaps, [0, 2, 4]);
}

#[test]
fn unquoted_dotted_keys_and_nested_tables_mean_the_same_paths() {
    let quoted = "name = \"q\"\n[sweep]\n\"contact.friction\" = [0.1, 0.2]\n";
    let dotted = "name = \"q\"\n[sweep]\ncontact.friction = [0.1, 0.2]\n";
    let nested = "name = \"q\"\n[sweep.contact]\nfriction = [0.1, 0.2]\n";
    let ids = |t: &str| cases_of(t, "q.toml").into_iter().map(|c| c.id).collect::<Vec<_>>();
    assert_eq!(ids(quoted).len(), 2);
    assert_eq!(ids(quoted), ids(dotted));
    assert_eq!(ids(quoted), ids(nested));
}

#[test]
fn extra_cases_are_added_once_each() {
    let text = r#"
name = "e"
[sweep]
"contact.friction" = [0.1, 0.2]
[[cases]]
"contact.friction" = 0.5
"specimen.mesh" = "B1"
[[cases]]
"contact.friction" = 0.2
"#;
    let cases = cases_of(text, "e.toml");
    // The second extra case equals the sweep's second point: it is kept once.
    assert_eq!(cases.len(), 3);
    let last = &cases[2];
    assert_eq!((last.case.contact.friction, last.case.specimen.mesh.as_str()), (0.5, "B1"));
    // The mesh column shows the base's B5 for the sweep points.
    assert_eq!(cases[0].params[1].1, serde_json::json!("B5"));
}

#[test]
fn yaml_and_toml_of_the_same_study_give_the_same_ids() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let ids = |file: &str| {
        let spec = StudySpec::from_path(&root.join(file)).unwrap_or_else(|e| panic!("{e}"));
        expand(&spec)
            .unwrap_or_else(|e| panic!("{e}"))
            .into_iter()
            .map(|c| c.id)
            .collect::<Vec<_>>()
    };
    let toml = ids("quick.toml");
    assert_eq!(toml.len(), 4);
    assert_eq!(toml, ids("quick.yaml"));
}

#[test]
fn case_id_is_a_hash_of_the_resolved_values() {
    let cases = cases_of(PRODUCT, "p.toml");
    let mut ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    assert!(ids.iter().all(|id| id.len() == 16 && id.chars().all(|ch| ch.is_ascii_hexdigit())));
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), cases.len(), "distinct cases have distinct ids");
    // The same case built in code has the same id as the one from the study file.
    let mut case = Case::default();
    case.loading.end_time = 20e-6;
    case.contact.friction = 0.1;
    case.specimen.mesh = "B0".into();
    case.material.yield_stress = 600e6;
    assert_eq!(case_id(&case), cases[5].id);
}

#[test]
fn ready_studies_expand_to_the_papers_cases() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let expanded = |file: &str| {
        let spec = StudySpec::from_path(&root.join(file)).unwrap_or_else(|e| panic!("{e}"));
        expand(&spec).unwrap_or_else(|e| panic!("{e}"))
    };
    let friction = expanded("friction.toml");
    let mu: Vec<f64> = friction.iter().map(|c| c.case.contact.friction).collect();
    assert_eq!(mu, [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35]);
    assert!(friction.iter().all(|c| c.case.specimen.mesh == "B5" && c.case.grid.preset == "G4"));
    let fast = expanded("friction-fast.toml");
    let fast_mu: Vec<f64> = fast.iter().map(|c| c.case.contact.friction).collect();
    assert_eq!(fast_mu, mu);
    let quarter = shpb_study::mesh::Symmetry::Quarter;
    assert!(fast
        .iter()
        .all(|c| c.case.specimen.mesh == "B5" && c.case.specimen.symmetry == quarter));
    let meshes = expanded("mesh-convergence.toml");
    let names: Vec<&str> = meshes.iter().map(|c| c.case.specimen.mesh.as_str()).collect();
    assert_eq!(names, ["B0", "B1", "B2", "B3", "B4", "B5", "B6"]);
    assert!(meshes.iter().all(|c| c.case.grid.preset == "G4"));
    let grids = expanded("grid-convergence.toml");
    let names: Vec<&str> = grids.iter().map(|c| c.case.grid.preset.as_str()).collect();
    assert_eq!(names, ["G0", "G1", "G2", "G3", "G4", "G5"]);
    assert!(grids.iter().all(|c| c.case.specimen.mesh == "B4"));
}
