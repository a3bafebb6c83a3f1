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

mod error;
mod file;
mod inputs;
mod manifest;
mod out_dir;
mod paths;
mod staging;

pub use error::OutputError;
pub use file::{StagedFile, check_file, check_regular_or_absent, write_file, write_file_with};
pub use inputs::Inputs;
pub use manifest::{LEGACY_MARKER, MANIFEST};
pub use out_dir::{OutDir, check_dir};
pub use staging::remove_staging;
