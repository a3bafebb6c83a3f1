//! Reading a map in the ROS `map_server` format: the YAML file and its PGM or PNG image
//! (the fields and conventions are in [`super::occupancy`]).

use super::grid::{Cell, MAX_MAP_CELLS, MapError, MapFrame, invalid};
use crate::input::open_bounded;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest map YAML file (1 MiB).
pub const MAX_MAP_YAML_BYTES: u64 = 1 << 20;
/// Largest map image file (256 MiB).
pub const MAX_MAP_IMAGE_BYTES: u64 = 256 << 20;

/// The YAML file's text.
pub(super) fn read_yaml(path: &Path) -> Result<String, MapError> {
    let mut text = String::new();
    open_bounded(path, MAX_MAP_YAML_BYTES)?
        .read_to_string(&mut text)
        .map_err(|e| MapError::Yaml {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
    Ok(text)
}

/// The fields of a map's YAML file, checked.
pub(super) struct MapYaml {
    pub(super) image: PathBuf,
    pub(super) frame: MapFrame,
    occupied_thresh: f64,
    free_thresh: f64,
    negate: bool,
}

const YAML_FIELDS: [&str; 7] = [
    "image",
    "resolution",
    "origin",
    "occupied_thresh",
    "free_thresh",
    "negate",
    "mode",
];

impl MapYaml {
    pub(super) fn parse(text: &str, path: &str) -> Result<Self, MapError> {
        use serde_norway::Value;
        let map = mapping(text, path)?;
        let get = |field: &'static str| {
            map.get(field).ok_or_else(|| MapError::MissingField {
                path: path.to_owned(),
                field,
            })
        };
        let number = |field: &'static str, v: &Value| {
            v.as_f64()
                .ok_or_else(|| invalid(path, field, shown(v), "must be a number"))
        };
        let image = match get("image")? {
            Value::String(s) if !s.trim().is_empty() => PathBuf::from(s),
            v => {
                return Err(invalid(
                    path,
                    "image",
                    shown(v),
                    "must be the image's file name, relative to the YAML file",
                ));
            }
        };
        let resolution_m = number("resolution", get("resolution")?)?;
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(invalid(
                path,
                "resolution",
                resolution_m,
                "must be a finite cell size above 0 (m)",
            ));
        }
        let [x, y, yaw] = origin(get("origin")?, path)?;
        let threshold = |field: &'static str| -> Result<f64, MapError> {
            let t = number(field, get(field)?)?;
            if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                return Err(invalid(path, field, t, "must be a probability in [0, 1]"));
            }
            Ok(t)
        };
        let occupied_thresh = threshold("occupied_thresh")?;
        let free_thresh = threshold("free_thresh")?;
        if free_thresh >= occupied_thresh {
            return Err(invalid(
                path,
                "free_thresh",
                free_thresh,
                &format!("must be below occupied_thresh = {occupied_thresh}"),
            ));
        }
        let negate = negate(get("negate")?, path)?;
        if let Some(mode) = map.get("mode")
            && mode.as_str() != Some("trinary")
        {
            return Err(invalid(
                path,
                "mode",
                shown(mode),
                "only \"trinary\" maps are read",
            ));
        }
        Ok(Self {
            image,
            frame: MapFrame {
                resolution_m,
                origin_x_m: x,
                origin_y_m: y,
                yaw_rad: yaw,
            },
            occupied_thresh,
            free_thresh,
            negate,
        })
    }

    /// The cell of a pixel value (`0..=255`).
    pub(super) fn classify(&self, value: f64) -> Cell {
        let p = if self.negate {
            value / 255.0
        } else {
            (255.0 - value) / 255.0
        };
        if p >= self.occupied_thresh {
            Cell::Occupied
        } else if p <= self.free_thresh {
            Cell::Free
        } else {
            Cell::Unknown
        }
    }
}

