//! Occupancy-grid maps read from the ROS `map_server` format: the cell conventions, ASCII PGM
//! and PNG images, errors for bad YAML fields and bad images, and random input never panics.

use crate::occupancy_support::{FREE, OCC, UNKNOWN, write_map};
use nalgebra::Point2;
use proptest::prelude::*;
use tomslam::world::{Cell, MapError, OccupancyGrid};

const STANDARD: &str = "resolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

#[test]
fn a_pgm_map_follows_the_ros_conventions() {
    let dir = tempfile::tempdir().unwrap();
    // 4 × 3 pixels; the black pixel is in the TOP row, column 1; an unknown one bottom right.
    let rows = vec![
        vec![FREE, OCC, FREE, FREE],
        vec![FREE, FREE, FREE, FREE],
        vec![FREE, FREE, FREE, UNKNOWN],
    ];
    let g = OccupancyGrid::load(&write_map(dir.path(), "m", &rows, STANDARD)).unwrap();
    assert_eq!((g.width(), g.height()), (4, 3));
    assert_eq!(g.resolution_m(), 0.5);
    // Row 0 of the image is the top: cell (1, 2).
    assert_eq!(g.cell(1, 2), Some(Cell::Occupied));
    assert_eq!(g.cell(1, 0), Some(Cell::Free));
    assert_eq!(g.cell(3, 0), Some(Cell::Unknown));
    assert_eq!(g.cell(4, 0), None);
    assert_eq!(g.cell(-1, 0), None);
    let occupied = g.cells().iter().filter(|c| **c == Cell::Occupied).count();
    assert_eq!(occupied, 1);
    // The origin is the lower-left corner: cell (1, 2) covers x in [-0.5, 0), y in [3, 3.5).
    assert!(g.is_blocked(Point2::new(-0.25, 3.25)));
    assert!(g.is_blocked(Point2::new(-0.49, 3.01)));
    assert!(!g.is_blocked(Point2::new(-0.51, 3.25)));
    assert!(!g.is_blocked(Point2::new(-0.25, 2.99)));
    assert_eq!(g.cell_center(1, 2), Point2::new(-0.25, 3.25));
    assert_eq!(g.cell_of(Point2::new(-1.0, 2.0)), (0, 0));
    // Unknown blocks; outside blocks.
    assert!(g.is_blocked(Point2::new(0.75, 2.25)));
    assert!(g.is_blocked(Point2::new(-1.01, 2.25)));
    assert!(g.is_blocked(Point2::new(1.01, 2.25)));
    // Negated: white is occupied, black free.
    let negated = STANDARD.replace("negate: 0", "negate: 1");
    let n = OccupancyGrid::load(&write_map(dir.path(), "n", &rows, &negated)).unwrap();
    assert_eq!(n.cell(1, 2), Some(Cell::Free));
    assert_eq!(n.cell(0, 0), Some(Cell::Occupied));
    // p = 205/255 = 0.80 with negate: occupied.
    assert_eq!(n.cell(3, 0), Some(Cell::Occupied));
}

#[test]
fn ascii_pgm_and_png_read_as_the_binary_pgm() {
    let dir = tempfile::tempdir().unwrap();
    let rows = vec![vec![OCC, FREE, UNKNOWN], vec![FREE, FREE, OCC]];
    let binary = OccupancyGrid::load(&write_map(dir.path(), "b", &rows, STANDARD)).unwrap();
    let mut p2 = String::from("P2\n# a comment\n3 2\n255\n");
    for r in &rows {
        let line: Vec<String> = r.iter().map(u8::to_string).collect();
        p2.push_str(&line.join(" "));
        p2.push('\n');
    }
    std::fs::write(dir.path().join("a.pgm"), p2).unwrap();
    let yaml = dir.path().join("a.yaml");
    std::fs::write(&yaml, format!("image: a.pgm\n{STANDARD}")).unwrap();
    let ascii = OccupancyGrid::load(&yaml).unwrap();
    assert_eq!(ascii.cells(), binary.cells());
    let flat: Vec<u8> = rows.concat();
    let png = image::GrayImage::from_raw(3, 2, flat).unwrap();
    png.save(dir.path().join("p.png")).unwrap();
    let yaml = dir.path().join("p.yaml");
    std::fs::write(&yaml, format!("image: p.png\n{STANDARD}")).unwrap();
    let from_png = OccupancyGrid::load(&yaml).unwrap();
    assert_eq!(from_png.cells(), binary.cells());
    assert_eq!(binary.cell(0, 1), Some(Cell::Occupied));
    assert_eq!(binary.cell(2, 0), Some(Cell::Occupied));
    assert_eq!(binary.cell(2, 1), Some(Cell::Unknown));
}

