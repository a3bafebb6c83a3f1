//! The output policy: how every command (and the Python package) writes its results without
//! ever losing a file it did not write.
//!
//! * **Single files** ([`check_file`], [`write_file`], [`write_file_with`]) are written to a
//!   staging file beside the target and renamed into place when complete. A target that
//!   exists and is not a regular file — a device such as `/dev/null`, a FIFO, a socket, a
//!   folder or a symbolic link — is refused, so a rename never replaces it.
//! * **Output folders** ([`OutDir`]) are written into a staging folder beside the target and
//!   renamed into place at the end. Each holds a manifest, [`MANIFEST`], listing the files
//!   tomslam wrote there. An existing folder is reused only if it is empty or holds nothing but
//!   the files its manifest lists (and the manifest); then exactly those are replaced. A folder
//!   with any other file, or one from a version of tomslam that wrote no manifest (only the
//!   older marker [`LEGACY_MARKER`]), is refused: nothing in it is deleted.
//! * **Inputs are never outputs**: an output path equal to one of the command's input paths
//!   (compared after canonicalisation; an output that does not exist yet is compared by its
//!   canonical parent folder and file name), or an output folder containing an input, is
//!   refused before any work ([`Inputs`]); so is an output that is a hard link to an input.
//! * **Nothing is left behind**: every staging file or folder is removed on every error path,
//!   including a target that turns out to be a folder; [`remove_staging`] removes those of the
//!   process when it is interrupted.

