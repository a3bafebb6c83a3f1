//! The robustness sweep: the perturbations change what they say and nothing else, the points
//! are what the configuration asks for, a point holds exactly when its closed-loop numbers say
//! so, and the same seed gives the same result and the same files.

use tomslam::pipeline::ReproduceConfig;
use tomslam::pipeline::robustness::{
    Perturbation, PointStats, RobustnessConfig, RobustnessPoint, robustness,
};
use tomslam::progress::Silent;
use tomslam::report::robustness::{to_markdown, write_robustness};
use tomslam::scenario::Scenario;

#[test]
fn beacon_spacing_scales_the_gaps_along_the_corridor_only() {
    let base = Scenario::paper();
    let s = Perturbation::BeaconSpacing(1.1).apply(&base);
    assert_eq!(s.world.walls, base.world.walls);
    for (w, (a, b)) in base
        .world
        .beacons
        .windows(2)
        .zip(s.world.beacons.windows(2).map(|w| (w[0], w[1])))
    {
        assert!(((b.x - a.x) - 1.1 * (w[1].x - w[0].x)).abs() < 1e-12);
        assert_eq!((a.y, b.y), (w[0].y, w[1].y));
    }
    // The start (x = 0) stays where it is: a beacon there would not move.
    let origin = base.path.points()[0];
    for (a, b) in base.world.beacons.iter().zip(&s.world.beacons) {
        assert!(((b.x - origin.x) - 1.1 * (a.x - origin.x)).abs() < 1e-12);
    }
}

#[test]
fn corridor_width_scales_every_offset_across_the_corridor() {
    let base = Scenario::corridor();
    let s = Perturbation::CorridorWidth(0.9).apply(&base);
    for (a, b) in base.world.walls.iter().zip(&s.world.walls) {
        assert_eq!((a.a.x, a.b.x), (b.a.x, b.b.x));
        assert!((b.a.y - 0.9 * a.a.y).abs() < 1e-12 && (b.b.y - 0.9 * a.b.y).abs() < 1e-12);
    }
    for (a, b) in base.world.beacons.iter().zip(&s.world.beacons) {
        assert!(a.x == b.x && (b.y - 0.9 * a.y).abs() < 1e-12);
    }
    assert_eq!(s.robot, base.robot);
}

#[test]
fn noise_scales_the_standard_deviations_and_nominal_changes_nothing() {
    let base = Scenario::paper();
    assert_eq!(Perturbation::Nominal.apply(&base), base);
    let s = Perturbation::OdometryNoise(1.2).apply(&base);
    assert!((s.robot.noise.v_per_speed - 1.2 * base.robot.noise.v_per_speed).abs() < 1e-15);
    assert!(
        (s.robot.noise.v_var_per_speed_m_per_s - 1.44 * base.robot.noise.v_var_per_speed_m_per_s)
            .abs()
            < 1e-15
    );
    assert_eq!(s.world, base.world);
}

#[test]
fn points_are_one_perturbation_at_a_time_with_fins_only_where_there_are_fins() {
    let config = RobustnessConfig::new(ReproduceConfig::quick(&Scenario::paper(), 1));
    let paper = config.points(&Scenario::paper());
    assert_eq!(paper.len(), 1 + 4 + 2 + 2);
    assert_eq!(paper[0], Perturbation::Nominal);
    assert!(!paper.iter().any(|p| matches!(p, Perturbation::FinDepth(_))));
    let corridor = config.points(&Scenario::corridor());
    assert_eq!(corridor.len(), 1 + 4 + 2 + 2 + 2);
    assert!(corridor.contains(&Perturbation::FinDepth(1.1)));
}

fn holds_by_its_numbers(p: &RobustnessPoint) -> bool {
    let all = |s: &PointStats| s.reached == s.runs && s.steps_over_delta == 0;
    match (&p.dp, &p.heuristic) {
        (Some(d), Some(h)) => all(d) && (h.reached == 0 || d.time_mean_s <= h.time_mean_s),
        (Some(d), None) => all(d),
        (None, _) => false,
    }
}

#[test]
fn a_small_sweep_is_deterministic_and_holds_by_its_numbers() {
    let base = Scenario::paper();
    let mut reproduce = ReproduceConfig::quick(&base, 3);
    reproduce.runs = 1;
    let config = RobustnessConfig {
        reproduce,
        noise_factors: vec![],
        geometry_factors: vec![],
        floor_check: Some(1e-4),
    };
    let a = robustness(&base, &config, &Silent).unwrap();
    let b = robustness(&base, &config, &Silent).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.points.len(), 1);
    let p = &a.points[0];
    assert_eq!(p.law_from_start, p.certified_s.is_some());
    assert_eq!(p.law_from_start, p.no_law.is_none());
    assert_eq!(p.law_from_start, p.dp.is_some());
    assert_eq!(p.holds, holds_by_its_numbers(p));
    assert!(p.law_with_low_floor.is_some());
    let h = p.heuristic.as_ref().unwrap();
    assert_eq!(h.runs, 1);
    let md = to_markdown(&a);
    assert!(md.contains("| nominal |"), "{md}");
    let dir = tempfile::tempdir().unwrap();
    let files = write_robustness(&a, dir.path()).unwrap();
    assert_eq!(files.len(), 4);
    let json = std::fs::read(dir.path().join("robustness.json")).unwrap();
    let again = tempfile::tempdir().unwrap();
    write_robustness(&b, again.path()).unwrap();
    assert_eq!(
        json,
        std::fs::read(again.path().join("robustness.json")).unwrap()
    );
}
