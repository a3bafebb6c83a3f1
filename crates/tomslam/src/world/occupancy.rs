//! Occupancy-grid maps in the ROS `map_server` format, and line of sight through them.
//!
//! A map is a YAML file naming an image (PGM `P2`/`P5`, or PNG) and how to read it:
//!
//! | field | meaning |
//! |---|---|
//! | `image` | the image file, relative to the YAML file's folder (or absolute) |
//! | `resolution` | side of a cell (m), finite and above 0 |
//! | `origin` | `[x, y, yaw]`: the world pose (m, m, rad) of the lower-left pixel's lower-left corner |
//! | `occupied_thresh` | a cell is occupied if `p ≥ occupied_thresh` |
//! | `free_thresh` | a cell is free if `p ≤ free_thresh`, below `occupied_thresh` |
//! | `negate` | `0`/`1` (or `false`/`true`): whether white means occupied |
//! | `mode` | optional; only `trinary` (the default) is read |
//!
//! With a pixel value `v` in `0..=255` (the mean of the colour channels of a colour image),
//! `p = (255 − v)/255`, or `p = v/255` with `negate`; a cell is occupied if
//! `p ≥ occupied_thresh`, free if `p ≤ free_thresh` and unknown in between (the `trinary`
//! mode of `map_server`).
//!
//! Cells are indexed `(i, j)`: `i` the column from the left, `j` the row counted from the
//! *bottom*. Row 0 of the image is the top of the map, so cell `(i, j)` is pixel
//! `(i, height − 1 − j)`. Cell `(i, j)` covers `[i, i + 1) × [j, j + 1)` in map units of
//! `resolution`, rotated by `yaw` about the origin and translated to it.
//!
//! Line of sight ([`OccupancyGrid::line_of_sight`]) walks every cell the segment passes
//! through, in order (Amanatides & Woo, "A fast voxel traversal algorithm for ray tracing",
//! 1987), with a fixed number of steps (the Manhattan distance between the end cells), so it
//! visits exactly those cells and always ends, whatever the rounding.

use super::grid::invalid;
pub use super::grid::{Cell, MAX_MAP_CELLS, MapError, MapFrame};
use super::map_server::{MAX_MAP_YAML_BYTES, MapYaml, decode_image, read_image, read_yaml};
use nalgebra::Point2;
use std::path::{Path, PathBuf};

/// An occupancy grid: `width × height` cells of side `resolution_m`, placed in the world by
/// its [`MapFrame`]. See the module docs for the conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    frame: MapFrame,
    // `sin`/`cos` of the yaw, computed once: `(0, 1)` exactly for yaw 0.
    sin_yaw: f64,
    cos_yaw: f64,
    // Row-major from the bottom row: cell `(i, j)` at `j·width + i`.
    cells: Vec<Cell>,
    source: Option<PathBuf>,
}

impl OccupancyGrid {
    /// A grid from its cells, row-major from the bottom row (`cells[j·width + i]` is cell
    /// `(i, j)`).
    ///
    /// # Errors
    /// [`MapError::Size`] for no cells or more than [`MAX_MAP_CELLS`];
    /// [`MapError::InvalidField`] for a resolution that is not finite and above 0, an origin
    /// that is not finite, or a cell count other than `width·height`.
    pub fn new(
        width: usize,
        height: usize,
        frame: MapFrame,
        cells: Vec<Cell>,
    ) -> Result<Self, MapError> {
        Self::checked(width, height, frame, cells, "grid")
    }

