//! Unit tests of `tomslam::geometry`.

use nalgebra::Point2;
use std::f64::consts::PI;
use tomslam::geometry::*;

#[test]
fn wrap_handles_seam_and_large_angles() {
    assert_eq!(wrap_angle(PI), -PI);
    assert_eq!(wrap_angle(-PI), -PI);
    assert!((wrap_angle(3.0 * PI) + PI).abs() < 1e-12);
    assert!((wrap_angle(-3.0 * PI) + PI).abs() < 1e-12);
    for a in [1e6, -1e6, 0.0, 1e-300, -1e-300, 7.0, -7.0] {
        let w = wrap_angle(a);
        assert!((-PI..PI).contains(&w), "{a} -> {w}");
        assert!(
            ((a - w) / (2.0 * PI)).fract().abs() < 1e-6
                || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-6
        );
    }
}

#[test]
fn segment_crossing() {
    let wall = Segment::new(Point2::new(0.0, -1.0), Point2::new(0.0, 1.0));
    assert!(wall.crosses(Point2::new(-1.0, 0.0), Point2::new(1.0, 0.0)));
    assert!(!wall.crosses(Point2::new(-1.0, 2.0), Point2::new(1.0, 2.0)));
    assert!(!wall.crosses(Point2::new(-1.0, 0.0), Point2::new(0.0, 0.0)));
}

#[test]
fn polyline_arc_length() {
    let path = Polyline::new(vec![
        Point2::new(0.0, 0.0),
        Point2::new(3.0, 0.0),
        Point2::new(3.0, 4.0),
    ])
    .unwrap();
    assert_eq!(path.length(), 7.0);
    assert_eq!(path.point_at(5.0), Point2::new(3.0, 2.0));
    assert!((path.project(Point2::new(3.5, 2.0)) - 5.0).abs() < 1e-12);
    assert!((path.heading_at(4.0) - PI / 2.0).abs() < 1e-12);
    let (s, off) = path.locate(Point2::new(3.5, 2.0));
    assert!((s - 5.0).abs() < 1e-12 && (off + 0.5).abs() < 1e-12);
    let (_, off) = path.locate(Point2::new(1.0, 0.25));
    assert!((off - 0.25).abs() < 1e-12);
}

#[test]
fn polyline_refuses_points_that_make_no_path() {
    use tomslam::geometry::PolylineError;
    let p = |x, y| Point2::new(x, y);
    assert_eq!(
        Polyline::new(vec![p(1.0, 2.0)]),
        Err(PolylineError::TooFewPoints(1))
    );
    assert!(matches!(
        Polyline::new(vec![p(0.0, 0.0), p(f64::NAN, 1.0)]),
        Err(PolylineError::NonFinite { index: 1, .. })
    ));
    assert_eq!(
        Polyline::new(vec![p(1.0, 1.0), p(1.0, 1.0)]),
        Err(PolylineError::ZeroLength)
    );
}
