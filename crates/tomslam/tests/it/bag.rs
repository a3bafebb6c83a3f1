//! ROS 2 bags: the CDR layouts against bytes written by rosbags (an independent writer, the
//! fixture `tests/data/bags/rosbags_odometry.mcap` and the script that made it), its
//! transitions, the round trip simulate → bag → transitions, and the errors that name the
//! topic or message.

use proptest::prelude::*;
use std::collections::BTreeMap;
use tomslam::action::Heading;
use tomslam::bag::{self, BagError, BagOptions, CommandSource, messages};
use tomslam::collect::transitions_of;
use tomslam::geometry::Pose2;
use tomslam::mission::run_mission;
use tomslam::scenario::Scenario;

const FIXTURE: &[u8] = include_bytes!("../data/bags/rosbags_odometry.mcap");

fn fixture_options() -> BagOptions {
    BagOptions {
        pose_topic: "/odometry/filtered".to_owned(),
        ..BagOptions::default()
    }
}

/// The raw messages of a topic in the fixture.
fn raw(bytes: &[u8], topic: &str) -> Vec<(u64, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, m.data.into_owned()))
        .collect()
}

#[test]
fn the_cdr_layouts_match_bytes_written_by_rosbags() {
    // Decoding each rosbags message and encoding it again gives its bytes: the alignment,
    // the strings and the fixed arrays are laid out as rosbags lays them. (The orientation,
    // bytes 60..92 of an Odometry with these frame names, goes through the yaw and back, so
    // it is compared as a value.)
    let odometry = raw(FIXTURE, "/odometry/filtered");
    assert_eq!(odometry.len(), 84);
    for (_, data) in &odometry {
        let p = messages::read_odometry(data).unwrap();
        assert_eq!(p.frame_id, "map");
        let again = messages::odometry(
            (p.stamp_ns, "map", "base_link"),
            &p.pose,
            &p.covariance,
            (0.0, 0.0),
        );
        assert_eq!(again.len(), data.len());
        assert_eq!(again[..60], data[..60]);
        assert_eq!(again[92..], data[92..]);
        let back = messages::read_odometry(&again).unwrap();
        assert!((back.pose.heading_rad - p.pose.heading_rad).abs() < 1e-12);
    }
    for (_, data) in raw(FIXTURE, "/cmd_vel") {
        let (v, w) = messages::read_twist(&data).unwrap();
        assert_eq!(messages::twist(v, w), data);
    }
    let labels: Vec<String> = raw(FIXTURE, "/actions")
        .iter()
        .map(|(_, d)| messages::read_string(d).unwrap())
        .collect();
    assert_eq!(labels, ["fwd15", "fwd15", "rotate", "back10"]);
    for (_, data) in raw(FIXTURE, "/actions") {
        let text = messages::read_string(&data).unwrap();
        assert_eq!(messages::string(&text), data);
    }
}

#[test]
fn the_schemas_of_the_fixture_are_the_definitions_tomslam_writes() {
    let mut seen = 0;
    for m in mcap::MessageStream::new(FIXTURE).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(m.channel.message_encoding, "cdr");
        let ours = messages::definition(&schema.name).unwrap();
        assert_eq!(
            std::str::from_utf8(&schema.data).unwrap().trim_end(),
            ours.trim_end()
        );
        seen += 1;
    }
    assert!(seen > 200);
}

/// The fixture's covariance at t (as `make_fixture.py` writes it) and its p.
fn fixture_p(t: f64) -> f64 {
    let xx = 1e-5 * (1.0 + t);
    let yy = 0.5e-5 * (1.0 + t).powf(1.2);
    let yaw = 2e-6 * (1.0 + t);
    xx.max(yy).max(yaw)
}

