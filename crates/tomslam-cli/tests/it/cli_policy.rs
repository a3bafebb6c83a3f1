//! The output policy, for every command that writes: no output replaces an input, a device, a
//! FIFO, a symbolic link (or what it points to), a folder or a file tomslam did not write, and
//! a refused command leaves nothing behind. Every command is tried against every hostile
//! target (the whole product, not a sample), and each is refused before any long work.

#![cfg(unix)]

use crate::common::tomslam;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

/// What a command writes at the path under test.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    File,
    Folder,
}

/// A command: its arguments before the output path, the option naming it, what it writes,
/// and the input file it reads (a path in the fixture folder).
struct Cmd {
    args: Vec<String>,
    option: &'static str,
    kind: Kind,
    input: PathBuf,
}

struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        let scenario = tomslam()
            .args(["scenario", "show", "corridor"])
            .output()
            .unwrap();
        assert!(scenario.status.success());
        std::fs::write(p.join("s.toml"), &scenario.stdout).unwrap();
        std::fs::write(p.join("data.csv"), "action,p_k,p_k1\nfwd15,0.001,0.0011\n").unwrap();
        std::fs::write(
            p.join("spec.toml"),
            "scenarios = [\"s.toml\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1]\n",
        )
        .unwrap();
        std::fs::create_dir(p.join("shard")).unwrap();
        std::fs::write(p.join("shard/shard.json"), "{}").unwrap();
        std::fs::write(p.join("victim.txt"), "the user's file").unwrap();
        std::fs::create_dir(p.join("victim-dir")).unwrap();
        std::fs::write(p.join("victim-dir/notes.txt"), "the user's notes").unwrap();
        std::fs::create_dir(p.join("foreign")).unwrap();
        std::fs::write(p.join("foreign/notes.txt"), "the user's notes").unwrap();
        std::os::unix::fs::symlink(p.join("victim.txt"), p.join("link-file")).unwrap();
        std::os::unix::fs::symlink(p.join("victim-dir"), p.join("link-dir")).unwrap();
        let fifo = std::process::Command::new("mkfifo")
            .arg(p.join("fifo"))
            .status()
            .unwrap();
        assert!(fifo.success());
        Self { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Every entry of the fixture folder with its content (or kind), recursively.
    fn state(&self) -> Vec<(PathBuf, String)> {
        fn walk(p: &Path, out: &mut Vec<(PathBuf, String)>) {
            let mut entries: Vec<_> = std::fs::read_dir(p)
                .unwrap()
                .map(|e| e.unwrap().path())
                .collect();
            entries.sort();
            for e in entries {
                let ft = std::fs::symlink_metadata(&e).unwrap().file_type();
                let what = if ft.is_symlink() {
                    format!("link to {}", std::fs::read_link(&e).unwrap().display())
                } else if ft.is_fifo() {
                    "fifo".to_owned()
                } else if ft.is_dir() {
                    walk(&e, out);
                    "dir".to_owned()
                } else {
                    std::fs::read_to_string(&e).unwrap()
                };
                out.push((e, what));
            }
        }
        let mut out = Vec::new();
        walk(self.dir.path(), &mut out);
        out
    }

    fn commands(&self) -> Vec<Cmd> {
        let s = |x: &str| x.to_owned();
        let scen = self.path("s.toml").display().to_string();
        let with_scenario = |args: &[&str], option, kind| Cmd {
            args: args
                .iter()
                .map(|a| s(a))
                .chain([s("--scenario"), scen.clone(), s(option)])
                .collect(),
            option,
            kind,
            input: self.path("s.toml"),
        };
        vec![
            with_scenario(
                &["simulate", "--controller", "script:fwd15*2"],
                "--out",
                Kind::Folder,
            ),
            {
                let mut c = with_scenario(
                    &["simulate", "--controller", "script:fwd15*2", "--out"],
                    "--mcap",
                    Kind::File,
                );
                // `--out` takes the fixture's fresh folder; `--mcap` is the path under test.
                let i = c.args.iter().position(|a| a == "--out").unwrap();
                c.args
                    .insert(i + 1, self.path("fresh").display().to_string());
                c
            },
            with_scenario(&["collect"], "--out", Kind::File),
            Cmd {
                args: vec![
                    s("fit"),
                    self.path("data.csv").display().to_string(),
                    s("--out"),
                ],
                option: "--out",
                kind: Kind::File,
                input: self.path("data.csv"),
            },
            Cmd {
                args: vec![s("solve"), s("--np"), s("50"), s("--out")],
                option: "--out",
                kind: Kind::Folder,
                input: self.path("victim.txt"),
            },
            with_scenario(&["plan"], "--out", Kind::Folder),
            with_scenario(&["variants", "--runs", "1"], "--out", Kind::Folder),
            with_scenario(&["robustness", "--runs", "1"], "--out", Kind::Folder),
            with_scenario(&["calibrate", "--max-evals", "1"], "--out", Kind::Folder),
            with_scenario(&["consistency", "--runs", "1"], "--out", Kind::Folder),
            with_scenario(&["reproduce", "--quick"], "--out", Kind::Folder),
            Cmd {
                args: vec![
                    s("sweep"),
                    self.path("spec.toml").display().to_string(),
                    s("--out"),
                ],
                option: "--out",
                kind: Kind::Folder,
                input: self.path("spec.toml"),
            },
            Cmd {
                args: vec![
                    s("sweep"),
                    s("merge"),
                    self.path("shard").display().to_string(),
                    s("--out"),
                ],
                option: "--out",
                kind: Kind::Folder,
                input: self.path("shard"),
            },
        ]
    }
}

