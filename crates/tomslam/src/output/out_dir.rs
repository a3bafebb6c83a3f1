//! Output folders: checking a target folder and writing it whole through a staging folder (`OutDir`).

use super::error::{OutputError, io_err};
use super::inputs::Inputs;
use super::manifest::{LEGACY_MARKER, MANIFEST, foreign_files, list_files};
use super::paths::{kind_of, parent_of};
use super::staging::{STAGING, forget_staging, staging_name};
use std::path::{Path, PathBuf};

/// Checks that `target` may be (re)written as an output folder: it is new, an empty folder or
/// a folder holding only the files of its manifest, and it is and holds none of `inputs`.
///
/// # Errors
/// [`OutputError`], naming `option` and the path.
pub fn check_dir(option: &str, target: &Path, inputs: &Inputs) -> Result<(), OutputError> {
    let shown = || target.display().to_string();
    if target.file_name().is_none() {
        return Err(OutputError::BadPath {
            option: option.to_owned(),
            path: shown(),
            reason: "give a folder name".to_owned(),
        });
    }
    if let Some((input, same, what)) = inputs.inside(target) {
        return Err(OutputError::IsInput {
            option: option.to_owned(),
            path: shown(),
            relation: if same { "is" } else { "contains" },
            what,
            input: input.display().to_string(),
        });
    }
    match std::fs::symlink_metadata(target) {
        Err(_) => Ok(()),
        Ok(m) if !m.file_type().is_dir() => Err(OutputError::NotAFolder {
            option: option.to_owned(),
            path: shown(),
            kind: kind_of(m.file_type()),
        }),
        Ok(_) => {
            let foreign = foreign_files(target)?;
            if foreign.is_empty() {
                return Ok(());
            }
            let mut files: Vec<String> = foreign.iter().take(5).cloned().collect();
            if foreign.len() > 5 {
                files.push(format!("and {} more", foreign.len() - 5));
            }
            if foreign.iter().any(|f| f == LEGACY_MARKER) {
                files.push(
                    "the folder is from an older tomslam that kept no list of its files: delete it yourself"
                        .to_owned(),
                );
            }
            Err(OutputError::Foreign {
                option: option.to_owned(),
                path: shown(),
                files: files.join(", "),
            })
        }
    }
}

/// An output folder written whole or not at all: every file goes into a staging folder beside
/// the target, which [`OutDir::commit`] renames into place with its manifest; on an error (or,
/// through [`remove_staging`], an interrupt) the staging folder is removed, so the target never
/// holds a mix of two runs or a half-written one, and never loses a file tomslam did not write.
///
/// [`remove_staging`]: crate::output::remove_staging
pub struct OutDir {
    option: String,
    target: PathBuf,
    staging: PathBuf,
    inputs: Inputs,
    committed: bool,
}

impl OutDir {
    /// Prepares `target` (named by `option` in messages): checked by [`check_dir`], its
    /// parent folders created.
    ///
    /// # Errors
    /// [`OutputError`].
    pub fn new(option: &str, target: &Path, inputs: &Inputs) -> Result<Self, OutputError> {
        check_dir(option, target, inputs)?;
        let parent = parent_of(target);
        std::fs::create_dir_all(&parent).map_err(|e| io_err(&parent, &e))?;
        let staging = loop {
            let s = staging_name(target, "partial");
            match std::fs::create_dir(&s) {
                Ok(()) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io_err(&s, &e)),
            }
        };
        if let Ok(mut dirs) = STAGING.lock() {
            dirs.push(staging.clone());
        }
        Ok(Self {
            option: option.to_owned(),
            target: target.to_path_buf(),
            staging,
            inputs: inputs.clone(),
            committed: false,
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final path of a file written under [`OutDir::path`].
    pub fn final_path(&self, file: &Path) -> PathBuf {
        file.strip_prefix(&self.staging)
            .map_or_else(|_| file.to_path_buf(), |rel| self.target.join(rel))
    }

    /// Writes the manifest and moves the finished folder into place, replacing an earlier
    /// tomslam output there (checked again first: a file added meanwhile is not lost, the
    /// commit fails instead); returns the target.
    ///
    /// # Errors
    /// [`OutputError`]; the staging folder is removed.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let files = list_files(&self.staging)?;
        let mut text = String::from("# files written by tomslam; the folder may be replaced\n");
        for f in &files {
            text.push_str(f);
            text.push('\n');
        }
        std::fs::write(self.staging.join(MANIFEST), text).map_err(|e| io_err(&self.staging, &e))?;
        check_dir(&self.option, &self.target, &self.inputs)?;
        let old = if self.target.exists() {
            let old = staging_name(&self.target, "old");
            std::fs::rename(&self.target, &old).map_err(|e| io_err(&self.target, &e))?;
            Some(old)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &self.target);
            }
            return Err(io_err(&self.target, &e));
        }
        if let Some(old) = old {
            let _ = std::fs::remove_dir_all(old);
        }
        self.committed = true;
        forget_staging(&self.staging);
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
            forget_staging(&self.staging);
        }
    }
}