    fn checked(
        width: usize,
        height: usize,
        frame: MapFrame,
        cells: Vec<Cell>,
        path: &str,
    ) -> Result<Self, MapError> {
        let n = width.checked_mul(height);
        if width == 0 || height == 0 || n.is_none_or(|n| n > MAX_MAP_CELLS) {
            return Err(MapError::Size {
                path: path.to_owned(),
                width,
                height,
                max: MAX_MAP_CELLS,
            });
        }
        let r = frame.resolution_m;
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid(
                path,
                "resolution",
                r,
                "must be a finite cell size above 0 (m)",
            ));
        }
        let (x, y, yaw) = (frame.origin_x_m, frame.origin_y_m, frame.yaw_rad);
        if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
            return Err(invalid(
                path,
                "origin",
                format!("[{x}, {y}, {yaw}]"),
                "must be three finite numbers [x, y, yaw]",
            ));
        }
        if Some(cells.len()) != n {
            return Err(invalid(
                path,
                "cells",
                cells.len(),
                "must be width × height cells",
            ));
        }
        // Exactly (0, 1) for no rotation, so that an unrotated map places cells by a
        // subtraction and a division alone.
        let (sin_yaw, cos_yaw) = if yaw == 0.0 {
            (0.0, 1.0)
        } else {
            yaw.sin_cos()
        };
        Ok(Self {
            width,
            height,
            frame,
            sin_yaw,
            cos_yaw,
            cells,
            source: None,
        })
    }

    /// Reads a map: its YAML file and the image it names (see the module docs).
    ///
    /// # Errors
    /// [`MapError`], naming the file and the field.
    pub fn load(yaml_path: &Path) -> Result<Self, MapError> {
        let shown = yaml_path.display().to_string();
        let text = read_yaml(yaml_path)?;
        let meta = MapYaml::parse(&text, &shown)?;
        let image_path = yaml_path
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(&meta.image);
        let image = read_image(&image_path)?;
        let mut grid = Self::from_image(&meta, image, &shown)?;
        grid.source = Some(yaml_path.to_owned());
        Ok(grid)
    }

    /// A map from the text of its YAML file and the bytes of the image it names, as
    /// [`Self::load`] reads them from files (the same fields, checks and conventions; the
    /// YAML's `image` is not opened). `name` stands for the files in errors.
    ///
    /// # Errors
    /// [`MapError`], naming `name` and the field.
    pub fn from_bytes(yaml_text: &str, image_bytes: &[u8], name: &str) -> Result<Self, MapError> {
        if yaml_text.len() as u64 > MAX_MAP_YAML_BYTES {
            return Err(MapError::Yaml {
                path: name.to_owned(),
                message: format!(
                    "{} bytes; a map's YAML file has at most {MAX_MAP_YAML_BYTES}",
                    yaml_text.len()
                ),
            });
        }
        let meta = MapYaml::parse(yaml_text, name)?;
        let shown = format!("{name}: {}", meta.image.display());
        let image = decode_image(image_bytes, &shown)?;
        Self::from_image(&meta, image, name)
    }

    /// The grid of a parsed YAML file and its decoded image (rows from the top).
    fn from_image(
        meta: &MapYaml,
        (width, height, values): (usize, usize, Vec<f64>),
        shown: &str,
    ) -> Result<Self, MapError> {
        let cells = values.iter().map(|&v| meta.classify(v)).collect::<Vec<_>>();
        // The image's rows from the top; the grid's from the bottom.
        let mut flipped = Vec::with_capacity(cells.len());
        for row in cells.chunks_exact(width).rev() {
            flipped.extend_from_slice(row);
        }
        Self::checked(width, height, meta.frame, flipped, shown)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Side of a cell (m).
    pub fn resolution_m(&self) -> f64 {
        self.frame.resolution_m
    }

    /// How the grid is placed in the world.
    pub fn frame(&self) -> MapFrame {
        self.frame
    }

    /// The YAML file the grid was read from, if it was.
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }

    /// The cells, row-major from the bottom row.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Cell `(i, j)` (column, row from the bottom), or `None` outside the grid.
    pub fn cell(&self, i: i64, j: i64) -> Option<Cell> {
        self.index(i, j).map(|k| self.cells[k])
    }

    /// The index of cell `(i, j)` in [`Self::cells`], or `None` outside the grid.
    pub fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (i, j) = (usize::try_from(i).ok()?, usize::try_from(j).ok()?);
        (i < self.width && j < self.height).then(|| j * self.width + i)
    }

    /// `point` in grid units: `(u, v)` with cell `(i, j)` covering `[i, i + 1) × [j, j + 1)`.
    pub fn to_grid(&self, point: Point2<f64>) -> (f64, f64) {
        let dx = point.x - self.frame.origin_x_m;
        let dy = point.y - self.frame.origin_y_m;
        let r = self.frame.resolution_m;
        if self.sin_yaw == 0.0 && self.cos_yaw == 1.0 {
            (dx / r, dy / r)
        } else {
            (
                (self.cos_yaw * dx + self.sin_yaw * dy) / r,
                (-self.sin_yaw * dx + self.cos_yaw * dy) / r,
            )
        }
    }

    /// The world point at grid coordinates `(u, v)`.
    pub fn to_world(&self, u: f64, v: f64) -> Point2<f64> {
        let r = self.frame.resolution_m;
        let (a, b) = (u * r, v * r);
        Point2::new(
            self.frame.origin_x_m + self.cos_yaw * a - self.sin_yaw * b,
            self.frame.origin_y_m + self.sin_yaw * a + self.cos_yaw * b,
        )
    }

    /// The cell `(i, j)` containing `point` (possibly outside the grid; far-away points
    /// saturate at the ends of `i64`).
    pub fn cell_of(&self, point: Point2<f64>) -> (i64, i64) {
        let (u, v) = self.to_grid(point);
        // `as` saturates (and maps NaN to 0): no overflow for any input.
        (u.floor() as i64, v.floor() as i64)
    }

    /// The world position of the centre of cell `(i, j)`.
    pub fn cell_center(&self, i: i64, j: i64) -> Point2<f64> {
        self.to_world(i as f64 + 0.5, j as f64 + 0.5)
    }

    /// Whether `point` lies in an occupied or unknown cell, or outside the grid.
    pub fn is_blocked(&self, point: Point2<f64>) -> bool {
        let (i, j) = self.cell_of(point);
        self.cell(i, j).is_none_or(Cell::blocks)
    }

    /// The cells the segment `from`–`to` passes through, in order from `from`'s cell to
    /// `to`'s (see [`Traversal`]).
    pub fn traverse(&self, from: Point2<f64>, to: Point2<f64>) -> Traversal {
        let (u0, v0) = self.to_grid(from);
        let (u1, v1) = self.to_grid(to);
        Traversal::new(u0, v0, u1, v1)
    }

    /// Whether the segment `from`–`to` is clear: no cell it passes through is occupied,
    /// unknown or outside the grid, not counting the cells of its two end points (so that a
    /// beacon mounted on an obstacle stays visible, as a beacon on a wall segment does).
    /// A point that is not finite has no line of sight.
    pub fn line_of_sight(&self, from: Point2<f64>, to: Point2<f64>) -> bool {
        if !(from.x.is_finite() && from.y.is_finite() && to.x.is_finite() && to.y.is_finite()) {
            return false;
        }
        let mut cells = self.traverse(from, to);
        cells.next();
        let last = cells.end();
        for (i, j) in cells {
            if (i, j) == last {
                continue;
            }
            if self.cell(i, j).is_none_or(Cell::blocks) {
                return false;
            }
        }
        true
    }
}

