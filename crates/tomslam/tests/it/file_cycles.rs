//! Inside each folder module of the library the files use one another one way: no cycle of
//! references between a folder's `mod.rs` and its files, or among the files (a sub-folder
//! counts as one file). A reference is a `super::x` or `crate::folder::x` path in a file, or,
//! in `mod.rs`, code (not its `mod` and `use` lines) naming a file's module or an item that
//! `mod.rs` imports from a file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The text with `//` comments (and doc comments) removed.
fn strip_comments(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// `s` without a leading visibility (`pub`, `pub(crate)`, `pub(super)`, …).
fn without_visibility(s: &str) -> &str {
    let Some(rest) = s.strip_prefix("pub") else {
        return s;
    };
    let rest = match rest.strip_prefix('(') {
        Some(r) => r.split_once(')').map_or(rest, |(_, after)| after),
        None => rest,
    };
    rest.trim_start()
}

/// Whether `s` starts a `use` statement (any visibility).
fn is_use(s: &str) -> bool {
    without_visibility(s).starts_with("use ")
}

/// Whether `s` declares a module (any visibility).
fn is_mod(s: &str) -> bool {
    without_visibility(s).starts_with("mod ")
}

/// The `use` statements of `code` (joined over lines) and the rest of it (without `mod`
/// lines).
fn split_statements(code: &str) -> (Vec<String>, String) {
    let (mut uses, mut other) = (Vec::new(), String::new());
    let mut open: Option<String> = None;
    for line in code.lines() {
        let s = line.trim();
        if let Some(mut buf) = open.take() {
            buf.push(' ');
            buf.push_str(s);
            if s.ends_with(';') {
                uses.push(buf);
            } else {
                open = Some(buf);
            }
        } else if is_use(s) {
            if s.ends_with(';') {
                uses.push(s.to_owned());
            } else {
                open = Some(s.to_owned());
            }
        } else if !is_mod(s) {
            other.push_str(line);
            other.push('\n');
        }
    }
    (uses, other)
}

/// The paths a `use` statement imports, braces expanded (`a::{b, c::d as e}` gives `a::b` and
/// `a::c::d`).
fn expand_use(stmt: &str) -> Vec<String> {
    let body = stmt.split_once("use ").map_or(stmt, |(_, b)| b);
    let body = body.trim().trim_end_matches(';').trim();
    let mut out = Vec::new();
    expand(String::new(), body, &mut out);
    out
}

fn expand(prefix: String, s: &str, out: &mut Vec<String>) {
    let s = s.trim();
    let Some(open) = s.find('{') else {
        let path = s.split(" as ").next().unwrap_or(s).trim();
        if !path.is_empty() {
            out.push(format!("{prefix}{path}"));
        }
        return;
    };
    let base = &s[..open];
    let inner = s[open + 1..].strip_suffix('}').unwrap_or(&s[open + 1..]);
    let (mut depth, mut start) = (0, 0);
    let bytes: Vec<char> = inner.chars().collect();
    for (i, &c) in bytes.iter().enumerate() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                let part: String = bytes[start..i].iter().collect();
                expand(format!("{prefix}{base}"), &part, out);
                start = i + 1;
            }
            _ => {}
        }
    }
    let part: String = bytes[start..].iter().collect();
    expand(format!("{prefix}{base}"), &part, out);
}

/// Every path in `code` that starts with `prefix` (`super::` or `crate::folder::`), from the
/// prefix to the end of the path.
fn paths_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| is_ident(c) || c == ':') {
            continue;
        }
        let end = rest
            .find(|c: char| !(is_ident(c) || c == ':'))
            .unwrap_or(rest.len());
        out.push(format!("{prefix}{}", &rest[..end]));
    }
    out
}

