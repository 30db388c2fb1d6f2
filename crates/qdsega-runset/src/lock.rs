//! One writer per output directory: the lock file `.lock` holds its owner's pid, host and a
//! token unique to the acquisition (`PID HOST TOKEN`; older locks hold `PID` or `PID HOST`).
//! A lock of this host whose process is gone (no such process, or a zombie nobody reaped)
//! is stale and taken over; a lock of another host is never taken over (its process cannot
//! be seen from here), only reported. A lock file that does not read as `PID [HOST
//! [TOKEN]]` is corrupt: no writer writes one (a lock appears whole, linked from a complete
//! temporary file), so it is reported with its path and taken over only once it is older
//! than [`CORRUPT_LOCK_AGE`].
//!
//! A takeover is atomic: the writer first claims the stale lock by hard-linking it to a
//! name derived from its content (`.lock-takeover-HASH.tmp-PID`), which only one writer can
//! create; through the claim it reads what the lock held when it claimed it, and removes
//! the lock only if that is still the stale content (no one but the claimant removes a
//! stale lock, so the lock is then still that file). A writer that raced it and lost finds
//! the claim taken, or claims the winner's lock and sees that it is not the stale one, and
//! touches nothing. A claim older than [`CLAIM_AGE`] is of a writer that died while taking
//! over, and is removed. Temporary files of killed writers are removed the same way, under
//! the lock.

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use super::error::{ReproError, RunError};
use super::manifest::{host_name, io_error, sha256_hex};

/// The lock file's name.
pub const LOCK: &str = ".lock";

/// The age from which a corrupt lock file is taken over: far longer than any writer of
/// this format takes to replace a lock it found (microseconds), and short enough that a
/// stray file does not block a directory for days.
pub const CORRUPT_LOCK_AGE: Duration = Duration::from_secs(3600);

/// The age from which a takeover's claim is abandoned (its writer died while taking over).
pub const CLAIM_AGE: Duration = Duration::from_secs(10);

/// Whether process `pid` of this host is alive (where `/proc` tells; elsewhere assumed
/// alive). A zombie (state `Z`) or dead (`X`) process is gone: it was killed and only
/// waits for its parent to reap it, which a container's first process may never do.
pub fn pid_alive(pid: &str) -> bool {
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        return true;
    }
    let Ok(p) = pid.parse::<u32>() else {
        return false;
    };
    let Ok(stat) = std::fs::read_to_string(proc.join(p.to_string()).join("stat")) else {
        return proc.join(p.to_string()).exists();
    };
    // `PID (COMM) STATE …`; COMM may hold spaces and parentheses, so the state follows the
    // last `)`.
    let state = stat
        .rsplit_once(')')
        .and_then(|(_, rest)| rest.trim_start().chars().next());
    !matches!(state, Some('Z' | 'X' | 'x'))
}

/// Who a lock file names.
#[derive(Debug, PartialEq)]
enum Owner {
    /// A pid and, when written with one, its host.
    Pid(String, Option<String>),
    /// Nothing that reads as `PID [HOST [TOKEN]]`.
    Corrupt,
}

fn owner(text: &str) -> Owner {
    let parts: Vec<&str> = text.split_whitespace().collect();
    match parts.as_slice() {
        [pid, rest @ ..] if rest.len() <= 2 && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) => {
            Owner::Pid((*pid).to_owned(), rest.first().map(|h| (*h).to_owned()))
        }
        _ => Owner::Corrupt,
    }
}

/// `d` in words (seconds, minutes or hours).
pub(crate) fn age_text(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..120 => format!("{s} s"),
        120..7200 => format!("{} minutes", s / 60),
        _ => format!("{} hours", s / 3600),
    }
}

/// How long ago `path` was last modified (0 if that cannot be told).
fn age(path: &Path) -> Duration {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .unwrap_or_default()
}

/// How long ago the claim `path` was made: its inode's change time, which a hard link sets
/// (its modification time is the stale lock's); 0 if that cannot be told.
fn claim_age(path: &Path) -> Duration {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let Ok(m) = std::fs::metadata(path) else {
            return Duration::ZERO;
        };
        let now = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Duration::from_secs(now.saturating_sub(u64::try_from(m.ctime()).unwrap_or(u64::MAX)))
    }
    #[cfg(not(unix))]
    {
        age(path)
    }
}

