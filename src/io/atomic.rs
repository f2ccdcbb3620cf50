//! Files replaced whole: written beside their place under another name, then moved into it
//! ([`place`]), so that a reader never finds a part of one there.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary files made by this process so far (their names must differ).
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// A fresh name beside `path`: `.NAME.PID.K.tmp` in the same directory.
fn temporary(path: &Path) -> std::io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("'{}' names no file", path.display()),
        )
    })?;
    let k = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(".{}.{}.{k}.tmp", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(tmp))
}

/// A file being written beside its place under a temporary name (`.NAME.PID.K.tmp`, same
/// directory, so same file system), moved into its place whole by [`Staged::commit`]. Dropped
/// uncommitted (an error on the way), the temporary file is removed and the place is untouched.
pub struct Staged {
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staged {
    /// Create the temporary file for `path` (its directory must exist); write into the returned
    /// file, then [`Staged::commit`] it.
    pub fn create(path: &Path) -> std::io::Result<(Self, File)> {
        let tmp = temporary(path)?;
        let file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        let staged = Self {
            tmp,
            target: path.to_path_buf(),
            committed: false,
        };
        Ok((staged, file))
    }

    /// Sync `file` (the one [`Staged::create`] returned, fully written) and rename it over the
    /// place: an existing file is replaced (the caller decides whether it may be); a symlink at
    /// the place is replaced by the file, its target left alone.
    pub fn commit(mut self, file: File) -> std::io::Result<()> {
        file.sync_all()?;
        drop(file);
        place(&self.tmp, &self.target, true)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            // the error to report is the caller's; a temporary that cannot be removed stays behind
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Move the finished, synced file `from` to `to` in the same directory. With `replace`,
/// `rename(2)` replaces an existing `to` atomically. Without, an existing `to` is never replaced:
/// `from` is hard-linked as `to`, which fails if `to` exists (atomically, however late it
/// appeared) with [`std::io::ErrorKind::AlreadyExists`], `from` staying; then `from` is removed
/// (one that cannot be stays as a second link: the move is done). A file system without hard
/// links falls back to a rename after checking that `to` does not exist. The directory is synced
/// so that the move itself is durable.
pub fn place(from: &Path, to: &Path, replace: bool) -> std::io::Result<()> {
    if replace {
        std::fs::rename(from, to)?;
    } else {
        match std::fs::hard_link(from, to) {
            // `to` holds the file now: a `from` that cannot be removed is only a second name of
            // it left behind, and the move did happen
            Ok(()) => {
                let _ = std::fs::remove_file(from);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Err(e),
            Err(_) if to.symlink_metadata().is_ok() => {
                return Err(std::io::Error::new(std::io::ErrorKind::AlreadyExists, "it exists"))
            }
            Err(_) => std::fs::rename(from, to)?,
        }
    }
    // a file system that cannot sync a directory still has the file
    if let Some(dir) = to.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _ = File::open(dir).and_then(|d| d.sync_all());
    }
    Ok(())
}

/// Write `bytes` to `path` so that `path` holds either its old content or all of `bytes`, never a
/// part, through a [`Staged`] file: on an error the temporary file is removed and `path` is
/// untouched. An existing file is replaced. The directory must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (staged, mut file) = Staged::create(path)?;
    file.write_all(bytes)?;
    staged.commit(file)
}

/// Create `dir` and its missing parents, as `std::fs::create_dir_all`; where a path on the way
/// exists and is not a directory, the error names it ("'X' is not a directory") instead of the
/// system's "File exists".
pub fn create_dirs(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| match dir.ancestors().find(|a| a.exists() && !a.is_dir()) {
        Some(file) => std::io::Error::new(e.kind(), format!("'{}' is not a directory", file.display())),
        None => e,
    })
}

/// [`create_dirs`] for the directory `path` is in (nothing for a bare file name).
pub fn create_parent(path: &Path) -> std::io::Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => create_dirs(dir),
        None => Ok(()),
    }
}

/// Check that [`write_atomic`] can write `path`, without touching it: a temporary file is
/// created beside it, named as `write_atomic` names its own (`.NAME.PID.K.tmp`, with the next K),
/// and removed again, so an existing file is neither truncated nor replaced and no empty file is
/// left behind. Fails if `path` is a directory, names no file, or its directory does not exist or
/// cannot be written into.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    // dropped uncommitted, the staged file is removed again
    Staged::create(path).map(drop).map_err(|e| {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::io::Error::new(e.kind(), format!("no file can be created in '{}': {e}", dir.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("thinning-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_and_replaces_whole_files_leaving_no_temporary() {
        let dir = scratch("replace");
        let path = dir.join("layout.json");
        write_atomic(&path, b"first").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"first");
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second, longer");
        assert_eq!(names(&dir), ["layout.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_the_place_and_the_directory_as_they_were() {
        let dir = scratch("fail");
        // a directory in the way: the rename fails after the temporary was written
        let blocked = dir.join("blocked");
        std::fs::create_dir(&blocked).unwrap();
        std::fs::write(blocked.join("inside"), b"keep").unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        assert_eq!(std::fs::read(blocked.join("inside")).unwrap(), b"keep");
        assert_eq!(names(&dir), ["blocked"]);
        // a missing directory: nothing is created
        assert!(write_atomic(&dir.join("none/x.json"), b"new").is_err());
        assert_eq!(names(&dir), ["blocked"]);
        assert!(write_atomic(Path::new("/"), b"new").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn placing_without_replace_keeps_a_file_that_appeared() {
        let dir = scratch("place");
        let (from, to) = (dir.join("a.partial"), dir.join("a"));
        std::fs::write(&from, b"new").unwrap();
        std::fs::write(&to, b"appeared").unwrap();
        let e = place(&from, &to, false).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&to).unwrap(), b"appeared");
        assert_eq!(std::fs::read(&from).unwrap(), b"new");
        std::fs::remove_file(&to).unwrap();
        place(&from, &to, false).unwrap();
        assert_eq!(std::fs::read(&to).unwrap(), b"new");
        assert_eq!(names(&dir), ["a"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_in_the_way_of_a_directory_is_named() {
        let dir = scratch("in-the-way");
        let file = dir.join("file");
        std::fs::write(&file, b"x").unwrap();
        for target in [file.join("sub"), file.join("sub/deeper")] {
            let e = create_dirs(&target).unwrap_err().to_string();
            assert_eq!(e, format!("'{}' is not a directory", file.display()));
        }
        let e = create_parent(&file.join("x.json")).unwrap_err().to_string();
        assert_eq!(e, format!("'{}' is not a directory", file.display()));
        create_parent(&dir.join("new/x.json")).unwrap();
        assert!(dir.join("new").is_dir());
        create_parent(Path::new("x.json")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_writability_check_leaves_files_and_directories_as_they_were() {
        let dir = scratch("check");
        let kept = dir.join("kept.json");
        std::fs::write(&kept, b"keep").unwrap();
        check_writable(&kept).unwrap();
        check_writable(&dir.join("new.json")).unwrap();
        assert_eq!(std::fs::read(&kept).unwrap(), b"keep");
        assert_eq!(names(&dir), ["kept.json"]);
        // a directory, a path under a regular file, a missing directory
        assert!(check_writable(&dir).is_err());
        assert!(check_writable(&kept.join("x.json")).is_err());
        assert!(check_writable(&dir.join("none/x.json")).is_err());
        assert_eq!(names(&dir), ["kept.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
