//! The documentation holds: every command example of the README and the guide runs (or says
//! why not), every relative link and anchor resolves, and the repository refers to no test
//! file that is not there.
//!
//! A ```` ```console ```` block is run: each line `$ COMMAND` runs in `sh` in a scratch folder
//! of its page (where `crates/` is the repository's), with the `tomslam` built for this test
//! first on `PATH`; `$ ! COMMAND` must fail. The lines under a command must each appear in what
//! it prints. A shell block of any other kind must follow a line `<!-- not run: REASON -->`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn markdown_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            markdown_under(&p, out);
        } else if p.extension().is_some_and(|e| e == "md") {
            out.push(p);
        }
    }
}

/// The README and the guide's pages: the pages whose commands must run.
fn guide_pages() -> Vec<PathBuf> {
    let root = repo();
    let mut pages = vec![root.join("README.md")];
    markdown_under(&root.join("docs/src"), &mut pages);
    pages
}

/// Every Markdown file a user reads.
fn all_pages() -> Vec<PathBuf> {
    let root = repo();
    let mut pages = guide_pages();
    for f in ["ARCHITECTURE.md", "CONTRIBUTING.md", "CHANGELOG.md"] {
        pages.push(root.join(f));
    }
    pages
}

/// A fenced code block.
struct Block {
    lang: String,
    /// 1-based line of the opening fence.
    line: usize,
    body: Vec<String>,
    /// The reason given by a `<!-- not run: REASON -->` line just before the fence.
    not_run: Option<String>,
}

/// The fenced blocks of a page, and its text outside them.
fn blocks(text: &str) -> (Vec<Block>, Vec<(usize, String)>) {
    let mut out = Vec::new();
    let mut prose = Vec::new();
    let mut open: Option<(String, Block)> = None;
    let mut last_prose = String::new();
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some((fence, block)) = &mut open {
            if trimmed.starts_with(fence.as_str()) && trimmed.trim_matches('`').is_empty() {
                out.push(open.take().unwrap().1);
            } else {
                block.body.push(line.to_owned());
            }
            continue;
        }
        if trimmed.starts_with("```") {
            let fence: String = trimmed.chars().take_while(|c| *c == '`').collect();
            let lang = trimmed[fence.len()..].trim().to_owned();
            let not_run = last_prose
                .trim()
                .strip_prefix("<!-- not run:")
                .and_then(|r| r.strip_suffix("-->"))
                .map(|r| r.trim().to_owned());
            open = Some((
                fence,
                Block {
                    lang,
                    line: i + 1,
                    body: Vec::new(),
                    not_run,
                },
            ));
            continue;
        }
        if !line.trim().is_empty() {
            last_prose = line.to_owned();
        }
        prose.push((i + 1, line.to_owned()));
    }
    assert!(open.is_none(), "an unclosed code fence");
    (out, prose)
}

fn rel(p: &Path) -> String {
    p.strip_prefix(repo()).unwrap_or(p).display().to_string()
}

/// A console block's commands: (command, must succeed, expected output lines).
fn commands(block: &Block) -> Vec<(String, bool, Vec<String>)> {
    let mut out: Vec<(String, bool, Vec<String>)> = Vec::new();
    for line in &block.body {
        if let Some(cmd) = line.strip_prefix("$ ") {
            let (cmd, ok) = match cmd.strip_prefix("! ") {
                Some(c) => (c, false),
                None => (cmd, true),
            };
            out.push((cmd.to_owned(), ok, Vec::new()));
        } else if !line.trim().is_empty() {
            let last = out
                .last_mut()
                .unwrap_or_else(|| panic!("output before any command: {line}"));
            last.2.push(line.trim().to_owned());
        }
    }
    out
}

