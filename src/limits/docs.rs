//! The tables of docs/limits.md.

use super::{CASE_RANGES, COUNTS, FE_RANGES, OPTION_RANGES, SETUP_RANGES, SIGNAL_CHECKS};

/// The markdown tables of docs/limits.md: physical ranges of the case and the setup file, the
/// plausibility checks of signals and curves, then sizes and counts.
pub fn markdown_tables() -> String {
    let mut text = String::new();
    for (title, ranges) in [
        ("Case file (`run`, `sweep`; the specimen range also holds for `mesh --diameter/--height`)", &CASE_RANGES[..]),
        ("Setup file (`analyze --setup`)", &SETUP_RANGES[..]),
        ("Finite-element referee (`fe-reference`)", &FE_RANGES[..]),
        ("Options (`calibrate --model`, `export`, `curve`)", &OPTION_RANGES[..]),
    ] {
        text += &format!("#### {title}\n\n| key | unit | allowed range | why |\n| --- | --- | --- | --- |\n");
        for r in ranges {
            let bounds = r.bounds_without_unit();
            text += &format!("| `{}` | {} | {} | {} |\n", r.key, r.unit, bounds, r.why);
        }
        text += "\n";
    }
    text += "#### Signals (`analyze`) and curves (`calibrate`)\n\n";
    text += "| column | rule | why |\n| --- | --- | --- |\n";
    for (column, rule, why) in SIGNAL_CHECKS {
        text += &format!("| {column} | {rule} | {why} |\n");
    }
    text += "\n#### Sizes and counts\n\n| size or count | at most | why |\n| --- | --- | --- |\n";
    for c in &COUNTS {
        text += &format!("| {} | {} | {} |\n", c.source, group_digits(c.max), c.why);
    }
    text
}

/// `10000000` as `10 000 000`.
pub(super) fn group_digits(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}
