//! Staging paths beside their targets, and the list of this process's staging files and folders.

use super::paths::parent_of;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// A staging path beside `target` that does not exist yet: `.NAME.WHAT-PID-N`.
pub(super) fn staging_name(target: &Path, what: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent_of(target).join(format!(".{name}.{what}-{}-{n}", std::process::id()))
}

/// Staging files and folders of this process, removed by [`remove_staging`].
pub(super) static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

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

pub(super) fn forget_staging(dir: &Path) {
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.retain(|d| d != dir);
    }
}
