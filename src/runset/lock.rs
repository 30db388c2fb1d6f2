//! One writer per output directory: the lock file `.lock` holds its owner's pid; a lock
//! whose process is gone is stale and taken over. Temporary files of killed writers are
//! removed the same way.

use std::path::{Path, PathBuf};

use super::error::{ReproError, RunError};
use super::manifest::io_error;

/// The lock file's name.
pub const LOCK: &str = ".lock";

/// Whether process `pid` is alive (where `/proc` tells; elsewhere assumed alive).
fn pid_alive(pid: &str) -> bool {
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        return true;
    }
    pid.parse::<u32>().is_ok_and(|p| proc.join(p.to_string()).exists())
}

/// The exclusive right to write one output directory; released on drop.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Takes the lock of `dir` (creating it), or says who holds it. The lock file appears
    /// with its pid already in it (written to a temporary file, then hard-linked into place),
    /// so no other process can read it empty. The output directory must be on a file system
    /// with hard links (any local Unix one); elsewhere this is an I/O error naming the lock.
    pub fn acquire(dir: &Path) -> Result<Self, ReproError> {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let path = dir.join(LOCK);
        // Unique per call, so that two writers in one process never share a temporary file.
        static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // (`.NAME.tmp-PID`, the form `remove_stale_temp_files` reads.)
        let tmp = dir.join(format!(".lock-{call}.tmp-{}", std::process::id()));
        std::fs::write(&tmp, std::process::id().to_string()).map_err(io_error(&tmp))?;
        let result = (|| {
            for _ in 0..2 {
                match std::fs::hard_link(&tmp, &path) {
                    Ok(()) => return Ok(Self { path: path.clone() }),
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                        let pid = std::fs::read_to_string(&path).unwrap_or_default().trim().to_owned();
                        // Our own pid counts too: two writers in one process are still two.
                        if pid_alive(&pid) {
                            return Err(RunError::Locked {
                                dir: dir.to_path_buf(),
                                pid,
                                lock: path.clone(),
                            }
                            .into());
                        }
                        // The owner is gone (killed): the lock is stale.
                        std::fs::remove_file(&path).map_err(io_error(&path))?;
                    }
                    Err(e) => return Err(io_error(&path)(e)),
                }
            }
            Err(ReproError::Other(format!("{}: cannot take the lock", path.display())))
        })();
        let _ = std::fs::remove_file(&tmp);
        result
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Removes temporary files (`.NAME.tmp-PID`) of processes that are gone, in `dir` and its
/// subdirectories.
pub fn remove_stale_temp_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            remove_stale_temp_files(&p);
            continue;
        }
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some((_, pid)) = name.rsplit_once(".tmp-") {
            if name.starts_with('.') && !pid_alive(pid) {
                let _ = std::fs::remove_file(&p);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_live_lock_refuses_and_a_dead_one_is_taken_over() {
        // RUN.R6: a second writer is refused, also from this process; pid 1 is always alive;
        // a pid that cannot exist is stale and its lock is taken over.
        let dir = tempfile::tempdir().unwrap();
        let a = DirLock::acquire(dir.path()).unwrap();
        let locked = |r: Result<DirLock, ReproError>| matches!(r, Err(ReproError::Run(RunError::Locked { .. })));
        assert!(locked(DirLock::acquire(dir.path())));
        std::fs::write(dir.path().join(LOCK), "1").unwrap();
        assert!(locked(DirLock::acquire(dir.path())));
        std::fs::write(dir.path().join(LOCK), "4000000000").unwrap();
        let b = DirLock::acquire(dir.path()).unwrap();
        drop(b);
        assert!(!dir.path().join(LOCK).exists());
        drop(a);
    }
}
