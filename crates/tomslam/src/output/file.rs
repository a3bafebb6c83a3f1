//! Single output files: checking a target and writing it through a staging file renamed into place.

use super::error::{OutputError, io_err};
use super::inputs::Inputs;
use super::paths::{kind_of, parent_of};
use super::staging::{STAGING, forget_staging, staging_name};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks that the single file `path` (named by `option` in messages) may be written: it is
/// new or a regular file, it is none of `inputs`, and its folder exists.
///
/// # Errors
/// [`OutputError::NotRegular`], [`OutputError::IsInput`] or [`OutputError::BadPath`].
pub fn check_file(option: &str, path: &Path, inputs: &Inputs) -> Result<(), OutputError> {
    let shown = || path.display().to_string();
    if path.file_name().is_none() {
        return Err(OutputError::BadPath {
            option: option.to_owned(),
            path: shown(),
            reason: "give a file name".to_owned(),
        });
    }
    check_regular_or_absent(option, path)?;
    if let Some((input, what)) = inputs.same_as(path) {
        return Err(OutputError::IsInput {
            option: option.to_owned(),
            path: shown(),
            relation: "is",
            what,
            input: input.display().to_string(),
        });
    }
    let parent = parent_of(path);
    if !parent.is_dir() {
        return Err(OutputError::BadPath {
            option: option.to_owned(),
            path: shown(),
            reason: format!("the folder {} does not exist", parent.display()),
        });
    }
    Ok(())
}

/// Checks that `path` does not exist or is a regular file (not a symbolic link, device, FIFO,
/// socket or folder).
///
/// # Errors
/// [`OutputError::NotRegular`].
pub fn check_regular_or_absent(option: &str, path: &Path) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => Err(OutputError::NotRegular {
            option: option.to_owned(),
            path: path.display().to_string(),
            kind: kind_of(m.file_type()),
        }),
        _ => Ok(()),
    }
}

/// A staging file beside its target, for a writer that needs a path (a figure backend): a
/// new file `.NAME.partial-PID-N.EXT` (the target's extension kept, for writers that choose
/// the format by it), renamed over the target by [`StagedFile::commit`] and removed if dropped
/// uncommitted or on an interrupt ([`remove_staging`]).
///
/// [`remove_staging`]: crate::output::remove_staging
pub struct StagedFile {
    tmp: PathBuf,
    target: PathBuf,
    done: bool,
}

impl StagedFile {
    /// Creates the staging file for `target`, which must be new or a regular file.
    ///
    /// # Errors
    /// [`OutputError::NotRegular`] or [`OutputError::Io`].
    pub fn new(target: &Path) -> Result<(Self, File), OutputError> {
        check_regular_or_absent("output", target)?;
        let ext = target
            .extension()
            .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
        loop {
            let mut tmp = staging_name(target, "partial").into_os_string();
            tmp.push(&ext);
            let tmp = PathBuf::from(tmp);
            match File::options().write(true).create_new(true).open(&tmp) {
                Ok(f) => {
                    if let Ok(mut staged) = STAGING.lock() {
                        staged.push(tmp.clone());
                    }
                    let staged = Self {
                        tmp,
                        target: target.to_path_buf(),
                        done: false,
                    };
                    return Ok((staged, f));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io_err(target, &e)),
            }
        }
    }

    /// The staging file's path.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the staging file over the target, checked again first.
    ///
    /// # Errors
    /// [`OutputError`]; the staging file is removed.
    pub fn commit(mut self) -> Result<(), OutputError> {
        check_regular_or_absent("output", &self.target)?;
        std::fs::rename(&self.tmp, &self.target).map_err(|e| io_err(&self.target, &e))?;
        self.done = true;
        forget_staging(&self.tmp);
        Ok(())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
            forget_staging(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` through a staging file renamed into place (see [`write_file_with`]).
///
/// # Errors
/// [`OutputError`]; the staging file is removed.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_file_with(path, |f| f.write_all(bytes))
}

/// Writes `path` with `write` through a staging file beside it ([`StagedFile`]), renamed into
/// place once written and synced. A target that exists and is not a regular file is refused,
/// before and again just before the rename; on any error the staging file is removed.
///
/// # Errors
/// [`OutputError`], naming the path; an error of `write` is an [`OutputError::Io`].
pub fn write_file_with<F>(path: &Path, write: F) -> Result<(), OutputError>
where
    F: FnOnce(&mut std::io::BufWriter<File>) -> std::io::Result<()>,
{
    let (staged, file) = StagedFile::new(path)?;
    let mut w = std::io::BufWriter::new(file);
    write(&mut w).map_err(|e| io_err(path, &e))?;
    let f = w.into_inner().map_err(|e| io_err(path, e.error()))?;
    f.sync_all().map_err(|e| io_err(path, &e))?;
    drop(f);
    staged.commit()
}
