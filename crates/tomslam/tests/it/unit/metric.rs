//! Unit tests of `tomslam::metric`.

use nalgebra::DMatrix;
use tomslam::metric::*;

#[test]
fn metrics_on_known_matrix() {
    let mut p = DMatrix::<f64>::zeros(5, 5);
    p[(0, 0)] = 0.01;
    p[(1, 1)] = 0.02;
    p[(2, 2)] = 0.005;
    p[(3, 3)] = 0.5;
    p[(4, 4)] = 0.1;
    assert_eq!(ErrorMetric::MaxDiagPoseCov.eval(&p), 0.02);
    assert!((ErrorMetric::TracePoseCov.eval(&p) - 0.035).abs() < 1e-15);
    assert_eq!(ErrorMetric::MaxDiagFullCov.eval(&p), 0.5);
    assert!((ErrorMetric::DetPoseCov.eval(&p) - 1e-6).abs() < 1e-18);
}