/// The hostile targets for an output of `kind`: what a command must never write over.
fn targets(f: &Fixture, cmd: &Cmd) -> Vec<PathBuf> {
    let mut t = vec![
        PathBuf::from("/dev/null"),
        f.path("fifo"),
        cmd.input.clone(),
    ];
    match cmd.kind {
        Kind::File => t.extend([f.path("link-file"), f.path("victim-dir")]),
        Kind::Folder => t.extend([f.path("link-dir"), f.path("foreign"), f.path("victim.txt")]),
    }
    t
}

#[test]
fn no_command_writes_over_an_input_or_a_non_regular_file() {
    let f = Fixture::new();
    let before = f.state();
    let mut tried = 0;
    for cmd in f.commands() {
        for target in targets(&f, &cmd) {
            let t0 = std::time::Instant::now();
            let o = tomslam().args(&cmd.args).arg(&target).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            let what = format!("{:?} {}: {err}", cmd.args, target.display());
            assert!(!o.status.success(), "accepted: {what}");
            assert!(
                err.contains(&format!("{} {}", cmd.option, target.display())),
                "the error does not name the option and path: {what}"
            );
            assert!(
                t0.elapsed().as_secs_f64() < 20.0,
                "refused only after long work: {what}"
            );
            assert_eq!(f.state(), before, "changed the fixture: {what}");
            tried += 1;
        }
    }
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    // Three single-file outputs with five targets each, ten folders with six.
    assert_eq!(tried, 3 * 5 + 10 * 6);
}

/// An output folder may not be an input's folder either: it would be replaced.
#[test]
fn an_output_folder_holding_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal");
    std::fs::create_dir(&out).unwrap();
    let scenario = tomslam()
        .args(["scenario", "show", "corridor"])
        .output()
        .unwrap();
    std::fs::write(out.join("scenario.toml"), &scenario.stdout).unwrap();
    std::fs::write(out.join(".tomslam-manifest"), "scenario.toml\n").unwrap();
    let o = tomslam()
        .args(["simulate", "--controller", "script:fwd15*2", "--scenario"])
        .arg(out.join("scenario.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("contains the input"), "{err}");
    assert_eq!(
        std::fs::read(out.join("scenario.toml")).unwrap(),
        scenario.stdout
    );
}

/// `--mcap` pointing at a folder leaves no staging file behind.
#[test]
fn a_refused_single_file_leaves_no_staging_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("rec")).unwrap();
    let o = tomslam()
        .current_dir(dir.path())
        .args([
            "simulate",
            "--controller",
            "script:fwd15*2",
            "--mcap",
            "rec",
            "--out",
            "out",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["rec".to_owned()]);
    assert_eq!(
        std::fs::read_dir(dir.path().join("rec")).unwrap().count(),
        0
    );
}
