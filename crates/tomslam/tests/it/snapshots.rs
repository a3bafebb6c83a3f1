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

#[test]
fn report_inlines_a_large_svg_figure_as_png() {
    use tomslam::report::reproduction::{INLINE_SVG_MAX_BYTES, figure_html};
    let dir = tempfile::tempdir().unwrap();
    let large = INLINE_SVG_MAX_BYTES as usize + 1;
    std::fs::write(
        dir.path().join("value.svg"),
        format!("<svg>{}</svg>", " ".repeat(large)),
    )
    .unwrap();
    // Two bytes: base64 with one padding character.
    std::fs::write(dir.path().join("value.png"), b"Ma").unwrap();
    std::fs::write(dir.path().join("map.svg"), "<svg id=\"map\"></svg>").unwrap();
    std::fs::write(dir.path().join("map.png"), b"Man").unwrap();
    let value = figure_html(dir.path(), "value").unwrap();
    assert_eq!(
        value,
        "<img alt=\"value\" src=\"data:image/png;base64,TWE=\">"
    );
    assert_eq!(
        figure_html(dir.path(), "map").unwrap(),
        "<svg id=\"map\"></svg>"
    );
    assert_eq!(figure_html(dir.path(), "absent"), None);
    // A large SVG whose PNG is larger still stays SVG.
    std::fs::write(
        dir.path().join("fit.svg"),
        format!("<svg>{}</svg>", " ".repeat(large)),
    )
    .unwrap();
    std::fs::write(dir.path().join("fit.png"), vec![0u8; 2 * large]).unwrap();
    assert!(figure_html(dir.path(), "fit").unwrap().starts_with("<svg>"));
    std::fs::write(dir.path().join("one.png"), b"M").unwrap();
    assert!(
        figure_html(dir.path(), "one")
            .unwrap()
            .ends_with("base64,TQ==\">")
    );
}
