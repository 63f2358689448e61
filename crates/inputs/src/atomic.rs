//! The one way this crate writes files: every output of a command through a
//! temporary beside its target, renamed over the targets together only when
//! every one was written, so that a failing run leaves existing files as they
//! were, never half a file, and no temporary behind.
//!
//! How it works: a [`Staged`] set collects a command's outputs. Each file is
//! written and synced to `.NAME.tmpPID` in its target's folder (so the rename
//! stays on one file system); a folder of many files (frames) is filled in a
//! hidden staging folder inside it. [`Staged::commit`] first checks nothing
//! stands in the way (a folder where a file goes), keeps a hard link to each
//! file it will replace, renames everything into place, and if a rename still
//! fails puts the old files back. Dropping a set that was not committed removes
//! its temporaries. [`write_atomic`] is a set of one file.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file that could not be written (the target is untouched).
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {cause}", path.display())]
pub struct WriteError {
    /// The file that was to be written.
    pub path: PathBuf,
    /// Why it failed.
    pub cause: std::io::Error,
}

/// Write `path` through `.NAME.tmpPID` beside it: `f` fills a buffered writer,
/// which is flushed and renamed over `path` only if everything succeeded; on any
/// error the temporary file is removed and `path` is left as it was.
pub fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut set = Staged::new();
    set.file(path, f)?;
    set.commit()
}

/// The outputs of one command, written to temporaries and put in place
/// together by [`Staged::commit`] (see the module notes).
#[derive(Debug, Default)]
pub struct Staged {
    /// Files: (temporary, target).
    files: Vec<(PathBuf, PathBuf)>,
    /// Folders: (staging folder inside the target, target).
    folders: Vec<(PathBuf, PathBuf)>,
    /// Files to remove at commit (stale outputs).
    removals: Vec<PathBuf>,
}

fn write_err(path: &Path) -> impl Fn(std::io::Error) -> WriteError + '_ {
    move |cause| WriteError {
        path: path.to_path_buf(),
        cause,
    }
}

/// Make the output folder `dir` if it is missing, the one rule of every
/// command that writes into a folder: the folder itself is made, the folders
/// above it must exist (as `mkdir` without `-p`), so a mistyped path fails
/// before anything runs instead of making a tree of folders.
pub fn make_output_folder(dir: &Path) -> Result<(), WriteError> {
    let err = write_err(dir);
    if dir.is_dir() {
        return Ok(());
    }
    if dir.exists() {
        return Err(err(std::io::Error::other("is a file; give a folder")));
    }
    let parent = folder_of(dir);
    if !parent.is_dir() {
        return Err(err(std::io::Error::other(format!(
            "its folder {} does not exist (an output folder is made, the folders above it are not)",
            parent.display()
        ))));
    }
    std::fs::create_dir(dir).map_err(err)
}

/// The folder `path` lies in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The temporary beside `path`: `.NAME.tmpPID`.
fn temporary_for(path: &Path) -> Result<PathBuf, WriteError> {
    let name = path.file_name().ok_or_else(|| {
        write_err(path)(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        ))
    })?;
    Ok(folder_of(path).join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// `path` can take a file: it is not a folder, and its folder is one.
fn check_file_target(path: &Path) -> Result<(), WriteError> {
    let err = write_err(path);
    if path.is_dir() {
        return Err(err(std::io::Error::other("is a folder; give a file name")));
    }
    let dir = folder_of(path);
    if !dir.is_dir() {
        return Err(err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("the folder {} does not exist", dir.display()),
        )));
    }
    Ok(())
}

/// Whether a file can be written at `path` now: its folder exists and takes
/// a new file (tried with a temporary that is removed at once). For outputs
/// that arrive late (a viewer's screenshot), checked before the work starts.
pub fn check_writable(path: &Path) -> Result<(), WriteError> {
    check_file_target(path)?;
    let tmp = temporary_for(path)?;
    std::fs::File::create(&tmp).map_err(write_err(path))?;
    std::fs::remove_file(&tmp).map_err(write_err(path))
}

impl Staged {
    /// An empty set.
    pub fn new() -> Staged {
        Staged::default()
    }

