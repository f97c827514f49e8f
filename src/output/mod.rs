//! Writers only: atomic file writes, CSV text, tables (CSV, Parquet), ParaView snapshots
//! (VTU/PVD), plots (PNG/SVG), pictures of cell fields (PNG), self-contained HTML pages, the
//! lock of a results folder, and numbers as a person reads them (`number`).
//! Nothing here knows of cases or studies.

pub mod csv;
pub(crate) mod frame;
pub(crate) mod html;
pub(crate) mod lock;
pub(crate) mod number;
pub mod picture;
pub mod plot;
pub mod vtu;

pub use lock::LOCK_FILE;

use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically: write a temporary sibling, flush it to disk, then rename.
/// A reader (or a crash) never sees a half-written file.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The file (not a folder) at `dir` or at one of its parents, if one is there: what stops
/// `create_dir_all(dir)`.
pub(crate) fn file_in_the_way(dir: &Path) -> Option<&Path> {
    dir.ancestors()
        .filter(|p| !p.as_os_str().is_empty())
        .find(|p| std::fs::metadata(p).is_ok_and(|m| !m.is_dir()))
}

/// Remove the files `names` from `dir`; a file that is not there is fine.
pub(crate) fn remove_files<'a>(
    dir: &Path,
    names: impl IntoIterator<Item = &'a str>,
) -> std::io::Result<()> {
    for name in names {
        match std::fs::remove_file(dir.join(name)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    Ok(())
}