#[test]
fn every_command_example_runs_or_says_why_not() {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_tomslam"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut jobs = Vec::new();
    let mut ran = 0;
    for page in guide_pages() {
        let (blocks, _) = blocks(&std::fs::read_to_string(&page).unwrap());
        let mut page_commands = Vec::new();
        for b in &blocks {
            let shell = matches!(b.lang.as_str(), "sh" | "bash" | "shell" | "zsh" | "console");
            if let Some(reason) = &b.not_run {
                assert!(
                    !reason.is_empty(),
                    "{}:{}: say why the block is not run",
                    rel(&page),
                    b.line
                );
                continue;
            }
            if b.lang == "console" {
                let cmds = commands(b);
                assert!(!cmds.is_empty(), "{}:{}: no command", rel(&page), b.line);
                page_commands.extend(cmds.into_iter().map(|c| (b.line, c)));
            } else {
                assert!(
                    !shell,
                    "{}:{}: a ```{} block is neither a ```console block (run by this test) nor \
                     marked `<!-- not run: REASON -->`",
                    rel(&page),
                    b.line,
                    b.lang
                );
            }
        }
        if !page_commands.is_empty() {
            ran += page_commands.len();
            jobs.push((page, page_commands));
        }
    }
    assert!(ran >= 10, "only {ran} commands found");
    let root = repo();
    // Two pages at a time (the machine this runs on may have two cores).
    for chunk in jobs.chunks(2) {
        std::thread::scope(|scope| {
            for (page, cmds) in chunk {
                let (path, root) = (&path, &root);
                scope.spawn(move || {
                    let dir = tempfile::tempdir().unwrap();
                    std::os::unix::fs::symlink(root.join("crates"), dir.path().join("crates"))
                        .unwrap();
                    for (line, (cmd, ok, expected)) in cmds {
                        let out = Command::new("sh")
                            .args(["-c", cmd])
                            .current_dir(dir.path())
                            .env("PATH", path)
                            .env("RAYON_NUM_THREADS", "1")
                            .output()
                            .unwrap();
                        let text = format!(
                            "{}{}",
                            String::from_utf8_lossy(&out.stdout),
                            String::from_utf8_lossy(&out.stderr)
                        );
                        let at = format!("{}:{line}: `{cmd}`", rel(page));
                        assert_eq!(
                            out.status.success(),
                            *ok,
                            "{at} {} ({}):\n{text}",
                            if *ok { "failed" } else { "succeeded" },
                            out.status
                        );
                        assert!(!text.contains("panicked"), "{at} panicked:\n{text}");
                        for e in expected {
                            assert!(
                                text.contains(e.as_str()),
                                "{at} did not print `{e}`:\n{text}"
                            );
                        }
                    }
                });
            }
        });
    }
}

/// The anchor a heading gets, as mdBook and GitHub make it.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(page: &Path) -> Vec<String> {
    let (_, prose) = blocks(&std::fs::read_to_string(page).unwrap());
    prose
        .iter()
        .filter_map(|(_, l)| l.trim_start().strip_prefix('#'))
        .map(|h| slug(h.trim_start_matches('#')))
        .collect()
}

