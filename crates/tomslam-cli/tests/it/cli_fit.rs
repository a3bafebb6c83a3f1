//! CLI: `tomslam fit` reads a `tomslam collect` CSV, writes the model, report and figure; bad
//! rows fail with the row named and no panic.

use crate::common::tomslam;
use std::fmt::Write as _;

#[test]
fn fits_a_collect_csv_and_writes_figure() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("action,p_k,p_k1,d_k,heading,run,seed,step\n");
    for k in 0..30 {
        let p = 0.0006 + 0.014 * k as f64 / 29.0;
        let wobble = if k % 2 == 0 { 1e-6 } else { -1e-6 };
        let q = p + 0.013 * p.powf(0.47) + wobble;
        writeln!(csv, "fwd10,{p},{q},10,toward_goal,0,1,{k}").unwrap();
    }
    let data = dir.path().join("transitions.csv");
    std::fs::write(&data, csv).unwrap();
    let out = dir.path().join("fitted.json");
    // A file of the user's named as the figure's temporary file once was is not touched.
    let mine = dir.path().join("fitted.fit.tmp.png");
    std::fs::write(&mine, "mine").unwrap();
    let o = tomslam()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "fitted.json",
        "fitted.fit.json",
        "fitted.fit.png",
        "fitted.fit.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let model = tomslam::model::Model::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let i = model.action_index("fwd10").unwrap();
    match model.actions[i].p_map {
        tomslam::model::PMap::PowerLaw { alpha, beta, .. } => {
            assert!((alpha - 0.013).abs() < 1e-3 && (beta - 0.47).abs() < 2e-2);
        }
        ref m => panic!("{m:?}"),
    }
    // The relative weighting and the continuous floor: the same curve, and the model says
    // which floor rule it has.
    let rel = dir.path().join("relative.json");
    let o = tomslam()
        .args(["fit", data.to_str().unwrap(), "--weighting", "relative"])
        .args(["--continuous-floor", "--out", rel.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&rel).unwrap();
    assert!(text.contains("\"floor\": \"continuous\""), "{text}");
    let model = tomslam::model::Model::from_json(&text).unwrap();
    match model.actions[i].p_map {
        tomslam::model::PMap::PowerLaw { alpha, beta, .. } => {
            assert!((alpha - 0.013).abs() < 1e-3 && (beta - 0.47).abs() < 2e-2);
        }
        ref m => panic!("{m:?}"),
    }
    for f in ["relative.fit.json", "relative.fit.png", "relative.fit.svg"] {
        std::fs::remove_file(dir.path().join(f)).unwrap();
    }
    std::fs::remove_file(&rel).unwrap();
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "mine");
    std::fs::remove_file(&mine).unwrap();
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| !n.contains("tmp") && !n.contains("partial")),
        "{names:?}"
    );
}

#[test]
fn bad_rows_name_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("bad.csv");
    std::fs::write(
        &data,
        "action,p_k,p_k1,d_k,heading,run,seed,step\nfwd10,0.001,0.002,1,toward_goal,0,1,0\nfwd10,nan,0.002,1,toward_goal,0,1,1\n",
    )
    .unwrap();
    let out = dir.path().join("m.json");
    let o = tomslam()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("data row 2") && !err.contains("panicked at"),
        "{err}"
    );
    assert!(!out.exists());
}