/// Whether the lock at `path` of `dir`, holding `text`, is stale (may be taken over);
/// otherwise the refusal that names its owner.
fn judge(dir: &Path, path: &Path, text: &str, host: &str) -> Result<(), ReproError> {
    match owner(text) {
        Owner::Pid(pid, Some(theirs)) if theirs != host => Err(RunError::LockedElsewhere {
            dir: dir.to_path_buf(),
            pid,
            host: theirs,
            lock: path.to_path_buf(),
        }
        .into()),
        // Our own pid counts too: two writers in one process are still two.
        Owner::Pid(pid, _) if pid_alive(&pid) => Err(RunError::Locked {
            dir: dir.to_path_buf(),
            pid,
            lock: path.to_path_buf(),
        }
        .into()),
        Owner::Pid(..) => Ok(()),
        Owner::Corrupt => {
            let age = age(path);
            if age > CORRUPT_LOCK_AGE {
                return Ok(());
            }
            Err(RunError::LockCorrupt {
                lock: path.to_path_buf(),
                text: qdsega::config::clip(text.trim(), 60),
                age: age_text(age),
                after: age_text(CORRUPT_LOCK_AGE),
            }
            .into())
        }
    }
}

/// Removes the stale lock `path` of `dir` if it still holds `stale` (module docs): claims
/// it, checks the claim, removes it. Returns having removed it or having found that another
/// writer is taking it over or has taken it; the caller tries its lock again either way.
fn take_over(dir: &Path, path: &Path, stale: &str) -> Result<(), ReproError> {
    let pid = match owner(stale) {
        Owner::Pid(pid, _) => pid,
        Owner::Corrupt => "0".to_owned(),
    };
    // Named by the stale content, so that only one writer claims it; `.NAME.tmp-PID` with
    // the gone owner's pid, so that a claim left by a killed writer is a stale temporary
    // file ([`remove_stale_temp_files`]).
    let claim = dir.join(format!(
        ".lock-takeover-{}.tmp-{pid}",
        &sha256_hex(stale.as_bytes())[..16]
    ));
    match std::fs::hard_link(path, &claim) {
        Ok(()) => {}
        // The stale lock is gone already.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            if claim_age(&claim) > CLAIM_AGE {
                let _ = std::fs::remove_file(&claim);
            } else {
                std::thread::sleep(Duration::from_millis(1));
            }
            return Ok(());
        }
        Err(e) => return Err(io_error(path)(e)),
    }
    // What the lock held when it was claimed: the stale lock, or a lock another writer put
    // in its place after taking it over (then nothing is removed).
    let claimed = std::fs::read_to_string(&claim).unwrap_or_default();
    let result = if claimed == stale {
        match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_error(path)(e)),
            _ => Ok(()),
        }
    } else {
        Ok(())
    };
    let _ = std::fs::remove_file(&claim);
    result
}

/// The exclusive right to write one output directory; released on drop.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    /// What this lock's file holds (its token makes it unique).
    content: String,
}

