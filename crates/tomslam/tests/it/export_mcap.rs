//! MCAP export: a short mission written as MCAP and read back with the mcap crate's reader —
//! the topics, their Foxglove schemas and encodings, one message per scan or decision step,
//! log times = simulated time, and returns that land on the beacons.

use std::collections::BTreeMap;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::report::mcap::{TOPICS, export_options, write_mcap};
use tomslam::scenario::Scenario;

#[test]
fn a_mission_written_as_mcap_reads_back_with_its_topics_schemas_and_counts() {
    let scenario = Scenario::corridor();
    let mut c =
        tomslam::controllers::ControllerSpec::parse("script:fwd15*2,rotate", &scenario, false)
            .unwrap()
            .make();
    let log = run_mission(&scenario, c.as_mut(), &export_options(&scenario, 4)).unwrap();
    assert!(log.scans.iter().any(|s| !s.returns.is_empty()));
    let bytes = write_mcap(std::io::Cursor::new(Vec::new()), &scenario, &log)
        .unwrap()
        .into_inner();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"));

    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut schemas: BTreeMap<String, (String, String, String)> = BTreeMap::new();
    let mut last_time = 0;
    let mut returns_seen = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        let schema = m.channel.schema.as_ref().unwrap();
        schemas.insert(
            topic.clone(),
            (
                schema.name.clone(),
                schema.encoding.clone(),
                m.channel.message_encoding.clone(),
            ),
        );
        let schema_json: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(schema_json["title"], schema.name.as_str());
        assert!(m.log_time >= last_time, "messages in time order");
        last_time = m.log_time;
        let msg: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if topic == "/laser/returns" {
            // The points, placed at the true pose, fall near the beacons.
            let data = msg["data"].as_str().unwrap();
            let raw = decode_base64(data);
            assert_eq!(raw.len() % 8, 0);
            let p = &msg["pose"];
            let (x0, y0) = (
                p["position"]["x"].as_f64().unwrap(),
                p["position"]["y"].as_f64().unwrap(),
            );
            let yaw = 2.0
                * p["orientation"]["z"]
                    .as_f64()
                    .unwrap()
                    .atan2(p["orientation"]["w"].as_f64().unwrap());
            for pt in raw.chunks(8) {
                let u = f64::from(f32::from_le_bytes(pt[0..4].try_into().unwrap()));
                let v = f64::from(f32::from_le_bytes(pt[4..8].try_into().unwrap()));
                let (x, y) = (
                    x0 + yaw.cos() * u - yaw.sin() * v,
                    y0 + yaw.sin() * u + yaw.cos() * v,
                );
                let nearest = scenario
                    .world
                    .beacons
                    .iter()
                    .map(|b| (b.x - x).hypot(b.y - y))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest < 0.3,
                    "return at ({x}, {y}) is {nearest} m from every beacon"
                );
                returns_seen += 1;
            }
        }
        if topic == "/mission/state" {
            assert!(msg["p"].is_number() && msg["d_m"].is_number());
        }
        *counts.entry(topic).or_default() += 1;
    }
    let expected_topics: Vec<&str> = {
        let mut t = TOPICS.to_vec();
        t.sort_unstable();
        t
    };
    assert_eq!(
        counts.keys().map(String::as_str).collect::<Vec<_>>(),
        expected_topics
    );
    let scans = log.scans.len();
    assert_eq!(counts["/map"], 1);
    assert_eq!(counts["/truth/pose"], scans);
    assert_eq!(counts["/estimate/pose"], scans);
    assert_eq!(counts["/estimate/covariance"], scans);
    assert_eq!(counts["/laser/returns"], scans);
    assert_eq!(counts["/mission/state"], log.steps.len());
    // Landmarks once per second of simulated time (scans every 0.3 s), and at the last scan.
    let landmarks = counts["/estimate/landmarks"];
    assert!(
        landmarks > scans / 4 && landmarks < scans / 2,
        "{landmarks} of {scans}"
    );
    assert_eq!(
        returns_seen,
        log.scans.iter().map(|s| s.returns.len()).sum::<usize>()
    );
    assert_eq!(last_time, (log.summary.time_s * 1e9).round() as u64);
    for (topic, name) in [
        ("/map", "foxglove.SceneUpdate"),
        ("/truth/pose", "foxglove.PoseInFrame"),
        ("/estimate/pose", "foxglove.PoseInFrame"),
        ("/estimate/covariance", "foxglove.SceneUpdate"),
        ("/estimate/landmarks", "foxglove.SceneUpdate"),
        ("/laser/returns", "foxglove.PointCloud"),
        ("/mission/state", "tomslam.MissionState"),
    ] {
        assert_eq!(
            schemas[topic],
            (name.to_owned(), "jsonschema".to_owned(), "json".to_owned()),
            "{topic}"
        );
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.channels.len(), TOPICS.len());

    // A log without scans cannot be exported.
    let mut c = tomslam::controllers::ControllerSpec::parse("script:fwd15", &scenario, false)
        .unwrap()
        .make();
    let bare = run_mission(
        &scenario,
        c.as_mut(),
        &RunOptions {
            record_scans: false,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let e = write_mcap(std::io::Cursor::new(Vec::new()), &scenario, &bare).unwrap_err();
    assert!(e.to_string().contains("record_scans"), "{e}");
}

fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk
            .iter()
            .map(|&c| if c == b'=' { 0 } else { value(c) })
            .fold(0u32, |acc, v| (acc << 6) | v);
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    out
}