#[test]
fn a_bag_written_by_rosbags_becomes_the_transitions_of_its_actions() {
    let scenario = Scenario::corridor();
    let expected = [
        ("fwd15", 2.0, 17.0, 26.0, Heading::TowardGoal),
        ("fwd15", 17.0, 32.0, 23.75, Heading::TowardGoal),
        ("rotate", 32.0, 68.0, 21.5, Heading::TowardGoal),
        ("back10", 68.0, 83.0, 21.5, Heading::TowardStart),
    ];
    let labels = BagOptions {
        commands: CommandSource::Labels("/actions".to_owned()),
        ..fixture_options()
    };
    for options in [fixture_options(), labels] {
        let got = bag::transitions_from_bag(FIXTURE, &scenario, &options).unwrap();
        assert!(got.skipped.is_empty(), "{:?}", got.skipped);
        assert_eq!(got.transitions.len(), expected.len());
        for (k, (t, (name, t0, t1, d, heading))) in got.transitions.iter().zip(expected).enumerate()
        {
            assert_eq!(t.action, name);
            assert_eq!(t.heading, heading);
            assert_eq!(t.step, k);
            assert!((t.p_k - fixture_p(t0)).abs() < 1e-15, "{t:?}");
            assert!((t.p_k1 - fixture_p(t1)).abs() < 1e-15, "{t:?}");
            assert!((t.d_k - d).abs() < 1e-12);
        }
    }
    // The arc length of the recorded positions: 4.5 m forward, none in the rotation.
    let arc = BagOptions {
        distance: Some(bag::BagDistance::ArcLength),
        ..fixture_options()
    };
    let got = bag::transitions_from_bag(FIXTURE, &scenario, &arc).unwrap();
    let d: Vec<f64> = got.transitions.iter().map(|t| t.d_k).collect();
    for (a, b) in d.iter().zip([26.0, 23.75, 21.5, 21.5]) {
        assert!((a - b).abs() < 1e-9, "{d:?}");
    }
}

#[test]
fn a_slower_speed_tolerance_than_the_commands_leaves_them_unmatched() {
    // 0.15 m/s is fwd15; with the scenario's fwd15 at 0.16 m/s and a 5 % tolerance nothing
    // drives forward, and the skipped stretch says why.
    let mut config = tomslam::scenario::ScenarioConfig::default();
    for a in &mut config.actions {
        if a.name == "fwd15" {
            a.speed_m_per_s = Some(0.16);
        }
    }
    let scenario = config.validate().unwrap();
    let got = bag::transitions_from_bag(FIXTURE, &scenario, &fixture_options()).unwrap();
    assert!(got.transitions.iter().all(|t| t.action != "fwd15"));
    assert!(
        got.skipped
            .iter()
            .any(|s| s.reason.contains("driving at 0.1500 m/s")
                && (s.duration_s - 30.0).abs() < 1e-9),
        "{:?}",
        got.skipped
    );
}

fn round_trip(scenario: &Scenario, spec: &str, seed: u64) {
    let mut c = tomslam::controllers::ControllerSpec::parse(spec, scenario, false)
        .unwrap()
        .make();
    let log = run_mission(scenario, c.as_mut(), &bag::export_options(scenario, seed)).unwrap();
    let bytes = bag::write_bag(std::io::Cursor::new(Vec::new()), scenario, &log)
        .unwrap()
        .into_inner();
    let want = transitions_of(&log, 0, seed);
    for commands in [
        CommandSource::Twist("/cmd_vel".to_owned()),
        CommandSource::Labels("/tomslam/action".to_owned()),
    ] {
        let options = BagOptions {
            commands,
            ..BagOptions::default()
        };
        let got = bag::transitions_from_bag(&bytes, scenario, &options).unwrap();
        assert!(got.skipped.is_empty(), "{spec}: {:?}", got.skipped);
        assert_eq!(got.transitions.len(), want.len(), "{spec}");
        for (k, (g, w)) in got.transitions.iter().zip(&want).enumerate() {
            assert_eq!(g.action, w.action, "{spec} step {k}");
            assert_eq!(g.heading, w.heading, "{spec} step {k}");
            assert_eq!(g.step, k);
            assert!((g.p_k - w.p_k).abs() <= 1e-12, "{spec} step {k}");
            assert!((g.p_k1 - w.p_k1).abs() <= 1e-12, "{spec} step {k}");
            assert!((g.d_k - w.d_k).abs() < 1e-9, "{spec} step {k}");
            assert!((g.d_min_m.unwrap() - w.d_min_m.unwrap()).abs() < 1e-9);
        }
    }
}