    /// Write `path`'s temporary now (`f` fills a buffered writer; flushed and
    /// synced); it is put in place by [`Staged::commit`]. Returns the
    /// temporary's path (to read it back before the commit).
    pub fn file(
        &mut self,
        path: &Path,
        f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> Result<PathBuf, WriteError> {
        check_file_target(path)?;
        let tmp = temporary_for(path)?;
        let run = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
            f(&mut w)?;
            w.flush()?;
            w.get_ref().sync_all()
        };
        match run() {
            Ok(()) => {
                self.files.push((tmp.clone(), path.to_path_buf()));
                Ok(tmp)
            }
            Err(cause) => {
                let _ = std::fs::remove_file(&tmp);
                Err(write_err(path)(cause))
            }
        }
    }

    /// [`Staged::file`] of `value` as pretty JSON and a final newline.
    pub fn json(
        &mut self,
        path: &Path,
        value: &impl serde::Serialize,
    ) -> Result<PathBuf, WriteError> {
        self.file(path, |f| {
            serde_json::to_writer_pretty(&mut *f, value)?;
            writeln!(f)
        })
    }

    /// A temporary path for a file another program writes (a video by
    /// ffmpeg); put in place at `path` by [`Staged::commit`] if it exists then.
    pub fn reserve(&mut self, path: &Path) -> Result<PathBuf, WriteError> {
        check_file_target(path)?;
        // `.tmpPID.NAME`: the name's extension stays last (ffmpeg reads the
        // format from it).
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let tmp = folder_of(path).join(format!(
            ".tmp{}.{}",
            std::process::id(),
            name.unwrap_or_default()
        ));
        self.files.push((tmp.clone(), path.to_path_buf()));
        Ok(tmp)
    }

    /// A staging folder for the files of folder `dir` (made as
    /// [`make_output_folder`] makes it: a new empty folder damages nothing); at
    /// commit its files move into `dir`.
    pub fn folder(&mut self, dir: &Path) -> Result<PathBuf, WriteError> {
        let err = write_err(dir);
        make_output_folder(dir)?;
        let staging = dir.join(format!(".staging.tmp{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(&err)?;
        }
        std::fs::create_dir(&staging).map_err(&err)?;
        self.folders.push((staging.clone(), dir.to_path_buf()));
        Ok(staging)
    }

    /// Drop the file staged for `path` (its temporary is removed now).
    pub fn unstage(&mut self, path: &Path) {
        self.files.retain(|(tmp, target)| {
            let keep = target != path;
            if !keep {
                let _ = std::fs::remove_file(tmp);
            }
            keep
        });
    }

    /// Remove `path` at commit (a stale output), if it is there.
    pub fn remove_at_commit(&mut self, path: &Path) {
        self.removals.push(path.to_path_buf());
    }

    /// Put every output in place (see the module notes); on failure nothing
    /// existing is replaced or removed and no temporary is left.
    pub fn commit(self) -> Result<(), WriteError> {
        // Everything that will move, as (from, to).
        let mut moves: Vec<(PathBuf, PathBuf)> = Vec::new();
        for (tmp, target) in &self.files {
            if tmp.exists() {
                moves.push((tmp.clone(), target.clone()));
            }
        }
        for (staging, target) in &self.folders {
            let entries = std::fs::read_dir(staging).map_err(write_err(staging))?;
            for e in entries {
                let e = e.map_err(write_err(staging))?;
                moves.push((e.path(), target.join(e.file_name())));
            }
        }
        for (_, to) in &moves {
            if to.is_dir() {
                return Err(write_err(to)(std::io::Error::other(
                    "is a folder; give a file name",
                )));
            }
        }
        // Keep the files that will be replaced or removed, to put them back.
        let pid = std::process::id();
        let mut kept: Vec<(PathBuf, PathBuf)> = Vec::new();
        let keep = |path: &Path, kept: &mut Vec<(PathBuf, PathBuf)>| -> Result<(), WriteError> {
            if path.is_file() {
                let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
                let backup =
                    folder_of(path).join(format!(".{}.old{pid}", name.unwrap_or_default()));
                let _ = std::fs::remove_file(&backup);
                std::fs::hard_link(path, &backup).map_err(write_err(path))?;
                kept.push((backup, path.to_path_buf()));
            }
            Ok(())
        };
        let result = (|| -> Result<(), WriteError> {
            for (_, to) in &moves {
                keep(to, &mut kept)?;
            }
            for path in &self.removals {
                keep(path, &mut kept)?;
            }
            let mut done: Vec<&PathBuf> = Vec::new();
            for (from, to) in &moves {
                if let Err(cause) = std::fs::rename(from, to) {
                    // Put back what was there; remove what was new.
                    for to in done {
                        if !kept.iter().any(|(_, p)| p == to) {
                            let _ = std::fs::remove_file(to);
                        }
                    }
                    for (backup, path) in &kept {
                        let _ = std::fs::rename(backup, path);
                    }
                    kept.clear();
                    return Err(write_err(to)(cause));
                }
                done.push(to);
            }
            for path in &self.removals {
                match std::fs::remove_file(path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(write_err(path)(e))
                    }
                    _ => {}
                }
            }
            Ok(())
        })();
        for (backup, _) in &kept {
            let _ = std::fs::remove_file(backup);
        }
        result
    }
}

