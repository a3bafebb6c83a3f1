//! Snapshot tests of report outputs: a change to what a user reads shows up as a diff to
//! review (`cargo insta review`), not silently.

use tomslam::control::Hysteresis;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::report::reproduction::{Block, to_html, to_markdown};
use tomslam::scenario::Scenario;

#[test]
fn heuristic_mission_summary() {
    let s = Scenario::corridor();
    let mut c = Hysteresis::paper(&s.actions).unwrap();
    let log = run_mission(
        &s,
        &mut c,
        &RunOptions {
            seed: 1,
            record_scans: false,
            ..RunOptions::default()
        },
    )
    .unwrap();
    insta::assert_json_snapshot!(log.summary);
}

fn sample_blocks() -> Vec<Block> {
    vec![
        Block::Heading(1, "Title".into()),
        Block::Para("A **bold** claim & a <tag>.".into()),
        Block::List(vec!["one".into(), "two".into()]),
        Block::Table(
            vec!["controller".into(), "time (s)".into()],
            vec![
                vec!["DP".into(), "1220".into()],
                vec!["heuristic".into(), "1409".into()],
            ],
        ),
        Block::Figure("map".into(), "The map.".into()),
    ]
}

#[test]
fn markdown_rendering() {
    insta::assert_snapshot!(to_markdown(&sample_blocks()));
}

#[test]
fn html_rendering_escapes_and_inlines() {
    let html = to_html(&sample_blocks(), "T", &|stem| {
        Some(format!("<svg id=\"{stem}\"></svg>"))
    });
    insta::assert_snapshot!(html);
}