#[test]
fn simulate_then_bag_then_transitions_gives_the_transitions_of_the_run() {
    let scenario = Scenario::corridor();
    // The paper's heuristic: forward, rotations and backward drives.
    round_trip(&scenario, "hysteresis", 1);
    // Speeds changing between drives of one direction.
    round_trip(
        &scenario,
        "script:fwd5*2,fwd15,fwd7.5,rotate,back5,back15,rotate,rotate,rotate,fwd10*2",
        3,
    );
}

#[test]
fn a_simulated_bag_has_its_topics_types_and_counts() {
    let scenario = Scenario::corridor();
    let mut c =
        tomslam::controllers::ControllerSpec::parse("script:fwd15*2,rotate", &scenario, false)
            .unwrap()
            .make();
    let log = run_mission(&scenario, c.as_mut(), &bag::export_options(&scenario, 2)).unwrap();
    let bytes = bag::write_bag(std::io::Cursor::new(Vec::new()), &scenario, &log)
        .unwrap()
        .into_inner();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let header_profile = {
        let mut r = mcap::read::LinearReader::new(&bytes).unwrap();
        match r.next().unwrap().unwrap() {
            mcap::records::Record::Header(h) => h.profile,
            _ => panic!("no header first"),
        }
    };
    assert_eq!(header_profile, "ros2");
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let stats = summary.stats.unwrap();
    for (id, ch) in &summary.channels {
        counts.insert(ch.topic.clone(), stats.channel_message_counts[id]);
        let schema = ch.schema.as_ref().unwrap();
        let want = bag::TOPICS.iter().find(|(t, _)| *t == ch.topic).unwrap().1;
        assert_eq!(schema.name, want);
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(ch.message_encoding, "cdr");
    }
    let scans = log.scans.len() as u64;
    assert_eq!(counts.len(), bag::TOPICS.len());
    assert_eq!(counts["/ground_truth"], scans);
    assert_eq!(counts["/returns"], scans);
    assert_eq!(counts["/tf"], scans);
    assert_eq!(counts["/tomslam/action"], 3);
    assert_eq!(counts["/path"], 1);
    assert_eq!(counts["/map/markers"], 1);
    assert!(counts["/pose"] >= scans);
    // The last estimate on /pose is the last scan's, with its P_rr.
    let last = raw(&bytes, "/pose").pop().unwrap();
    let p = messages::read_pose_with_covariance_stamped(&last.1).unwrap();
    let s = log.scans.last().unwrap();
    assert_eq!(messages::pose_cov_of(&p.covariance), s.pose_cov);
    assert!((p.pose.x_m - s.estimate.x_m).abs() < 1e-12);
}

/// A bag with one pose topic of `type_name` (messages given) and a /cmd_vel.
fn bag_of(type_name: &str, poses: &[(u64, Vec<u8>)], commands: &[(u64, Vec<u8>)]) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .profile("ros2")
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let def = messages::definition(type_name).unwrap_or("");
    let s1 = w.add_schema(type_name, "ros2msg", def.as_bytes()).unwrap();
    let s2 = w
        .add_schema(
            messages::TWIST,
            "ros2msg",
            messages::definition(messages::TWIST).unwrap().as_bytes(),
        )
        .unwrap();
    let c1 = w.add_channel(s1, "/pose", "cdr", &BTreeMap::new()).unwrap();
    let c2 = w
        .add_channel(s2, "/cmd_vel", "cdr", &BTreeMap::new())
        .unwrap();
    for (channel, list) in [(c1, poses), (c2, commands)] {
        for (k, (t, data)) in list.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                log_time: *t,
                publish_time: *t,
            };
            w.write_to_known_channel(&header, data).unwrap();
        }
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn pose_msg(t_s: f64, var: f64) -> (u64, Vec<u8>) {
    let ns = (t_s * 1e9) as i64;
    let cov = messages::covariance36(&[var, 0.0, 0.0, var, 0.0, var]);
    (
        ns as u64,
        messages::pose_with_covariance_stamped(ns, "map", &Pose2::new(0.0, 0.0, 0.0), &cov),
    )
}

