//! Writing output files so that a reader never sees part of one, and a failed run leaves the old
//! files as they were: each file goes to a temporary beside its target, is flushed, and is
//! renamed over the target only when every file of the run has been written.
//!
//! [`Staging`] is that mechanism; [`write_atomic`], [`write_all_atomic`] and [`write_files`]
//! are its common uses. A run that renders its files one by one hands each to the staging as it
//! comes, so that the flushes (which wait on the disk) overlap the rendering of the rest.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use super::FormatError;

/// Files being replaced all or nothing, as far as a file system allows.
///
/// [`Staging::put`] writes a file's bytes to a temporary next to it and flushes it to disk;
/// nothing is renamed until [`Staging::commit`]. Dropping a staging without committing (an error
/// elsewhere in the run) removes its temporaries, so every target stays as it was and no
/// temporary is left behind. `put` may be called from several threads at once.
#[derive(Debug, Default)]
pub struct Staging {
    /// (target, temporary) of every file put, in the order they came.
    staged: Mutex<Vec<(PathBuf, PathBuf)>>,
    /// The folder this staging made, removed again if it is dropped uncommitted.
    made: Option<PathBuf>,
}

impl Staging {
    /// An empty staging.
    pub fn new() -> Self {
        Staging::default()
    }

    /// An empty staging for files in the folder `out`, made (with its parents) if it is not
    /// there; a folder made here is removed again if the staging is dropped uncommitted.
    pub fn in_folder(out: &Path) -> Result<Self, FormatError> {
        let made = (!out.exists()).then(|| out.to_path_buf());
        create_folder(out)?;
        Ok(Staging {
            staged: Mutex::default(),
            made,
        })
    }

    /// Writes `bytes` to a temporary beside `path` and flushes it; the target is replaced at
    /// [`Staging::commit`].
    pub fn put(&self, path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
        let tmp = write_temporary(path, bytes)?;
        self.lock().push((path.to_path_buf(), tmp));
        Ok(())
    }