/// The targets of the Markdown links `[text](target)` and images of a line, outside inline
/// code.
fn link_targets(line: &str) -> Vec<String> {
    let mut text = String::new();
    for (i, part) in line.split('`').enumerate() {
        if i % 2 == 0 {
            text.push_str(part);
        }
    }
    let mut out = Vec::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            out.push(
                rest[..end]
                    .split_whitespace()
                    .next()
                    .unwrap_or("")
                    .to_owned(),
            );
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_and_anchor_resolves() {
    let root = repo();
    let book = root.join("docs/src");
    let mut checked = 0;
    let mut broken = Vec::new();
    for page in all_pages() {
        let (_, prose) = blocks(&std::fs::read_to_string(&page).unwrap());
        for (line, text) in &prose {
            for target in link_targets(text) {
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (file, anchor) = target.split_once('#').unwrap_or((&target, ""));
                let dest = if file.is_empty() {
                    page.clone()
                } else {
                    page.parent().unwrap().join(file)
                };
                let at = format!("{}:{line}: ({target})", rel(&page));
                let Ok(dest) = dest.canonicalize() else {
                    broken.push(format!("{at}: no such file"));
                    continue;
                };
                if !dest.starts_with(&root) {
                    broken.push(format!("{at}: outside the repository"));
                } else if page.starts_with(&book) && !dest.starts_with(&book) {
                    broken.push(format!(
                        "{at}: leaves docs/src, so the built guide lacks it"
                    ));
                } else if !anchor.is_empty() && !anchors(&dest).iter().any(|a| a == anchor) {
                    broken.push(format!("{at}: no heading with that anchor"));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(checked >= 30, "only {checked} links found");
}

/// Every page of `docs/src` is in the guide's `SUMMARY.md` (mdBook leaves others out).
#[test]
fn every_guide_page_is_in_the_summary() {
    let book = repo().join("docs/src");
    let summary = std::fs::read_to_string(book.join("SUMMARY.md")).unwrap();
    let mut pages = Vec::new();
    markdown_under(&book, &mut pages);
    for p in pages {
        let name = p.strip_prefix(&book).unwrap().display().to_string();
        if name != "SUMMARY.md" {
            assert!(
                summary.contains(&format!("]({name})")),
                "{name} is not in SUMMARY.md"
            );
        }
    }
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            if !matches!(name.as_str(), "target" | "book" | "snapshots") && !name.starts_with('.') {
                sources(&p, out);
            }
        } else if ["rs", "md", "toml", "py", "pyi"]
            .iter()
            .any(|x| name.ends_with(&format!(".{x}")))
        {
            out.push(p);
        }
    }
}

/// The names a text gives to files outside the repository: a Markdown file with a capitalised
/// name that the repository does not have, a `docs/…` Markdown path that is not there,
/// and a relative path (in Markdown, or in a `//` comment) that climbs above the root.
fn outside_names(root: &Path, file: &Path, text: &str, have: &[String]) -> Vec<String> {
    let mut bad = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find(".md") {
        let before = &rest[..i];
        let name_start = before
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
            .map_or(0, |k| k + 1);
        let stem = &before[name_start..];
        let path_start = before
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '/' | '.')))
            .map_or(0, |k| k + 1);
        let path = &before[path_start..];
        let capital = !stem.is_empty() && stem.chars().all(|c| c.is_ascii_uppercase() || c == '_');
        if capital && !have.iter().any(|h| *h == format!("{stem}.md")) {
            bad.push(format!("names {stem}.md"));
        }
        if path.starts_with("docs/") && !root.join(format!("{path}.md")).is_file() {
            bad.push(format!("names {path}.md"));
        }
        rest = &rest[i + 3..];
    }
    let markdown = file.extension().is_some_and(|e| e == "md");
    let depth = file
        .parent()
        .and_then(|d| d.strip_prefix(root).ok())
        .map_or(0, |d| d.components().count());
    for line in text.lines() {
        let scanned = if markdown {
            line
        } else {
            match line.find("//") {
                Some(k) => &line[k..],
                None => continue,
            }
        };
        let mut rest = scanned;
        while let Some(i) = rest.find("../") {
            let mut ups = 0;
            let mut tail = &rest[i..];
            while let Some(t) = tail.strip_prefix("../") {
                ups += 1;
                tail = t;
            }
            if ups > depth {
                bad.push(format!("climbs out of the repository: {}", &rest[i..]));
            }
            rest = tail;
        }
    }
    bad
}

/// The repository stands alone: it names no file outside it, and every test file it names
/// under `tests/it/` is there.
#[test]
fn the_repository_names_only_files_it_has() {
    let root = repo();
    let mut files = Vec::new();
    sources(&root, &mut files);
    let have: Vec<String> = files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap_or_default();
        for what in outside_names(&root, &f, &text, &have) {
            bad.push(format!("{}: {what}", rel(&f)));
        }
        let mut rest = text.as_str();
        while let Some(i) = rest.find("tests/") {
            rest = &rest[i + "tests/".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '/' | '.'))
                .collect();
            let Some(stem) = name.strip_suffix(".rs") else {
                continue;
            };
            let exists = match stem.strip_prefix("it/") {
                Some(file) => ["tomslam", "tomslam-cli"].iter().any(|c| {
                    root.join(format!("crates/{c}/tests/it/{file}.rs"))
                        .is_file()
                }),
                None => false,
            };
            if !exists {
                bad.push(format!("{}: names tests/{name}", rel(&f)));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