fn commands() -> Vec<(u64, Vec<u8>)> {
    (0..=30)
        .map(|k| {
            (
                k as u64 * 1_000_000_000,
                messages::twist(if k < 30 { 0.15 } else { 0.0 }, 0.0),
            )
        })
        .collect()
}

fn error_of(bytes: &[u8], options: &BagOptions) -> BagError {
    bag::transitions_from_bag(bytes, &Scenario::corridor(), options).unwrap_err()
}

#[test]
fn bad_bags_give_errors_that_name_the_topic_or_message() {
    let good: Vec<_> = (0..=30)
        .map(|k| pose_msg(k as f64, 1e-4 * k as f64))
        .collect();
    let ok = bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &good, &commands());
    let got =
        bag::transitions_from_bag(&ok, &Scenario::corridor(), &BagOptions::default()).unwrap();
    assert_eq!(got.transitions.len(), 2);

    // An unknown topic: the message lists the bag's topics.
    let e = error_of(
        &ok,
        &BagOptions {
            pose_topic: "/slam/pose".to_owned(),
            ..BagOptions::default()
        },
    );
    let text = e.to_string();
    assert!(matches!(e, BagError::UnknownTopic { .. }), "{text}");
    assert!(
        text.contains("/slam/pose") && text.contains("/cmd_vel (geometry_msgs/msg/Twist)"),
        "{text}"
    );
    let e = error_of(
        &ok,
        &BagOptions {
            commands: CommandSource::Twist("/cmd".to_owned()),
            ..BagOptions::default()
        },
    );
    assert!(
        e.to_string().contains("topic /cmd is not in the bag"),
        "{e}"
    );

    // A pose without covariance.
    let stamped: Vec<_> = (0..3)
        .map(|k| (k * 1_000_000_000, vec![0, 1, 0, 0]))
        .collect();
    let e = error_of(
        &bag_of("geometry_msgs/msg/PoseStamped", &stamped, &commands()),
        &BagOptions::default(),
    );
    assert!(matches!(e, BagError::MissingCovariance { .. }), "{e}");
    assert!(e.to_string().contains("/pose") && e.to_string().contains("no covariance"));

    // A zero covariance throughout.
    let zero: Vec<_> = (0..=30).map(|k| pose_msg(k as f64, 0.0)).collect();
    let e = error_of(
        &bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &zero, &commands()),
        &BagOptions::default(),
    );
    assert!(e.to_string().contains("zero in all 31 messages"), "{e}");

    // A negative variance, named by message.
    let mut neg = good.clone();
    neg[7] = pose_msg(7.0, -1e-4);
    let e = error_of(
        &bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &neg, &commands()),
        &BagOptions::default(),
    );
    assert!(
        e.to_string()
            .contains("topic /pose, message 7: the xx variance is negative"),
        "{e}"
    );

    // Stamps going back in time, named by message.
    let mut back = good.clone();
    back[12] = pose_msg(3.5, 1e-4);
    let e = error_of(
        &bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &back, &commands()),
        &BagOptions::default(),
    );
    assert!(matches!(e, BagError::OutOfOrder { record: 12, .. }), "{e}");
    assert!(
        e.to_string()
            .contains("topic /pose, message 12: stamp 3.500000000 s is earlier"),
        "{e}"
    );

    // A message cut short.
    let mut cut = good.clone();
    cut[4].1.truncate(60);
    let e = error_of(
        &bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &cut, &commands()),
        &BagOptions::default(),
    );
    assert!(
        e.to_string()
            .starts_with("topic /pose, message 4: the message ends"),
        "{e}"
    );

    // A truncated file.
    for len in [10, FIXTURE.len() / 2, FIXTURE.len() - 3] {
        let e =
            bag::transitions_from_bag(&FIXTURE[..len], &Scenario::corridor(), &fixture_options())
                .unwrap_err();
        assert!(matches!(e, BagError::Truncated { .. }), "{len}: {e}");
    }

    // A label that names no action.
    let labels = BagOptions {
        commands: CommandSource::Labels("/actions".to_owned()),
        ..fixture_options()
    };
    let mut config = tomslam::scenario::ScenarioConfig::default();
    config.actions.retain(|a| a.name != "back10");
    let e = bag::transitions_from_bag(FIXTURE, &config.validate().unwrap(), &labels).unwrap_err();
    assert!(
        e.to_string()
            .contains("topic /actions, message 3: \"back10\" is not an action"),
        "{e}"
    );

    // A metric that needs the landmarks.
    let mut config = tomslam::scenario::ScenarioConfig::default();
    config.mission.metric = tomslam::metric::ErrorMetric::MaxDiagFullCov;
    let e = bag::transitions_from_bag(FIXTURE, &config.validate().unwrap(), &fixture_options())
        .unwrap_err();
    assert!(matches!(e, BagError::Metric(_)), "{e}");
}

