//! `tomslam simulate --mcap FILE`: the mission as an MCAP recording, beside the usual outputs.

use crate::common::tomslam;

#[test]
fn simulate_writes_an_mcap_recording() {
    let dir = tempfile::tempdir().unwrap();
    tomslam()
        .current_dir(dir.path())
        .args(["simulate", "--controller", "script:fwd15*2", "--seed", "3"])
        .args(["--out", "run", "--mcap", "run.mcap"])
        .assert()
        .success();
    let bytes = std::fs::read(dir.path().join("run.mcap")).unwrap();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n") && bytes.ends_with(b"\x89MCAP0\r\n"));
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    // 30 s of driving, a scan every 0.3 s from t = 0: 101 scans; 3 decision-step records.
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert_eq!(
        topics.len(),
        tomslam::report::mcap::TOPICS.len(),
        "{topics:?}"
    );
    let count = |topic: &str| {
        let id = summary
            .channels
            .values()
            .find(|c| c.topic == topic)
            .unwrap()
            .id;
        stats.channel_message_counts[&id]
    };
    assert_eq!(count("/estimate/pose"), 101);
    assert_eq!(count("/mission/state"), 3);
    assert!(dir.path().join("run/steps.csv").exists());
    // An unwritable path fails cleanly and leaves no partial file.
    let out = tomslam()
        .current_dir(dir.path())
        .args(["simulate", "--controller", "script:fwd15", "--out", "run2"])
        .args(["--mcap", "no/such/dir/x.mcap"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("--mcap") && !msg.contains("panicked"), "{msg}");
    assert!(!dir.path().join("run2").exists());
}
