//! The simulator: sensor field of view, range and line of sight, determinism, and the motion
//! noise helpers.

use nalgebra::Point2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use tomslam::geometry::{Pose2, Segment};
use tomslam::sim::{TrueRobot, scan};
use tomslam::world::{MotionNoise, SensorParams, World, unicycle};

fn noiseless() -> SensorParams {
    SensorParams {
        sigma_range_m: 0.0,
        sigma_bearing_rad: 0.0,
        ..SensorParams::default()
    }
}

fn ids(world: &World, pose: &Pose2, sensor: &SensorParams) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    scan(world, pose, sensor, &mut rng)
        .iter()
        .map(|o| o.beacon)
        .collect()
}

#[test]
fn field_of_view_and_range() {
    let world = World {
        walls: vec![],
        beacons: vec![
            Point2::new(5.0, 0.0),  // ahead
            Point2::new(-5.0, 0.0), // behind
            Point2::new(0.0, 5.0),  // exactly at +90°: on the edge, visible
            Point2::new(-1.0, 5.0), // just behind the left edge
            Point2::new(19.9, 0.0), // inside the range
            Point2::new(20.1, 0.0), // outside the range
            Point2::new(3.0, -4.0), // ahead right
        ],
        grid: None,
    };
    let pose = Pose2::new(0.0, 0.0, 0.0);
    assert_eq!(ids(&world, &pose, &noiseless()), vec![0, 2, 4, 6]);
    // Facing −x the other half is visible (the beacon at +90° is now at −90°, still on the edge).
    let back = Pose2::new(0.0, 0.0, PI);
    assert_eq!(ids(&world, &back, &noiseless()), vec![1, 2, 3]);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let obs = scan(&world, &pose, &noiseless(), &mut rng);
    assert!((obs[1].bearing_rad - PI / 2.0).abs() < 1e-12);
    assert!((obs[3].bearing_rad + (4.0f64).atan2(3.0)).abs() < 1e-12);
    assert!((obs[3].range_m - 5.0).abs() < 1e-12);
}

#[test]
fn walls_block_line_of_sight() {
    let world = World {
        walls: vec![Segment::new(Point2::new(2.0, -1.0), Point2::new(2.0, 1.0))],
        beacons: vec![Point2::new(4.0, 0.0), Point2::new(4.0, 3.0)],
        grid: None,
    };
    assert!(!world.visible(Point2::new(0.0, 0.0), Point2::new(4.0, 0.0)));
    assert!(world.visible(Point2::new(0.0, 0.0), Point2::new(4.0, 3.0)));
    assert_eq!(
        ids(&world, &Pose2::new(0.0, 0.0, 0.0), &noiseless()),
        vec![1]
    );
}

#[test]
fn corridor_layout() {
    let world = World::corridor();
    assert_eq!(world.beacons.len(), 21);
    assert_eq!(world.beacons[0], Point2::new(-2.0, 1.2));
    assert_eq!(world.beacons[1], Point2::new(-0.5, -1.2));
    assert_eq!(world.beacons[20], Point2::new(28.0, 1.2));
    // From the start facing +x the fins before each beacon hide all but the nearest two
    // beacons ahead (x = 1.0 and 2.5); without the fins, every beacon with x > 0 within 20 m
    // (x = 20.5 is 20.04 m away) would be seen.
    let seen = ids(&world, &Pose2::new(0.0, 0.0, 0.0), &SensorParams::default());
    assert_eq!(seen, vec![2, 3]);
    let open = World {
        walls: world.walls[..2].to_vec(),
        beacons: world.beacons.clone(),
        grid: None,
    };
    let seen = ids(&open, &Pose2::new(0.0, 0.0, 0.0), &SensorParams::default());
    assert_eq!(seen, (2..=14).collect::<Vec<_>>());
    // Facing the start from the middle, the shallower fins let the robot see farther back.
    let back = ids(&world, &Pose2::new(13.0, 0.0, PI), &SensorParams::default());
    assert!(back.len() > 2, "{back:?}");
}

