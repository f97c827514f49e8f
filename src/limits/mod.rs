//! The documented limits on input: the physical range of every value a user gives, and the
//! largest size or count any input (file header, key, flag) may ask for.
//!
//! This module is the one place the limits live; `docs/limits.md` is generated from
//! [`markdown_tables`] (a test checks that it is up to date). Sizes are checked *before*
//! anything is allocated or looped over, so a hostile header or flag gives an error naming the
//! file/line or key, the value and the limit, never a crash or a silent hang.
//!
//! The physical ranges are wide enough for every real SHPB rig and material, from soft polymer
//! foams to tungsten, and narrow enough to catch unit mistakes (a density in g/cm³, a stress in
//! MPa where Pa is expected) and values that would make a run meaningless or endless.

mod case;
mod docs;
mod options;
mod range;
mod read;
mod setup;
mod signals;
mod sizes;

pub use case::*;
pub use docs::markdown_tables;
pub use options::*;
pub use range::*;
pub use read::*;
pub use setup::*;
pub use signals::*;
pub use sizes::*;

#[cfg(test)]
mod tests {
    use super::docs::group_digits;
    use super::*;

    #[test]
    fn ranges_include_the_paper_values_and_exclude_unit_mistakes() {
        assert!(YOUNGS_MODULUS.contains(184e9) && !YOUNGS_MODULUS.contains(184.0));
        assert!(DENSITY.contains(7850.0) && !DENSITY.contains(7.85));
        assert!(YIELD_STRESS.contains(625.95e6) && !YIELD_STRESS.contains(625.95));
        assert!(SPECIMEN_HEIGHT.contains(4e-3) && !SPECIMEN_HEIGHT.contains(4.0 * 1000.0));
        assert!(POISSON_RATIO.contains(0.0) && !POISSON_RATIO.contains(0.5));
        assert!(!FRICTION.contains(f64::NAN) && !FRICTION.contains(f64::INFINITY));
        assert!(SAFETY.contains(1.0) && !SAFETY.contains(0.0));
    }

    #[test]
    fn messages_name_bounds_and_unit() {
        assert_eq!(YOUNGS_MODULUS.bounds(), ">= 1e6 and <= 1e13 Pa");
        assert_eq!(POISSON_RATIO.bounds(), ">= 0 and < 0.5");
        assert_eq!(FRICTION.bounds(), ">= 0 and <= 2");
        assert!(DENSITY.allowed().contains("g/cm³"));
        assert_eq!(group_digits(10_000_000), "10 000 000");
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(3e4), "3e4");
        assert_eq!(approx(3.2064040008e10), "3.21e10");
        assert_eq!(approx(0.123456), "0.123");
    }

    #[test]
    fn grid_estimate_of_the_paper_case_is_small_and_of_a_fine_grid_huge() {
        let paper = grid_nodes_estimate([4e-3; 3], [4e-4; 3]);
        assert_eq!(paper, 22.0 * 12.0 * 22.0);
        assert!(grid_nodes_estimate([4e-3; 3], [1e-7; 3]) > 1e14);
    }

    #[test]
    fn docs_limits_md_holds_the_current_tables() {
        let path = format!("{}/docs/limits.md", env!("CARGO_MANIFEST_DIR"));
        let doc = std::fs::read_to_string(&path).expect("documentation file");
        assert!(
            doc.contains(&markdown_tables()),
            "docs/limits.md is out of date; paste limits::markdown_tables() into it:\n{}",
            markdown_tables()
        );
    }

    #[test]
    fn read_text_refuses_oversized_files_and_drops_a_bom() {
        let path = std::env::temp_dir().join(format!("limits_read_{}.txt", std::process::id()));
        std::fs::write(&path, "\u{feff}a,b\r\n1,2\r\n").expect("write");
        assert_eq!(read_text(&path, 100).expect("read"), "a,b\r\n1,2\r\n");
        let err = read_text(&path, 5).expect_err("too large");
        assert!(err.to_string().contains("limit of 5 bytes"), "{err}");
        let _ = std::fs::remove_file(&path);
    }
}