#[test]
fn a_record_running_past_its_chunk_is_an_error_naming_the_chunk() {
    // Byte 43 387 of the fixture set to 139 (found by the property test below) lengthens a
    // record inside a chunk past the chunk's end: the MCAP reader would read on into the next
    // records and overflow its count of the chunk's bytes.
    let mut changed = FIXTURE.to_vec();
    changed[43_387] = 139;
    let e =
        bag::transitions_from_bag(&changed, &Scenario::corridor(), &fixture_options()).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, BagError::BadChunk { .. }), "{text}");
    assert!(
        text.starts_with("the MCAP chunk at byte ") && text.contains("runs past"),
        "{text}"
    );
    // The check passes the intact fixture and refuses a chunk whose records field is longer
    // than the chunk.
    assert_eq!(bag::chunks::check_chunks(FIXTURE), Ok(()));
    let chunk = first_chunk(FIXTURE);
    let mut long = FIXTURE.to_vec();
    let records_len_at = chunk + 9 + 28 + 4 + compression_len(FIXTURE, chunk);
    long[records_len_at + 7] = 0x7f;
    let bad = bag::chunks::check_chunks(&long).unwrap_err();
    assert_eq!(bad.at, chunk);
    assert!(bad.what.contains("records field"), "{}", bad.what);
}

/// Offset of the fixture's first chunk record (opcode 6), walking the top-level records.
fn first_chunk(bytes: &[u8]) -> usize {
    let mut at = 8;
    loop {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 6 {
            return at;
        }
        at += 9 + len;
    }
}

/// Length of the compression string of the chunk record at `at`.
fn compression_len(bytes: &[u8], at: usize) -> usize {
    let p = at + 9 + 28;
    u32::from_le_bytes(bytes[p..p + 4].try_into().unwrap()) as usize
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Damaged bags give errors, never panics: a cut anywhere, or a byte changed anywhere.
    #[test]
    fn damaged_bags_give_errors_not_panics(cut in 0usize..FIXTURE.len(), at in 0usize..FIXTURE.len(), byte: u8) {
        let scenario = Scenario::corridor();
        let r = bag::transitions_from_bag(&FIXTURE[..cut], &scenario, &fixture_options());
        prop_assert!(r.is_err());
        let mut changed = FIXTURE.to_vec();
        changed[at] = byte;
        let _ = bag::transitions_from_bag(&changed, &scenario, &fixture_options());
    }

    /// The CDR reader never panics and never reads past the message.
    #[test]
    fn cdr_reads_of_random_bytes_end_in_a_value_or_an_error(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = messages::read_odometry(&bytes);
        let _ = messages::read_pose_with_covariance_stamped(&bytes);
        let _ = messages::read_twist(&bytes);
        let _ = messages::read_string(&bytes);
    }
}