/// Whether `word` occurs in `code` as a whole identifier.
fn has_word(code: &str, word: &str) -> bool {
    code.match_indices(word).any(|(i, _)| {
        let before = code[..i].chars().next_back();
        let after = code[i + word.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

/// Whether `code` has a path that starts with the module `name` (`name::`, not `x::name::`).
fn starts_a_path(code: &str, name: &str) -> bool {
    let pattern = format!("{name}::");
    code.match_indices(&pattern).any(|(i, _)| {
        !code[..i]
            .chars()
            .next_back()
            .is_some_and(|c| is_ident(c) || c == ':')
    })
}

/// A folder module: its path below `src` (`pipeline`, `dp::certified`), the text of its
/// `mod.rs`, and its files (a sub-folder as its `mod.rs`) by module name.
struct Folder {
    path: String,
    mod_rs: String,
    files: BTreeMap<String, String>,
}

/// The references between the files of `folder` (`mod` stands for its `mod.rs`).
fn edges(folder: &Folder) -> BTreeSet<(String, String)> {
    let names: BTreeSet<&str> = folder.files.keys().map(String::as_str).collect();
    let (mod_uses, mod_code) = split_statements(&strip_comments(&folder.mod_rs));
    // What `mod.rs` imports from its files, by the name it imports.
    let mut imported: BTreeMap<String, String> = BTreeMap::new();
    for path in mod_uses.iter().flat_map(|u| expand_use(u)) {
        let parts: Vec<&str> = path.trim_start_matches("self::").split("::").collect();
        if parts.len() >= 2 && names.contains(parts[0]) {
            let last = parts[parts.len() - 1];
            imported.insert(last.to_owned(), parts[0].to_owned());
        }
    }
    let mut out = BTreeSet::new();
    for name in &names {
        if starts_a_path(&mod_code, name) {
            out.insert(("mod".to_owned(), (*name).to_owned()));
        }
    }
    for (item, file) in &imported {
        if has_word(&mod_code, item) {
            out.insert(("mod".to_owned(), file.clone()));
        }
    }
    let absolute = format!("crate::{}::", folder.path);
    for (file, text) in &folder.files {
        let (uses, code) = split_statements(&strip_comments(text));
        let mut paths: Vec<String> = uses.iter().flat_map(|u| expand_use(u)).collect();
        paths.extend(paths_after(&code, "super::"));
        paths.extend(paths_after(&code, &absolute));
        for p in paths {
            let rest = if let Some(r) = p.strip_prefix(&absolute) {
                r
            } else if let Some(r) = p.strip_prefix("super::") {
                if r.starts_with("super::") {
                    continue;
                }
                r
            } else {
                continue;
            };
            let first = rest.split("::").next().unwrap_or("");
            let target = if names.contains(first) {
                first.to_owned()
            } else if let Some(f) = imported.get(first) {
                f.clone()
            } else if first.is_empty() {
                continue;
            } else {
                "mod".to_owned()
            };
            if &target != file {
                out.insert((file.clone(), target));
            }
        }
    }
    out
}

/// A cycle of `edges`, as `a → b → … → a`, if there is one.
fn find_cycle(edges: &BTreeSet<(String, String)>) -> Option<String> {
    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges {
        next.entry(a).or_default().push(b);
    }
    fn visit<'a>(
        u: &'a str,
        next: &BTreeMap<&'a str, Vec<&'a str>>,
        state: &mut BTreeMap<&'a str, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<String> {
        state.insert(u, 1);
        stack.push(u);
        for &v in next.get(u).map_or(&[][..], Vec::as_slice) {
            match state.get(v) {
                Some(1) => {
                    let from = stack.iter().position(|&s| s == v).unwrap_or(0);
                    let mut cycle: Vec<&str> = stack[from..].to_vec();
                    cycle.push(v);
                    return Some(cycle.join(" → "));
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(v, next, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(u, 2);
        None
    }
    let mut state = BTreeMap::new();
    let keys: Vec<&str> = next.keys().copied().collect();
    for u in keys {
        if !state.contains_key(u) {
            let mut stack = Vec::new();
            if let Some(c) = visit(u, &next, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// Every folder module under `dir` (`path` its module path, empty at `src`).
fn folders(dir: &Path, path: &str, out: &mut Vec<Folder>) {
    let mut files = BTreeMap::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let child = if path.is_empty() {
            name.clone()
        } else {
            format!("{path}::{name}")
        };
        if p.is_dir() {
            let m = p.join("mod.rs");
            if m.exists() {
                files.insert(name, std::fs::read_to_string(&m).unwrap());
                folders(&p, &child, out);
            }
        } else if p.extension().is_some_and(|e| e == "rs") && name != "mod" {
            files.insert(name, std::fs::read_to_string(&p).unwrap());
        }
    }
    let mod_rs = dir.join("mod.rs");
    if !path.is_empty() && mod_rs.exists() {
        out.push(Folder {
            path: path.to_owned(),
            mod_rs: std::fs::read_to_string(mod_rs).unwrap(),
            files,
        });
    }
}

#[test]
fn the_files_of_each_folder_use_one_another_one_way() {
    let mut all = Vec::new();
    folders(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "",
        &mut all,
    );
    assert!(all.len() > 20, "{} folders", all.len());
    let cycles: Vec<String> = all
        .iter()
        .filter_map(|f| find_cycle(&edges(f)).map(|c| format!("{}: {c}", f.path)))
        .collect();
    assert!(
        cycles.is_empty(),
        "files that use one another (break the cycle, e.g. by moving what both use into a \
         file of its own):\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_file_check_sees_a_cycle_and_passes_a_chain() {
    let folder = |mod_rs: &str, files: &[(&str, &str)]| Folder {
        path: "m".to_owned(),
        mod_rs: mod_rs.to_owned(),
        files: files
            .iter()
            .map(|(n, t)| ((*n).to_owned(), (*t).to_owned()))
            .collect(),
    };
    // a uses b through a re-export, b uses a's item by an absolute path: a cycle.
    let cycle = folder(
        "mod a;\nmod b;\npub use b::Thing;\n",
        &[
            ("a", "use super::Thing;\n"),
            ("b", "fn f() { crate::m::a::g() }\n"),
        ],
    );
    assert_eq!(find_cycle(&edges(&cycle)).as_deref(), Some("a → b → a"));
    // mod.rs calling a file that uses an item of mod.rs: a cycle through `mod`.
    let through_mod = folder(
        "mod a;\npub const N: u32 = 1;\npub fn run() { a::go() }\n",
        &[("a", "use super::{N, other::{X as Y}};\npub fn go() {}\n")],
    );
    assert_eq!(
        find_cycle(&edges(&through_mod)).as_deref(),
        Some("a → mod → a")
    );
    // A chain a → b → c with re-exports in mod.rs and a comment naming a: no cycle.
    let chain = folder(
        "mod a;\nmod b;\nmod c;\npub use a::A;\npub use c::C;\n",
        &[
            ("a", "use super::b::B;\n"),
            ("b", "use super::C; // super::A\n"),
            ("c", "pub struct C;\n"),
        ],
    );
    assert_eq!(find_cycle(&edges(&chain)), None);
}
