//! The one way this crate writes a file: through a temporary file in the same
//! folder, renamed over the target at the end, so that a failing run leaves the
//! existing file as it was and never half a file.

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
    let err = |cause| WriteError {
        path: path.to_path_buf(),
        cause,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        ))
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let run = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        drop(w);
        std::fs::rename(&tmp, path)
    };
    run().map_err(|cause| {
        let _ = std::fs::remove_file(&tmp);
        err(cause)
    })
}

/// [`write_atomic`] of `value` as pretty JSON and a final newline.
pub fn write_json_atomic(path: &Path, value: &impl serde::Serialize) -> Result<(), WriteError> {
    write_atomic(path, |f| {
        serde_json::to_writer_pretty(&mut *f, value)?;
        writeln!(f)
    })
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
}