/// The error of loading a map whose YAML, after its `image` line, is `yaml`, as text.
fn load_error(yaml: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let rows = vec![vec![FREE, FREE], vec![FREE, OCC]];
    let yaml = write_map(dir.path(), "bad", &rows, yaml);
    let err = OccupancyGrid::load(&yaml).unwrap_err().to_string();
    assert!(err.contains("bad."), "the error names the file: {err}");
    err
}

#[test]
fn bad_yaml_fields_are_errors_that_name_the_file_and_the_field() {
    let cases: Vec<(&str, String)> = vec![
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: 0"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: -0.1"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: .nan"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: fine"),
        ),
        ("resolution", STANDARD.replace("resolution: 0.5\n", "")),
        (
            "occupied_thresh",
            STANDARD.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: -0.1"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: 0.7"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: 0.65"),
        ),
        ("origin", STANDARD.replace("[-1.0, 2.0, 0.0]", "[1.0, 2.0]")),
        (
            "origin",
            STANDARD.replace("[-1.0, 2.0, 0.0]", "[1.0, .inf, 0.0]"),
        ),
        ("negate", STANDARD.replace("negate: 0", "negate: 2")),
        ("mode", format!("{STANDARD}mode: scale\n")),
        ("colour", format!("{STANDARD}colour: red\n")),
    ];
    for (field, edit) in cases {
        let err = load_error(&edit);
        assert!(err.contains(field), "{field}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq.yaml");
    std::fs::write(&seq, "- image\n- 0.5\n").unwrap();
    let err = OccupancyGrid::load(&seq).unwrap_err().to_string();
    assert!(err.contains("mapping") && err.contains("seq.yaml"), "{err}");
    let err = load_error("resolution: [unclosed");
    assert!(err.contains("YAML"), "{err}");
}

#[test]
fn missing_unreadable_and_wrong_images_are_errors_naming_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("m.yaml");
    std::fs::write(&yaml, format!("image: nowhere.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(matches!(err, MapError::Io(_)), "{err}");
    assert!(err.to_string().contains("nowhere.pgm"), "{err}");
    // Text is no image.
    std::fs::write(dir.path().join("text.pgm"), "hello, map").unwrap();
    std::fs::write(&yaml, format!("image: text.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(matches!(err, MapError::Image { .. }), "{err}");
    assert!(err.to_string().contains("text.pgm"), "{err}");
    // A PGM header promising more pixels than there are.
    std::fs::write(dir.path().join("short.pgm"), b"P5\n10 10\n255\n\x00\x00").unwrap();
    std::fs::write(&yaml, format!("image: short.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(err.to_string().contains("short.pgm"), "{err}");
    // A JPEG-like header is the wrong format.
    std::fs::write(dir.path().join("j.pgm"), b"\xff\xd8\xff\xe0rest").unwrap();
    std::fs::write(&yaml, format!("image: j.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(err.to_string().contains("j.pgm"), "{err}");
    // The YAML itself missing.
    let err = OccupancyGrid::load(&dir.path().join("none.yaml")).unwrap_err();
    assert!(err.to_string().contains("none.yaml"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random bytes as the image (some behind a valid PGM header) and random YAML values give
    /// a map or an error, never a panic.
    #[test]
    fn random_images_and_yaml_values_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
        header in 0usize..4,
        w in 0u32..20,
        h in 0u32..20,
        resolution in prop_oneof![Just("0.1".to_owned()), Just("-1".to_owned()), Just(".nan".to_owned()), Just("x".to_owned()), any::<f64>().prop_map(|x| x.to_string())],
        occ in any::<f64>(),
        free in any::<f64>(),
        negate in prop_oneof![Just("0"), Just("1"), Just("true"), Just("7"), Just("[]")],
        origin in prop_oneof![Just("[0, 0, 0]".to_owned()), Just("[]".to_owned()), Just("{a: 1}".to_owned()), (any::<f64>(), any::<f64>(), any::<f64>()).prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]"))],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut image = match header {
            0 => Vec::new(),
            1 => format!("P5\n{w} {h}\n255\n").into_bytes(),
            2 => format!("P2\n{w} {h}\n255\n").into_bytes(),
            _ => b"\x89PNG\r\n\x1a\n".to_vec(),
        };
        image.extend_from_slice(&bytes);
        std::fs::write(dir.path().join("r.pgm"), &image).unwrap();
        let yaml = format!(
            "image: r.pgm\nresolution: {resolution}\norigin: {origin}\nnegate: {negate}\noccupied_thresh: {occ}\nfree_thresh: {free}\n"
        );
        let path = dir.path().join("r.yaml");
        std::fs::write(&path, yaml).unwrap();
        if let Ok(g) = OccupancyGrid::load(&path) {
            prop_assert_eq!(g.cells().len(), g.width() * g.height());
            prop_assert!(g.resolution_m() > 0.0);
        }
    }
}
