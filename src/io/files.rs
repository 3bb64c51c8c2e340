//! Every file the program writes goes through here: only regular files, written to a temporary
//! file beside the target and renamed over it, so a reader never sees half a file and a failure
//! leaves the old one intact. A symbolic link is followed and its target replaced; a folder, a
//! device, a FIFO or a socket is refused before any work, and so is a read-only file (make it
//! writable to have it replaced). A replaced file keeps its permissions (and its owner where the
//! process may set it). Temporary files are removed on every error path, and on every
//! terminating signal a process can catch once [`remove_temporaries_on_signal`] is installed;
//! SIGXFSZ (a write past `ulimit -f`) is then ignored, so the write fails and cleans up.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary files not yet renamed, for the signal handler to remove.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Why a path cannot be written; the message names the path.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("cannot write {path}: {why}")]
    Refused { path: String, why: String },
    #[error("cannot write {path}: {source}")]
    Io { path: String, source: io::Error },
}

impl From<FileError> for io::Error {
    fn from(e: FileError) -> io::Error {
        match e {
            FileError::Io { source, .. } => source,
            FileError::Refused { why, .. } => io::Error::new(io::ErrorKind::InvalidInput, why),
        }
    }
}

/// Where a write to `path` lands: the path itself, or a symbolic link's final target. `Err`
/// where that is not a regular file or its folder does not exist.
pub fn resolve_output(path: &Path) -> Result<PathBuf, FileError> {
    let shown = path.display().to_string();
    let refuse = |why: String| FileError::Refused {
        path: shown.clone(),
        why,
    };
    if path.as_os_str().is_empty() {
        return Err(refuse("the file name is empty".into()));
    }
    let mut target = path.to_path_buf();
    // follow links by hand: a dangling one names the file it would create
    for _ in 0..40 {
        match fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = fs::read_link(&target).map_err(|e| refuse(e.to_string()))?;
                target = match target.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            Ok(m) if m.is_file() => return Ok(target),
            Ok(m) if m.is_dir() => return Err(refuse("it is a folder".into())),
            Ok(_) => {
                return Err(refuse(
                    "it is not a regular file (a device, FIFO or socket)".into(),
                ));
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                let dir = parent_dir(&target);
                return match fs::metadata(dir) {
                    Ok(m) if m.is_dir() => Ok(target),
                    Ok(_) => Err(refuse(format!("{} is not a folder", dir.display()))),
                    Err(_) => Err(refuse(format!(
                        "the folder {} does not exist",
                        dir.display()
                    ))),
                };
            }
            Err(e) => return Err(refuse(e.to_string())),
        }
    }
    Err(refuse("too many levels of symbolic links".into()))
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether two outputs would land in the same file.
pub fn same_output(a: &Path, b: &Path) -> bool {
    let key = |p: &Path| -> Option<PathBuf> {
        let t = resolve_output(p).ok()?;
        let dir = fs::canonicalize(parent_dir(&t)).ok()?;
        Some(dir.join(t.file_name()?))
    };
    match (key(a), key(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// A file being written: bytes go to a temporary file beside the target; [`AtomicFile::commit`]
/// renames it over the target. Dropped uncommitted, the temporary file is removed.
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
    shown: String,
}

impl AtomicFile {
    /// Checks `path` and creates the temporary file now, so a bad path fails before any work.
    pub fn create(path: &Path) -> Result<AtomicFile, FileError> {
        let target = resolve_output(path)?;
        let shown = path.display().to_string();
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| FileError::Refused {
                path: shown.clone(),
                why: "it names no file".into(),
            })?;
        let existing = match fs::metadata(&target) {
            Ok(m) if m.permissions().readonly() => {
                return Err(FileError::Refused {
                    path: shown,
                    why: "it is read-only (make it writable to have it replaced)".into(),
                });
            }
            Ok(m) => Some(m),
            Err(_) => None,
        };
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = parent_dir(&target).join(format!(".{name}.tmp-{}-{n}", std::process::id()));
        let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
        let file = File::create(&tmp).map_err(|source| FileError::Io {
            path: shown.clone(),
            source,
        })?;
        pending.push(tmp.clone());
        drop(pending);
        let io = |source| FileError::Io {
            path: shown.clone(),
            source,
        };
        if let Some(m) = existing {
            // the new file takes the old one's place, so it takes its permissions and owner
            let kept = keep_owner(&file, &m).and_then(|()| file.set_permissions(m.permissions()));
            if let Err(e) = kept {
                let _ = fs::remove_file(&tmp);
                PENDING
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .retain(|p| p != &tmp);
                return Err(io(e));
            }
        }
        Ok(AtomicFile {
            target,
            tmp,
            file: Some(BufWriter::new(file)),
            shown,
        })
    }

    /// Flushes, syncs and renames the file into place (and syncs its folder, so the new name
    /// survives a crash).
    pub fn commit(mut self) -> Result<(), FileError> {
        let io = |source| FileError::Io {
            path: self.shown.clone(),
            source,
        };
        let Some(buf) = self.file.take() else {
            return Ok(());
        };
        let file = buf.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
        fs::rename(&self.tmp, &self.target).map_err(io)?;
        pending.retain(|p| p != &self.tmp);
        drop(pending);
        // best effort: not every platform can open a folder to sync it
        if let Ok(d) = File::open(parent_dir(&self.target)) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.file {
            Some(f) => f.write(buf).map_err(|e| named(&self.shown, e)),
            None => Err(io::Error::other("the file is already committed")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.file {
            Some(f) => f.flush().map_err(|e| named(&self.shown, e)),
            None => Ok(()),
        }
    }
}

/// An error of writing `path`, which its message names (a full disk, `ulimit -f`).
fn named(path: &str, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{path}: {e}"))
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
            let _ = fs::remove_file(&self.tmp);
            pending.retain(|p| p != &self.tmp);
        }
    }
}

/// Gives `file` the owner of `old` where this process may; a user who may not (someone else's
/// file in a shared folder) keeps ownership of the new file, as with any editor's save.
#[cfg(unix)]
fn keep_owner(file: &File, old: &fs::Metadata) -> io::Result<()> {
    use std::os::unix::fs::MetadataExt;
    let mine = file.metadata()?;
    if (mine.uid(), mine.gid()) != (old.uid(), old.gid()) {
        let _ = std::os::unix::fs::fchown(file, Some(old.uid()), Some(old.gid()));
    }
    Ok(())
}

#[cfg(not(unix))]
fn keep_owner(_: &File, _: &fs::Metadata) -> io::Result<()> {
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|source| FileError::Io {
        path: path.display().to_string(),
        source,
    })?;
    f.commit()
}

