//! Helpers shared by the CLI tests.

use assert_cmd::Command;

/// The `tomslam` binary built for this test run.
pub fn tomslam() -> Command {
    Command::cargo_bin("tomslam").unwrap()
}

/// Asserts that a finished command succeeded, showing its stderr if not.
pub fn assert_succeeded(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `text` (a command's output) as a snapshot compares it: the folder `dir` shown as `[out]`
/// and the number after each of `timings` (a wall time, which differs between runs) as `[t]`.
pub fn stable(text: &str, dir: &std::path::Path, timings: &[&str]) -> String {
    let mut s = text.replace(&dir.display().to_string(), "[out]");
    for marker in timings {
        let mut out = String::new();
        let mut rest = s.as_str();
        while let Some(i) = rest.find(marker) {
            let (head, tail) = rest.split_at(i + marker.len());
            out.push_str(head);
            let n = tail
                .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                .unwrap_or(tail.len());
            if n > 0 {
                out.push_str("[t]");
            }
            rest = &tail[n..];
        }
        out.push_str(rest);
        s = out;
    }
    s
}