    /// Renames every temporary over its target, in the order `order` gives (every staged target
    /// once; by default the order they were put), then flushes their folders so that the
    /// renames survive a crash.
    ///
    /// Renames within a folder practically never fail; if one does, the remaining temporaries
    /// are removed and the error ([`FormatError::PartlyReplaced`]) lists the targets already
    /// replaced.
    pub fn commit(mut self, order: Option<&[PathBuf]>) -> Result<(), FormatError> {
        self.made = None;
        let mut staged = std::mem::take(&mut *self.lock());
        if let Some(order) = order {
            staged.sort_by_key(|(path, _)| order.iter().position(|p| p == path));
        }
        let mut replaced = Vec::new();
        for (i, (path, tmp)) in staged.iter().enumerate() {
            if let Err(source) = rename_only(tmp, path) {
                for (_, rest) in &staged[i + 1..] {
                    let _ = fs::remove_file(rest);
                }
                let path = path.clone();
                return Err(if replaced.is_empty() {
                    FormatError::Io { path, source }
                } else {
                    FormatError::PartlyReplaced {
                        path,
                        source,
                        replaced,
                    }
                });
            }
            replaced.push(path.clone());
        }
        // One flush per folder makes every rename in it durable.
        let mut folders: Vec<&Path> = staged.iter().map(|(p, _)| folder_of(p)).collect();
        folders.sort();
        folders.dedup();
        for f in folders {
            sync_folder(f);
        }
        Ok(())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<(PathBuf, PathBuf)>> {
        // A panic while holding the lock leaves a list that is still whole.
        self.staged.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Drop for Staging {
    /// Removes the temporaries of a staging that was not committed, and the folder if it made
    /// it (only when empty: nothing of anyone else's goes).
    fn drop(&mut self) {
        for (_, tmp) in self.lock().drain(..) {
            let _ = fs::remove_file(tmp);
        }
        if let Some(folder) = &self.made {
            let _ = fs::remove_dir(folder);
        }
    }
}

/// Replace `path` by `bytes` atomically: write a temporary file in the same folder, flush it to
/// disk, and rename it over the target.
///
/// A rename within one folder is atomic on POSIX file systems (and replaces the target on
/// Windows), so at no moment does `path` hold part of the new contents; on any error the
/// temporary file is removed and the old target, if any, is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes rendered files (path, bytes) all or nothing through [`write_all_atomic`], making the
/// folder `out` first if needed.
pub fn write_files(files: &[(PathBuf, Vec<u8>)], out: &Path) -> Result<(), FormatError> {
    create_folder(out)?;
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    write_all_atomic(&refs)
}

/// Makes the folder `out` (and its parents) if it is not there.
fn create_folder(out: &Path) -> Result<(), FormatError> {
    fs::create_dir_all(out).map_err(|source| FormatError::Io {
        path: out.to_path_buf(),
        source,
    })
}

/// Replace several files all or nothing through one [`Staging`]: every temporary file is
/// written and flushed before the first rename, so a failure while writing (no space, a missing
/// folder) leaves every target as it was and no temporary behind.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), FormatError> {
    let staging = Staging::new();
    // The temporaries are written and flushed side by side: each flush waits on the disk, and
    // the file system commits concurrent flushes together. One file needs no thread.
    let written: Vec<Result<(), FormatError>> = match files {
        [(path, bytes)] => vec![staging.put(path, bytes)],
        _ => std::thread::scope(|scope| {
            let handles: Vec<_> = files
                .iter()
                .map(|(path, bytes)| {
                    let staging = &staging;
                    scope.spawn(move || staging.put(path, bytes))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a writer thread does not panic"))
                .collect()
        }),
    };
    if let Some(e) = written.into_iter().find_map(Result::err) {
        return Err(e);
    }
    let order: Vec<PathBuf> = files.iter().map(|(p, _)| p.to_path_buf()).collect();
    staging.commit(Some(&order))
}

/// Distinguishes temporaries of concurrent writes from one process.
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write `bytes` to a fresh temporary file next to `path` and flush it to disk; return its path.
fn write_temporary(path: &Path, bytes: &[u8]) -> Result<PathBuf, FormatError> {
    let io_err = |source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let folder = folder_of(path);
    // Hidden, and unique per process and write, so that concurrent writers never share one.
    let n = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    let tmp = folder.join(tmp_name);
    // create_new: never follow or clobber something that is already there.
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_err)?;
    let written = file.write_all(bytes).and_then(|()| file.sync_all());
    drop(file);
    if let Err(source) = written {
        let _ = fs::remove_file(&tmp);
        return Err(io_err(source));
    }
    Ok(tmp)
}

/// Rename the temporary over the target; remove the temporary if that fails.
fn rename_only(tmp: &Path, path: &Path) -> std::io::Result<()> {
    fs::rename(tmp, path).inspect_err(|_| {
        let _ = fs::remove_file(tmp);
    })
}

/// The folder a file is in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => Path::new("."),
    }
}

/// Flush a folder's entries to disk. Opening a folder for fsync works on Unix only; elsewhere
/// the renames are still atomic, just not known to be durable.
fn sync_folder(folder: &Path) {
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listing(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_staging_dropped_uncommitted_leaves_the_old_files_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
        fs::write(&a, "old a").unwrap();
        {
            let staging = Staging::new();
            staging.put(&a, b"new a").unwrap();
            staging.put(&b, b"new b").unwrap();
            assert_eq!(listing(dir.path()).len(), 3, "two temporaries beside a.txt");
            assert_eq!(
                fs::read_to_string(&a).unwrap(),
                "old a",
                "nothing renamed yet"
            );
        }
        assert_eq!(listing(dir.path()), ["a.txt"]);
        assert_eq!(fs::read_to_string(&a).unwrap(), "old a");
    }

    #[test]
    fn a_folder_the_staging_made_goes_with_it_unless_committed() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("new").join("out");
        {
            let staging = Staging::in_folder(&out).unwrap();
            staging.put(&out.join("a.txt"), b"a").unwrap();
        }
        assert!(
            !out.exists(),
            "an uncommitted staging leaves no folder it made"
        );
        let staging = Staging::in_folder(&out).unwrap();
        staging.put(&out.join("a.txt"), b"a").unwrap();
        staging.commit(None).unwrap();
        assert_eq!(listing(&out), ["a.txt"]);
        // A folder that was there stays, uncommitted or not.
        drop(Staging::in_folder(&out).unwrap());
        assert_eq!(listing(&out), ["a.txt"]);
    }

    #[test]
    fn a_committed_staging_replaces_every_file_from_any_thread() {
        let dir = tempfile::tempdir().unwrap();
        let paths: Vec<PathBuf> = (0..6).map(|i| dir.path().join(format!("f{i}"))).collect();
        fs::write(&paths[0], "old").unwrap();
        let staging = Staging::new();
        std::thread::scope(|scope| {
            for (i, p) in paths.iter().enumerate() {
                let staging = &staging;
                scope.spawn(move || staging.put(p, format!("new {i}").as_bytes()).unwrap());
            }
        });
        staging.commit(Some(&paths)).unwrap();
        assert_eq!(listing(dir.path()), ["f0", "f1", "f2", "f3", "f4", "f5"]);
        for (i, p) in paths.iter().enumerate() {
            assert_eq!(fs::read_to_string(p).unwrap(), format!("new {i}"));
        }
    }
}