/// Reads a text file of at most `limit` bytes; a larger one is refused unread, and so is
/// anything but a regular file (a FIFO would block the open, a device never end).
pub fn read_limited(path: &Path, limit: u64) -> Result<String, String> {
    use std::io::Read;
    match fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(format!("cannot read {}: it is a folder", path.display()));
        }
        Ok(m) if !m.is_file() => {
            return Err(format!(
                "cannot read {}: it is not a regular file (a device, FIFO or socket)",
                path.display()
            ));
        }
        Ok(_) => {}
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    }
    let file = File::open(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut text = String::new();
    file.take(limit + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if text.len() as u64 > limit {
        return Err(format!(
            "{} is larger than {} KiB, the most a file of this kind may have",
            path.display(),
            limit / 1024
        ));
    }
    Ok(text)
}

/// On a terminating signal (SIGTERM, SIGINT, SIGHUP of a closed terminal or dropped ssh
/// session, SIGQUIT, SIGUSR1/2, SIGALRM, SIGXCPU of a CPU limit), removes every temporary file
/// not yet renamed, then exits with 128 + the signal's number; SIGXFSZ is ignored so that a write
/// past the size limit fails as an error and cleans up. For the command line; the window closes
/// cleanly instead.
#[cfg(unix)]
pub fn remove_temporaries_on_signal() {
    use signal_hook::consts::{
        SIGALRM, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ,
    };
    let _ = signal_hook::flag::register(
        SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    let Ok(mut signals) = signal_hook::iterator::Signals::new([
        SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU,
    ]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
            for p in pending.iter() {
                let _ = fs::remove_file(p);
            }
            std::process::exit(128 + sig);
        }
    });
}

#[cfg(not(unix))]
pub fn remove_temporaries_on_signal() {}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("damper-files-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn a_write_replaces_the_file_and_leaves_no_temporary() {
        let d = scratch("replace");
        let p = d.join("out.txt");
        fs::write(&p, "old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
        assert!(leftovers(&d).is_empty());
        // dropped before commit: the old file stays, the temporary goes
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"half").unwrap();
        assert_eq!(leftovers(&d).len(), 1);
        drop(f);
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
        assert!(leftovers(&d).is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_folders_refused() {
        let d = scratch("links");
        let real = d.join("real.txt");
        fs::write(&real, "x").unwrap();
        let link = d.join("link.txt");
        std::os::unix::fs::symlink("real.txt", &link).unwrap();
        write_atomic(&link, b"through").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(&real).unwrap(), "through");
        assert!(same_output(&link, &real));
        assert!(!same_output(&link, &d.join("other.txt")));
        let e = write_atomic(&d, b"x").unwrap_err().to_string();
        assert!(e.contains("folder"), "{e}");
        let e = write_atomic(&d.join("no/such/x.txt"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not exist"), "{e}");
        let e = write_atomic(Path::new("/dev/null"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }

    #[test]
    fn large_files_are_refused_unread() {
        let d = scratch("large");
        let p = d.join("big.toml");
        fs::write(&p, vec![b'['; 3000]).unwrap();
        assert!(
            read_limited(&p, 1024)
                .unwrap_err()
                .contains("larger than 1 KiB")
        );
        assert_eq!(read_limited(&p, 4096).unwrap().len(), 3000);
        // exactly at the limit is read, one byte past it is not
        assert_eq!(read_limited(&p, 3000).unwrap().len(), 3000);
        assert!(read_limited(&p, 2999).is_err());
    }

    #[cfg(unix)]
    #[test]
    fn reading_refuses_what_is_not_a_regular_file_without_blocking() {
        let d = scratch("read-special");
        let e = read_limited(&d, 1024).unwrap_err();
        assert!(e.contains("folder"), "{e}");
        // a FIFO with no writer: opening it would block for ever
        let fifo = d.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_limited(&fifo, 1024).unwrap_err();
            assert!(e.contains("not a regular file"), "{e}");
        }
        let e = read_limited(Path::new("/dev/zero"), 1024).unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
        let e = read_limited(&d.join("missing.toml"), 1024).unwrap_err();
        assert!(e.contains("missing.toml"), "{e}");
    }
}
