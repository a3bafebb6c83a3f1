//! Unit tests of `tomslam::action`.

use tomslam::action::*;

#[test]
fn paper_action_set_matches_eqs_19_to_21() {
    let a = paper_actions();
    assert_eq!(a.len(), 9);
    let dd: Vec<f64> = a.iter().map(Action::delta_d_m).collect();
    let expected = [-0.75, -1.125, -1.5, -2.25, 0.75, 1.125, 1.5, 2.25, 0.0];
    for (x, y) in dd.iter().zip(expected) {
        assert!((x - y).abs() < 1e-12);
    }
    assert!((a[8].duration_s - 36.0).abs() < 1e-9);
    assert!(a[0].allowed(Heading::TowardGoal) && !a[0].allowed(Heading::TowardStart));
    assert!(a[4].allowed(Heading::TowardStart) && !a[4].allowed(Heading::TowardGoal));
    assert!(a[8].allowed(Heading::TowardGoal) && a[8].allowed(Heading::TowardStart));
    assert_eq!(
        a[8].heading_after(Heading::TowardGoal),
        Heading::TowardStart
    );
}