/// The cells a segment passes through, in grid units, from the first end's cell to the
/// second's: each step moves to a side neighbour, towards the end, along the axis whose next
/// cell boundary the segment reaches first (Amanatides & Woo). The number of steps is fixed
/// in advance (`|Δi| + |Δj|`), so the walk ends in the end cell whatever the rounding. Where
/// the segment passes exactly through a cell corner it steps along x first, visiting one of
/// the two cells that touch the segment only at that corner.
#[derive(Clone, Debug)]
pub struct Traversal {
    cell: (i64, i64),
    end: (i64, i64),
    step: (i64, i64),
    t_max: (f64, f64),
    t_delta: (f64, f64),
    remaining: u64,
    started: bool,
}

impl Traversal {
    /// The traversal of the segment `(u0, v0)`–`(u1, v1)` in grid units.
    /// A coordinate that is not finite gives the first cell alone.
    pub fn new(u0: f64, v0: f64, u1: f64, v1: f64) -> Self {
        let finite = u0.is_finite() && v0.is_finite() && u1.is_finite() && v1.is_finite();
        let cell = (u0.floor() as i64, v0.floor() as i64);
        let end = (u1.floor() as i64, v1.floor() as i64);
        let axis = |p0: f64, p1: f64, c: i64, e: i64| -> (i64, f64, f64) {
            let d = p1 - p0;
            if e == c || !d.is_finite() || d == 0.0 {
                return (0, f64::INFINITY, f64::INFINITY);
            }
            let step = if e > c { 1 } else { -1 };
            let boundary = if step > 0 { c as f64 + 1.0 } else { c as f64 };
            let t_max = (boundary - p0) / d;
            (step, t_max, 1.0 / d.abs())
        };
        let (si, ti, di) = axis(u0, u1, cell.0, end.0);
        let (sj, tj, dj) = axis(v0, v1, cell.1, end.1);
        let remaining = if finite {
            end.0
                .abs_diff(cell.0)
                .saturating_add(end.1.abs_diff(cell.1))
        } else {
            0
        };
        Self {
            cell,
            end: if finite { end } else { cell },
            step: (si, sj),
            t_max: (ti, tj),
            t_delta: (di, dj),
            remaining,
            started: false,
        }
    }

    /// The last cell, that of the segment's second end.
    pub fn end(&self) -> (i64, i64) {
        self.end
    }
}

impl Iterator for Traversal {
    type Item = (i64, i64);

    fn next(&mut self) -> Option<(i64, i64)> {
        if !self.started {
            self.started = true;
            return Some(self.cell);
        }
        if self.remaining == 0 {
            return None;
        }
        self.remaining -= 1;
        // An axis already in the end's column (row) never steps again; otherwise the axis
        // with the nearer boundary, x on a tie.
        let x_done = self.cell.0 == self.end.0;
        let y_done = self.cell.1 == self.end.1;
        let step_x = !x_done && (y_done || self.t_max.0 <= self.t_max.1);
        if step_x {
            self.cell.0 += self.step.0;
            self.t_max.0 += self.t_delta.0;
        } else {
            self.cell.1 += self.step.1;
            self.t_max.1 += self.t_delta.1;
        }
        Some(self.cell)
    }
}
