//! The library's modules form layers that point one way: a module may use
//! only modules of lower layers. The order is the paper's pipeline; adding a module means
//! adding it here, in its layer.

use std::collections::BTreeMap;
use std::path::Path;

/// Layers from the bottom; modules in one layer may not use each other.
const LAYERS: &[&[&str]] = &[
    &["geometry", "input", "output", "progress"],
    &["action", "metric"],
    &["world"],
    &["model"],
    &["scenario"],
    &["sim", "ekf"],
    &["dp", "smoother"],
    &["control"],
    &["mission"],
    &["bank", "collect", "plan"],
    &["bag", "controllers"],
    &["pipeline"],
    &["study"],
    &["report"],
    &["sweep"],
    &["request"],
];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The top-level modules that code (not comments) in `text` refers to as `crate::name`.
fn uses(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
    }
    out
}

fn walk(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            walk(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

/// Every `crate::x` reference of every source file, by the file's top-level module.
fn references() -> BTreeMap<String, Vec<(String, String)>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut refs: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let module = first.trim_end_matches(".rs").to_owned();
        if module == "lib" {
            continue;
        }
        for used in uses(&std::fs::read_to_string(&f).unwrap()) {
            refs.entry(module.clone())
                .or_default()
                .push((used, rel.display().to_string()));
        }
    }
    refs
}

#[test]
fn modules_use_only_lower_layers() {
    let mut wrong = Vec::new();
    for (module, refs) in references() {
        let Some(mine) = rank(&module) else {
            wrong.push(format!(
                "module `{module}` is in no layer of tests/it/layers.rs"
            ));
            continue;
        };
        for (used, file) in refs {
            if used == module {
                continue;
            }
            match rank(&used) {
                Some(r) if r < mine => {}
                Some(_) => wrong.push(format!(
                    "{file}: `{module}` uses `crate::{used}`, which is not below it"
                )),
                None => wrong.push(format!("{file}: `crate::{used}` is in no layer")),
            }
        }
    }
    assert!(wrong.is_empty(), "layering broken:\n{}", wrong.join("\n"));
}

#[test]
fn the_check_sees_a_cycle() {
    // Power check: a use of a higher layer is found, comments are not.
    assert_eq!(
        uses("use crate::collect::CollectConfig; // crate::report"),
        ["collect"]
    );
    assert!(rank("scenario") < rank("collect"));
}