#[test]
fn same_seed_same_observations() {
    let world = World::corridor();
    let pose = Pose2::new(3.0, 0.2, 0.1);
    let sensor = SensorParams::default();
    let a = scan(&world, &pose, &sensor, &mut ChaCha8Rng::seed_from_u64(42));
    let b = scan(&world, &pose, &sensor, &mut ChaCha8Rng::seed_from_u64(42));
    let c = scan(&world, &pose, &sensor, &mut ChaCha8Rng::seed_from_u64(43));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert!(a.windows(2).all(|w| w[0].beacon < w[1].beacon));
    assert!(a.iter().all(|o| (-PI..PI).contains(&o.bearing_rad)));
    let mut r1 = TrueRobot { pose };
    let mut r2 = TrueRobot { pose };
    let (mut g1, mut g2) = (ChaCha8Rng::seed_from_u64(7), ChaCha8Rng::seed_from_u64(7));
    for _ in 0..100 {
        r1.step(0.15, 0.02, 0.1, &MotionNoise::default(), &mut g1);
        r2.step(0.15, 0.02, 0.1, &MotionNoise::default(), &mut g2);
    }
    assert_eq!(r1, r2);
}

#[test]
fn bearing_noise_is_wrapped_at_the_seam() {
    let world = World {
        walls: vec![],
        beacons: vec![Point2::new(-5.0, 1e-9)],
        grid: None,
    };
    // Facing −x, the beacon is straight ahead; with a wide FOV and big noise the wrapped
    // bearing must stay in [−π, π).
    let sensor = SensorParams {
        fov_rad: 2.0 * PI,
        sigma_bearing_rad: 0.5,
        ..SensorParams::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        for o in scan(&world, &Pose2::new(0.0, 0.0, 0.0), &sensor, &mut rng) {
            assert!((-PI..PI).contains(&o.bearing_rad));
        }
    }
}

#[test]
fn motion_noise_helpers() {
    let n = MotionNoise::default();
    let (sv, sw) = n.sigmas(-0.15, 0.1);
    assert!((sv - (n.v_floor_m_per_s + 0.15 * n.v_per_speed)).abs() < 1e-15);
    let expect_w = n.w_floor_rad_per_s + 0.15 * n.w_per_speed_rad_per_m + 0.1 * n.w_per_rate;
    assert!((sw - expect_w).abs() < 1e-15);
    let (qv, qw) = n.scaled_variance(0.25).sigmas(-0.15, 0.1);
    assert!((qv * qv - 0.25 * sv * sv).abs() < 1e-15);
    assert!((qw * qw - 0.25 * sw * sw).abs() < 1e-15);
    let p = unicycle(&Pose2::new(1.0, 2.0, PI / 2.0), 0.5, 1.0, 2.0);
    assert!((p.x_m - 1.0).abs() < 1e-12 && (p.y_m - 3.0).abs() < 1e-12);
    assert!((p.heading_rad - (PI / 2.0 + 2.0 - 2.0 * PI)).abs() < 1e-12);
}

#[test]
fn configs_round_trip_and_reject_unknown_fields() {
    let world = World::corridor();
    let json = serde_json::to_string(&world).unwrap();
    assert_eq!(serde_json::from_str::<World>(&json).unwrap(), world);
    let sensor = SensorParams::default();
    let json = serde_json::to_string(&sensor).unwrap();
    assert_eq!(serde_json::from_str::<SensorParams>(&json).unwrap(), sensor);
    let typo = json.replace("max_range_m", "max_rang_m");
    assert!(serde_json::from_str::<SensorParams>(&typo).is_err());
    let noise = MotionNoise::default();
    let json = serde_json::to_string(&noise).unwrap();
    assert_eq!(serde_json::from_str::<MotionNoise>(&json).unwrap(), noise);
}
