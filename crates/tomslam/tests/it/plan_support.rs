//! Helpers shared by the covariance planner's tests in `plan_filter.rs`, `plan_search.rs` and
//! `plan_controller.rs`: action sequences by name and a short corridor.

use tomslam::scenario::Scenario;

pub fn names(s: &Scenario, spec: &str) -> Vec<usize> {
    let mut out = Vec::new();
    for item in spec.split(',') {
        let (n, c) = item.split_once('*').unwrap_or((item, "1"));
        let i = s.action_index(n).unwrap();
        out.extend(std::iter::repeat_n(i, c.parse().unwrap()));
    }
    out
}

/// A short corridor (5 m) with a short time limit, so brute force can enumerate everything
/// the search may do.
pub fn short(delta: f64) -> Scenario {
    Scenario::from_toml_str(&format!(
        "[path]\npoints = [[0.0, 0.0], [5.0, 0.0]]\n[mission]\ndelta = {delta}\ntime_limit_s = 80.0\n"
    ))
    .unwrap()
}