impl Drop for Staged {
    /// Remove every temporary still there (a commit moved its own away).
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
        for (staging, _) in &self.folders {
            let _ = std::fs::remove_dir_all(staging);
        }
    }
}

/// [`write_atomic`] of `value` as pretty JSON and a final newline.
pub fn write_json_atomic(path: &Path, value: &impl serde::Serialize) -> Result<(), WriteError> {
    let mut set = Staged::new();
    set.json(path, value)?;
    set.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failing_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("out.csv");
        std::fs::write(&path, "old\n").expect("seed file");
        let e = write_atomic(&path, |f| {
            writeln!(f, "half")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .expect_err("the closure failed");
        assert!(e.to_string().contains("out.csv") && e.to_string().contains("disk on fire"));
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "old\n");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names.len(), 1, "a temporary file was left: {names:?}");
        write_json_atomic(&path, &serde_json::json!({"a": 1})).expect("write");
        assert_eq!(
            std::fs::read_to_string(&path).expect("read"),
            "{\n  \"a\": 1\n}\n"
        );
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn a_set_changes_nothing_unless_every_output_is_written() {
        let dir = tempfile::tempdir().expect("temp dir");
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.json"));
        std::fs::write(&a, "old a\n").expect("seed");
        // The second output fails: the first is not replaced, nothing is left.
        let mut set = Staged::new();
        set.file(&a, |f| writeln!(f, "new a")).expect("a");
        let e = set
            .file(&dir.path().join("missing/b.json"), |f| writeln!(f, "b"))
            .expect_err("no such folder");
        assert!(e.to_string().contains("does not exist"), "{e}");
        drop(set);
        assert_eq!(std::fs::read_to_string(&a).expect("a"), "old a\n");
        assert_eq!(names(dir.path()), ["a.csv"]);
        // A folder where a file goes fails before anything moves.
        std::fs::create_dir(&b).expect("folder in the way");
        let mut set = Staged::new();
        set.file(&a, |f| writeln!(f, "new a")).expect("a");
        assert!(set.json(&b, &1).is_err());
        drop(set);
        assert_eq!(std::fs::read_to_string(&a).expect("a"), "old a\n");
        std::fs::remove_dir(&b).expect("rm");
        // Frames in a folder, a removal and two files commit together.
        let frames = dir.path().join("frames");
        let mut set = Staged::new();
        let staging = set.folder(&frames).expect("folder");
        std::fs::write(staging.join("f0.png"), "png").expect("frame");
        set.file(&a, |f| writeln!(f, "new a")).expect("a");
        set.json(&b, &2).expect("b");
        set.remove_at_commit(&dir.path().join("stale.csv"));
        set.commit().expect("commit");
        assert_eq!(std::fs::read_to_string(&a).expect("a"), "new a\n");
        assert_eq!(names(dir.path()), ["a.csv", "b.json", "frames"]);
        assert_eq!(names(&frames), ["f0.png"]);
        // check_writable: a folder that is not there, a folder in the way.
        assert!(check_writable(&dir.path().join("nope/x.png")).is_err());
        assert!(check_writable(&frames).is_err());
        assert!(check_writable(&dir.path().join("x.png")).is_ok());
        assert_eq!(names(dir.path()), ["a.csv", "b.json", "frames"]);
    }
}