use std::fs::File;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The manifest of an output folder: one relative path per line, `/`-separated, of every
/// file tomslam wrote there.
pub const MANIFEST: &str = ".tomslam-manifest";
/// The marker older versions of tomslam left in their output folders, without a list of files.
pub const LEGACY_MARKER: &str = ".tomslam-output";
/// Largest manifest read back (1 MiB).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// Why an output cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not a regular file (or, for a folder, not a folder).
    #[error(
        "{option} {path}: exists and is {kind}; tomslam writes only to a new path or over a regular file it may replace (give another path)"
    )]
    NotRegular {
        /// The option or argument naming the path, e.g. `--mcap`.
        option: String,
        /// The path given.
        path: String,
        /// What it is, e.g. `a character device`.
        kind: &'static str,
    },
    /// The output folder exists and is not a folder.
    #[error(
        "{option} {path}: exists and is {kind}, not a folder; give a new folder, an empty one or one tomslam wrote"
    )]
    NotAFolder {
        /// The option naming the folder.
        option: String,
        /// The path given.
        path: String,
        /// What it is, e.g. `a symbolic link`.
        kind: &'static str,
    },
    /// The output is one of the command's inputs, or a folder holding one.
    #[error("{option} {path}: {relation} the {what} {input}; give another output path")]
    IsInput {
        /// The option naming the output.
        option: String,
        /// The output path given.
        path: String,
        /// `is` or `contains`.
        relation: &'static str,
        /// `input`, or `other output` for another output of the command.
        what: &'static str,
        /// The input (or other output) path.
        input: String,
    },
    /// The output folder holds files tomslam did not write (or wrote without a manifest).
    #[error(
        "{option} {path}: the folder exists and holds files tomslam did not write ({files}); give a new or empty folder, or one written by tomslam"
    )]
    Foreign {
        /// The option naming the folder.
        option: String,
        /// The folder.
        path: String,
        /// Some of the foreign files.
        files: String,
    },
    /// The path has no file name, or its folder does not exist.
    #[error("{option} {path}: {reason}")]
    BadPath {
        /// The option naming the path.
        option: String,
        /// The path given.
        path: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// The operating system refused.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

fn io_err(path: &Path, e: &std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What a file-system entry is, for a message.
fn kind_of(ft: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a folder"
    } else if ft.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// The folder of `path` (`.` for a bare name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `path` made absolute and free of symbolic links: canonicalised if it exists, else its
/// canonical parent joined with its file name (or the path made absolute lexically).
fn canonical(path: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(path) {
        return c;
    }
    if let Some(name) = path.file_name()
        && let Ok(p) = std::fs::canonicalize(parent_of(path))
    {
        return p.join(name);
    }
    let abs = std::env::current_dir().map_or_else(|_| path.to_path_buf(), |d| d.join(path));
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The device and inode of an existing file (a hard link is the same file under another
/// name); `None` elsewhere.
fn file_id(path: &Path) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

/// The input paths of a command, canonicalised once, against which its outputs are checked.
/// Paths that do not exist (an embedded scenario's name, a default) are skipped.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    paths: Vec<(PathBuf, PathBuf, &'static str)>,
}

impl Inputs {
    /// No inputs.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an input path (a file or a folder); one that does not exist is skipped.
    pub fn add(&mut self, path: impl AsRef<Path>) -> &mut Self {
        let path = path.as_ref();
        if let Ok(c) = std::fs::canonicalize(path) {
            self.paths.push((path.to_path_buf(), c, "input"));
        }
        self
    }

    /// Adds a path the command writes besides the one checked (another of its outputs), so
    /// that an output folder may not be or contain it; it need not exist yet.
    pub fn add_other_output(&mut self, path: impl AsRef<Path>) -> &mut Self {
        let path = path.as_ref();
        self.paths
            .push((path.to_path_buf(), canonical(path), "other output"));
        self
    }

    /// Adds every path of `paths`.
    pub fn with<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        for p in paths {
            self.add(p);
        }
        self
    }

    /// The input (as given) that `output` is, if any.
    fn same_as(&self, output: &Path) -> Option<(&Path, &'static str)> {
        let out = canonical(output);
        let out_id = file_id(output);
        self.paths
            .iter()
            .find(|(_, c, _)| *c == out || (out_id.is_some() && file_id(c) == out_id))
            .map(|(p, _, w)| (p.as_path(), *w))
    }

    /// The input (as given) that the folder `output` is or contains, if any.
    fn inside(&self, output: &Path) -> Option<(&Path, bool, &'static str)> {
        let out = canonical(output);
        self.paths
            .iter()
            .find(|(_, c, _)| c.starts_with(&out))
            .map(|(p, c, w)| (p.as_path(), *c == out, *w))
    }
}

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

/// A staging path beside `target` that does not exist yet: `.NAME.WHAT-PID-N`.
fn staging_name(target: &Path, what: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent_of(target).join(format!(".{name}.{what}-{}-{n}", std::process::id()))
}

/// A staging file beside its target, for a writer that needs a path (a figure backend): a
/// new file `.NAME.partial-PID-N.EXT` (the target's extension kept, for writers that choose
/// the format by it), renamed over the target by [`StagedFile::commit`] and removed if dropped
/// uncommitted or on an interrupt ([`remove_staging`]).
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

/// Staging files and folders of this process, removed by [`remove_staging`].
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes the staging files and folders of this process (for an interrupt handler).
pub fn remove_staging() {
    if let Ok(staged) = STAGING.lock() {
        for p in staged.iter() {
            if std::fs::remove_dir_all(p).is_err() {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

fn forget_staging(dir: &Path) {
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.retain(|d| d != dir);
    }
}

/// Every file under `dir`, as `/`-separated relative paths, sorted; folders are listed with a
/// trailing `/` when empty. Symbolic links and other non-regular entries count as files.
fn list_files(dir: &Path) -> Result<Vec<String>, OutputError> {
    fn walk(root: &Path, rel: &str, out: &mut Vec<String>) -> Result<(), OutputError> {
        let here = if rel.is_empty() {
            root.to_path_buf()
        } else {
            root.join(rel)
        };
        let mut any = false;
        for entry in std::fs::read_dir(&here).map_err(|e| io_err(&here, &e))? {
            let entry = entry.map_err(|e| io_err(&here, &e))?;
            any = true;
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            let ft = entry.file_type().map_err(|e| io_err(&here, &e))?;
            if ft.is_dir() {
                walk(root, &path, out)?;
            } else {
                out.push(path);
            }
        }
        if !any && !rel.is_empty() {
            out.push(format!("{rel}/"));
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out)?;
    out.sort();
    Ok(out)
}

/// The files a manifest lists.
fn read_manifest(dir: &Path) -> Result<Option<Vec<String>>, OutputError> {
    let path = dir.join(MANIFEST);
    match std::fs::symlink_metadata(&path) {
        Err(_) => return Ok(None),
        Ok(m) if !m.file_type().is_file() => return Ok(None),
        Ok(_) => {}
    }
    let mut text = String::new();
    File::open(&path)
        .and_then(|f| {
            use std::io::Read;
            f.take(MAX_MANIFEST_BYTES).read_to_string(&mut text)
        })
        .map_err(|e| io_err(&path, &e))?;
    Ok(Some(
        text.lines()
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(str::to_owned)
            .collect(),
    ))
}

/// The files of an existing folder `dir` that tomslam did not write there, by its manifest
/// (every file, if it has none).
fn foreign_files(dir: &Path) -> Result<Vec<String>, OutputError> {
    let files = list_files(dir)?;
    let listed = read_manifest(dir)?.unwrap_or_default();
    Ok(files
        .into_iter()
        .filter(|f| f != MANIFEST && !listed.contains(f))
        .collect())
}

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