#[test]
fn extreme_log_times_give_no_transition_rather_than_an_overflow() {
    // A drive commanded for 2⁶³ ns: as many actions as there are poses at most, none of which
    // has a pose at its end.
    let poses: Vec<_> = (0..5).map(|k| pose_msg(k as f64, 1e-4)).collect();
    let cmds = vec![
        (0, messages::twist(0.15, 0.0)),
        (u64::MAX - 1, messages::twist(0.0, 0.0)),
    ];
    let bytes = bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &poses, &cmds);
    let got =
        bag::transitions_from_bag(&bytes, &Scenario::corridor(), &BagOptions::default()).unwrap();
    assert!(got.transitions.is_empty());
    assert!(!got.skipped.is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// A robot's log as it comes: poses at 20 Hz with stamps offset from the actions'
    /// boundaries, commands at 10 Hz with jittered times and speeds within 2 % of the action's.
    /// The actions are found, and p is the pose's nearest the boundaries.
    #[test]
    fn jittered_commands_and_offset_stamps_still_give_the_actions(
        offset_ms in 0u64..25,
        jitter_ms in proptest::collection::vec(0u64..8, 451),
        noise in proptest::collection::vec(-0.02f64..0.02, 451),
    ) {
        // 0–30 s at 0.10 m/s (two fwd10), 30–66 s at 5°/s (rotate), then a stop.
        let var = |t: f64| 1e-5 * (1.0 + t);
        let poses: Vec<_> = (0..=1400)
            .map(|k| pose_msg(k as f64 * 0.05 + offset_ms as f64 * 1e-3, var(k as f64 * 0.05)))
            .collect();
        let rate = 5f64.to_radians();
        let cmds: Vec<_> = (0..=660)
            .map(|k| {
                let t = k as f64 * 0.1;
                let j = jitter_ms.get(k % 451).copied().unwrap_or(0) as f64 * 1e-3;
                let e = 1.0 + noise.get(k % 451).copied().unwrap_or(0.0);
                let (v, w) = if k < 300 { (0.1 * e, 0.0) } else if k < 660 { (0.0, rate * e) } else { (0.0, 0.0) };
                // The first command of each run is on time; the others jitter.
                let late = if k == 0 || k == 300 || k == 660 { 0.0 } else { j };
                (((t + late) * 1e9) as u64, messages::twist(v, w))
            })
            .collect();
        let bytes = bag_of(messages::POSE_WITH_COVARIANCE_STAMPED, &poses, &cmds);
        let got = bag::transitions_from_bag(&bytes, &Scenario::corridor(), &BagOptions::default()).unwrap();
        let actions: Vec<&str> = got.transitions.iter().map(|t| t.action.as_str()).collect();
        prop_assert_eq!(actions, vec!["fwd10", "fwd10", "rotate"]);
        // The pose nearest each boundary is the 20 Hz one at most 25 ms early.
        for (t, (t0, t1)) in got.transitions.iter().zip([(0.0, 15.0), (15.0, 30.0), (30.0, 66.0)]) {
            let near = |b: f64| {
                let k = ((b - offset_ms as f64 * 1e-3) / 0.05).round();
                var(k * 0.05)
            };
            prop_assert!((t.p_k - near(t0)).abs() < 1e-15);
            prop_assert!((t.p_k1 - near(t1)).abs() < 1e-15);
        }
    }
}