/// The YAML document: a mapping of known fields.
fn mapping(text: &str, path: &str) -> Result<serde_norway::Mapping, MapError> {
    let doc: serde_norway::Value = serde_norway::from_str(text).map_err(|e| MapError::Yaml {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    let serde_norway::Value::Mapping(map) = doc else {
        return Err(MapError::Yaml {
            path: path.to_owned(),
            message: "expected a mapping of fields (image, resolution, origin, ...)".to_owned(),
        });
    };
    if let Some(key) = map
        .keys()
        .find(|k| !k.as_str().is_some_and(|k| YAML_FIELDS.contains(&k)))
    {
        return Err(MapError::UnknownField {
            path: path.to_owned(),
            field: shown(key),
        });
    }
    Ok(map)
}

/// `negate: 0 | 1 | false | true`.
fn negate(v: &serde_norway::Value, path: &str) -> Result<bool, MapError> {
    match v {
        serde_norway::Value::Bool(b) => Ok(*b),
        serde_norway::Value::Number(n) if n.as_u64() == Some(0) => Ok(false),
        serde_norway::Value::Number(n) if n.as_u64() == Some(1) => Ok(true),
        v => Err(invalid(
            path,
            "negate",
            shown(v),
            "must be 0 or 1 (or false or true)",
        )),
    }
}

/// `origin: [x, y, yaw]`, three finite numbers.
fn origin(v: &serde_norway::Value, path: &str) -> Result<[f64; 3], MapError> {
    let bad = || {
        invalid(
            path,
            "origin",
            shown(v),
            "must be three finite numbers [x, y, yaw] (m, m, rad)",
        )
    };
    let o: Vec<f64> = v
        .as_sequence()
        .ok_or_else(bad)?
        .iter()
        .map(serde_norway::Value::as_f64)
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    let xyz = <[f64; 3]>::try_from(o.as_slice()).map_err(|_| bad())?;
    if xyz.iter().all(|x| x.is_finite()) {
        Ok(xyz)
    } else {
        Err(bad())
    }
}

/// A YAML value as one line of text, for messages.
fn shown(v: &serde_norway::Value) -> String {
    let text = serde_norway::to_string(v).unwrap_or_default();
    let line = text.trim().replace('\n', " ");
    if line.chars().count() > 60 {
        format!("{}…", line.chars().take(60).collect::<String>())
    } else {
        line
    }
}

/// The image's width, height and pixel values (`0..=255`, the mean of the colour channels;
/// alpha ignored) row by row from the top.
pub(super) fn read_image(path: &Path) -> Result<(usize, usize, Vec<f64>), MapError> {
    let shown = path.display().to_string();
    let mut bytes = Vec::new();
    open_bounded(path, MAX_MAP_IMAGE_BYTES)?
        .read_to_end(&mut bytes)
        .map_err(|e| MapError::Image {
            path: shown.clone(),
            message: e.to_string(),
        })?;
    decode_image(&bytes, &shown)
}

/// [`read_image`] of the image's bytes, `shown` naming it in errors.
pub(super) fn decode_image(
    bytes: &[u8],
    shown: &str,
) -> Result<(usize, usize, Vec<f64>), MapError> {
    use image::{DynamicImage, ImageFormat};
    let shown = shown.to_owned();
    let err = |message: String| MapError::Image {
        path: shown.clone(),
        message,
    };
    if bytes.len() as u64 > MAX_MAP_IMAGE_BYTES {
        return Err(err(format!(
            "{} bytes; a map image has at most {MAX_MAP_IMAGE_BYTES}",
            bytes.len()
        )));
    }
    let mut reader = image::io::Reader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| err(e.to_string()))?;
    match reader.format() {
        Some(ImageFormat::Pnm | ImageFormat::Png) => {}
        other => {
            return Err(err(format!(
                "not a PGM or PNG image (read as {})",
                other.map_or("an unknown format".to_owned(), |f| format!("{f:?}"))
            )));
        }
    }
    let mut limits = image::io::Limits::default();
    limits.max_alloc = Some(MAX_MAP_IMAGE_BYTES);
    reader.limits(limits);
    let image = reader.decode().map_err(|e| err(e.to_string()))?;
    let (w, h) = (image.width() as usize, image.height() as usize);
    if w == 0 || h == 0 || w.saturating_mul(h) > MAX_MAP_CELLS {
        return Err(MapError::Size {
            path: shown,
            width: w,
            height: h,
            max: MAX_MAP_CELLS,
        });
    }
    let values = match image {
        DynamicImage::ImageLuma8(g) => g.into_raw().into_iter().map(f64::from).collect(),
        DynamicImage::ImageLumaA8(g) => g
            .into_raw()
            .chunks_exact(2)
            .map(|p| f64::from(p[0]))
            .collect(),
        other if other.color().has_color() => other
            .to_rgb8()
            .into_raw()
            .chunks_exact(3)
            .map(|p| (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0)
            .collect(),
        other => other
            .to_luma8()
            .into_raw()
            .into_iter()
            .map(f64::from)
            .collect(),
    };
    Ok((w, h, values))
}
