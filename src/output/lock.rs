//! A results folder's lock: the file [`LOCK_FILE`] in the folder holds the process id of the one
//! process writing there. A second writer is refused, naming the holder; a lock left by a
//! process that no longer runs is taken over. Released (the file removed) when dropped.

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// The lock file inside a locked folder.
pub const LOCK_FILE: &str = ".shpb-study.lock";

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another running process holds the folder.
    #[error("{}: another shpb-study (process {pid}) is writing this folder; wait for it to end, or, if no such process runs, remove {}", .dir.display(), .path.display())]
    Held {
        /// The folder.
        dir: PathBuf,
        /// Its lock file.
        path: PathBuf,
        /// The holder's process id.
        pid: u32,
    },
    /// The lock file could not be written or read.
    #[error("{}: cannot lock it: {source}", .path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// A held lock on a folder; dropping it releases the folder.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

impl FolderLock {
    /// Lock `dir` (created if missing) for this process.
    pub fn acquire(dir: &Path) -> Result<FolderLock, LockError> {
        let path = dir.join(LOCK_FILE);
        let io = |source| LockError::Io { path: path.clone(), source };
        std::fs::create_dir_all(dir).map_err(io)?;
        let me = std::process::id();
        // Two attempts: the second after taking over a stale lock.
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    file.write_all(format!("{me}\n").as_bytes()).map_err(io)?;
                    file.sync_all().map_err(io)?;
                    return Ok(FolderLock { path });
                }
                Err(e) if e.kind() == ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io(e)),
            }
            match holder(&path) {
                Some(pid) if pid != me && is_running(pid) => {
                    return Err(LockError::Held { dir: dir.to_path_buf(), path, pid });
                }
                stale => take_over(&path, stale, me).map_err(io)?,
            }
        }
        let pid = holder(&path).unwrap_or(0);
        Err(LockError::Held { dir: dir.to_path_buf(), path, pid })
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        if holder(&self.path) == Some(std::process::id()) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// The process id in the lock file at `path`, if it holds one.
fn holder(path: &Path) -> Option<u32> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

/// Whether process `pid` runs (on Linux, its /proc entry; elsewhere every holder is assumed
/// to run).
fn is_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Remove the stale lock at `path` held by `stale`: moved aside first, and put back if another
/// process took it over meanwhile (its pid differs).
fn take_over(path: &Path, stale: Option<u32>, me: u32) -> std::io::Result<()> {
    let aside = path.with_extension(format!("stale{me}"));
    match std::fs::rename(path, &aside) {
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(()),
        other => other?,
    }
    if holder(&aside) == stale {
        std::fs::remove_file(&aside)
    } else {
        std::fs::rename(&aside, path)
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lock_{}_{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_runs_and_a_dead_holder_is_replaced() {
        let dir = scratch("held");
        // A live holder other than this process: the parent process (pid 1 at worst).
        let parent = std::os::unix::process::parent_id();
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(LOCK_FILE), format!("{parent}\n")).unwrap();
        let err = FolderLock::acquire(&dir).expect_err("held by the parent");
        assert!(err.to_string().contains(&format!("process {parent}")), "{err}");
        // A holder that does not run (pids beyond the kernel's pid_max of 4 194 304).
        std::fs::write(dir.join(LOCK_FILE), "4999999\n").unwrap();
        let lock = FolderLock::acquire(&dir).expect("stale lock taken over");
        assert_eq!(holder(&dir.join(LOCK_FILE)), Some(std::process::id()));
        drop(lock);
        assert!(!dir.join(LOCK_FILE).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
