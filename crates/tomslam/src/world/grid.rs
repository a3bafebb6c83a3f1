//! The occupancy grid's parts: its cells, its frame in the world, its size limit and the
//! errors of reading or making a map, shared by the grid and its `map_server` reader.

use crate::input::InputError;

/// Largest number of cells of a map (4096 × 4096).
pub const MAX_MAP_CELLS: usize = 1 << 24;

/// The state of one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cell {
    /// Free space.
    Free,
    /// An obstacle.
    Occupied,
    /// Neither free nor occupied (between the thresholds).
    Unknown,
}

impl Cell {
    /// Whether the cell blocks the robot and the laser: occupied or unknown.
    pub fn blocks(self) -> bool {
        self != Cell::Free
    }
}

/// Why a map cannot be read or made.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// A file could not be read.
    #[error("cannot read map file: {0}")]
    Io(#[from] InputError),
    /// The YAML is malformed or not a mapping of fields.
    #[error("map file {path}: invalid YAML: {message}")]
    Yaml {
        /// The YAML file.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A required field is missing.
    #[error("map file {path}: field `{field}` is missing")]
    MissingField {
        /// The YAML file.
        path: String,
        /// The field.
        field: &'static str,
    },
    /// A field the format does not have.
    #[error(
        "map file {path}: unknown field `{field}` (fields: image, resolution, origin, occupied_thresh, free_thresh, negate, mode)"
    )]
    UnknownField {
        /// The YAML file.
        path: String,
        /// The field as written.
        field: String,
    },
    /// A field has a wrong type or value.
    #[error("map file {path}: field `{field}` = {value}: {reason}")]
    InvalidField {
        /// The YAML file (or `"grid"` for a grid made in code).
        path: String,
        /// The field.
        field: &'static str,
        /// The value as read.
        value: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// The image cannot be decoded, or is not a PGM or PNG.
    #[error("map image {path}: {message}")]
    Image {
        /// The image file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The image has no pixels or too many.
    #[error("map image {path} is {width} × {height} pixels; a map has 1 to {max} cells")]
    Size {
        /// The image file (or `"grid"`).
        path: String,
        /// Its width (pixels).
        width: usize,
        /// Its height (pixels).
        height: usize,
        /// [`MAX_MAP_CELLS`].
        max: usize,
    },
}

/// How a map's image is placed in the world: the cell size and the pose of the lower-left
/// corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapFrame {
    /// Side of a cell (m).
    pub resolution_m: f64,
    /// World x of the lower-left corner (m).
    pub origin_x_m: f64,
    /// World y of the lower-left corner (m).
    pub origin_y_m: f64,
    /// Rotation of the map about its origin (rad, counter-clockwise).
    pub yaw_rad: f64,
}

pub(super) fn invalid(
    path: &str,
    field: &'static str,
    value: impl ToString,
    reason: &str,
) -> MapError {
    MapError::InvalidField {
        path: path.to_owned(),
        field,
        value: value.to_string(),
        reason: reason.to_owned(),
    }
}