impl DirLock {
    /// Takes the lock of `dir` (creating it), or says who holds it. The lock file appears
    /// with its content already in it (written to a temporary file, then hard-linked into
    /// place), so no other process can read it empty. The output directory must be on a
    /// file system with hard links (any local Unix one); elsewhere this is an I/O error
    /// naming the lock.
    pub fn acquire(dir: &Path) -> Result<Self, ReproError> {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let path = dir.join(LOCK);
        // Unique per call, so that two writers in one process never share a temporary file
        // or a token.
        static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let me = std::process::id();
        // (`.NAME.tmp-PID`, the form `remove_stale_temp_files` reads.)
        let tmp = dir.join(format!(".lock-{call}.tmp-{me}"));
        let host = host_name();
        let nanos = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let content = format!("{me} {host} {nanos:x}-{call}\n");
        std::fs::write(&tmp, &content).map_err(io_error(&tmp))?;
        let result = (|| {
            for _ in 0..64 {
                match std::fs::hard_link(&tmp, &path) {
                    Ok(()) => {
                        return Ok(Self {
                            path: path.clone(),
                            content: content.clone(),
                        })
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                    Err(e) => return Err(io_error(&path)(e)),
                }
                let text = match std::fs::read_to_string(&path) {
                    Ok(t) => t,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                    Err(e) => return Err(io_error(&path)(e)),
                };
                judge(dir, &path, &text, &host)?;
                take_over(dir, &path, &text)?;
            }
            Err(RunError::LockContested { lock: path.clone() }.into())
        })();
        let _ = std::fs::remove_file(&tmp);
        result
    }

    /// Checks that the lock file still names this lock (no other writer took the directory
    /// over, e.g. after a user removed the lock by hand).
    pub fn ensure_held(&self) -> Result<(), ReproError> {
        match std::fs::read_to_string(&self.path) {
            Ok(t) if t == self.content => Ok(()),
            _ => Err(RunError::LockLost {
                lock: self.path.clone(),
            }
            .into()),
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Only our own lock: one that replaced it is another writer's.
        if std::fs::read_to_string(&self.path).is_ok_and(|t| t == self.content) {
            let _ = std::fs::remove_file(&self.path);
        }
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

    #[test]
    fn the_lock_names_its_host_and_another_hosts_lock_is_never_taken() {
        // RUN.R15: the lock holds pid and host; a lock of another host is refused naming
        // both, even when its pid is not alive here; a lock without a host (older form) is
        // this host's.
        let dir = tempfile::tempdir().unwrap();
        let a = DirLock::acquire(dir.path()).unwrap();
        let text = std::fs::read_to_string(dir.path().join(LOCK)).unwrap();
        assert!(
            text.starts_with(&format!("{} {} ", std::process::id(), host_name())),
            "{text}"
        );
        drop(a);
        std::fs::write(dir.path().join(LOCK), "4000000000 another-node-17\n").unwrap();
        let e = DirLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(e.contains("another-node-17") && e.contains("4000000000"), "{e}");
        assert!(dir.path().join(LOCK).exists(), "another host's lock was removed");
        std::fs::write(dir.path().join(LOCK), "4000000000").unwrap();
        drop(DirLock::acquire(dir.path()).unwrap());
    }

    #[test]
    fn a_zombie_does_not_hold_the_lock() {
        // RUN.R16: a killed writer that is a zombie (not yet reaped) holds no lock.
        let mut child = std::process::Command::new("sleep").arg("60").spawn().unwrap();
        let pid = child.id().to_string();
        assert!(pid_alive(&pid));
        child.kill().unwrap();
        // Not reaped: the child is a zombie until `wait`.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while pid_alive(&pid) && std::time::Instant::now() < deadline {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(LOCK), format!("{pid} {}\n", host_name())).unwrap();
        let taken = DirLock::acquire(dir.path());
        child.wait().unwrap();
        assert!(taken.is_ok(), "a zombie's lock was not taken over: {taken:?}");
    }

    #[test]
    fn a_lock_that_does_not_parse_is_corrupt_and_taken_over_only_when_old() {
        // RUN.R20: a lock file that does not hold `PID [HOST]` is reported as corrupt, with
        // its path (not as another host's lock), and left in place; once it is older than
        // the stated age it is taken over.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(LOCK);
        for text in ["garbage text", "", "12x vm", "1 vm extra words"] {
            std::fs::write(&path, text).unwrap();
            let e = DirLock::acquire(dir.path()).unwrap_err().to_string();
            assert!(
                e.contains("corrupt") && e.contains(&path.display().to_string()),
                "{text:?}: {e}"
            );
            assert!(!e.contains("on host"), "{text:?}: {e}");
            assert!(path.exists(), "{text:?}: a corrupt lock was removed");
        }
        std::fs::write(&path, "garbage text").unwrap();
        let old = std::time::SystemTime::now() - std::time::Duration::from_secs(2 * 3600);
        std::fs::File::options()
            .write(true)
            .open(&path)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let lock = DirLock::acquire(dir.path()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!("{} {}", std::process::id(), host_name())),
            "{text}"
        );
        drop(lock);
    }

    #[test]
    fn a_stale_lock_is_taken_over_by_one_writer_only() {
        // RUN.R21: writers racing for a stale lock (a dead pid of this host): exactly one
        // takes it over, in each of 60 races of 6 writers; the others are refused, and the
        // lock file names the winner.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(LOCK);
        for race in 0..60 {
            std::fs::write(&path, format!("4000000000 {}\n", host_name())).unwrap();
            let barrier = std::sync::Barrier::new(6);
            let held: Vec<Option<DirLock>> = std::thread::scope(|s| {
                let handles: Vec<_> = (0..6)
                    .map(|_| {
                        s.spawn(|| {
                            barrier.wait();
                            DirLock::acquire(dir.path()).ok()
                        })
                    })
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap()).collect()
            });
            let winners = held.iter().filter(|l| l.is_some()).count();
            assert_eq!(winners, 1, "race {race}: {winners} writers hold the lock");
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text.starts_with(&std::process::id().to_string()), "race {race}: {text}");
            drop(held);
            assert!(!path.exists(), "race {race}: the winner's lock was not removed");
        }
    }
}
