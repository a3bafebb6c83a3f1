//! The manifest of an output folder: listing a folder's files, reading the manifest, finding foreign files.

use super::error::{OutputError, io_err};
use std::fs::File;
use std::path::Path;

/// The manifest of an output folder: one relative path per line, `/`-separated, of every
/// file tomslam wrote there.
pub const MANIFEST: &str = ".tomslam-manifest";
/// The marker older versions of tomslam left in their output folders, without a list of files.
pub const LEGACY_MARKER: &str = ".tomslam-output";
/// Largest manifest read back (1 MiB).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// Every file under `dir`, as `/`-separated relative paths, sorted; folders are listed with a
/// trailing `/` when empty. Symbolic links and other non-regular entries count as files.
pub(super) fn list_files(dir: &Path) -> Result<Vec<String>, OutputError> {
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
pub(super) fn foreign_files(dir: &Path) -> Result<Vec<String>, OutputError> {
    let files = list_files(dir)?;
    let listed = read_manifest(dir)?.unwrap_or_default();
    Ok(files
        .into_iter()
        .filter(|f| f != MANIFEST && !listed.contains(f))
        .collect())
}
