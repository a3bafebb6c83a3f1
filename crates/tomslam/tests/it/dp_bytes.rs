//! The certified solver's output byte for byte: `control_law.csv` as the csv writer writes it,
//! and the SHA-256 of the law on small grids, recorded with the solver before its speed-ups
//! (`tomslam solve … --out` on the same settings writes the same bytes): any change of a value,
//! an action or a tie-break between equal values changes them.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};
use tomslam::action::Heading;
use tomslam::dp::law::{LAW_COLUMNS, heading_str};
use tomslam::dp::{ControlLaw, Lookup, Problem, SolveOptions, solve_certified};
use tomslam::model::{Model, paper_model};

/// The paper preset with model-error bounds: `w0` on every move, `w1` on the forward ones, and
/// on `back15` a `w0` wide enough for successor ranges of over 64 p nodes at 1000 nodes.
const NOISY: &str = include_str!("dp_noisy_model.json");

fn csv_of(law: &ControlLaw) -> Vec<u8> {
    let mut b = Vec::new();
    law.write_csv(&mut b).unwrap();
    b
}

/// The table as a `csv::Writer` writes the fields formatted by `Display`.
fn reference_csv(law: &ControlLaw) -> Vec<u8> {
    let mut wr = csv::Writer::from_writer(Vec::new());
    wr.write_record(LAW_COLUMNS).unwrap();
    for h in Heading::ALL {
        for (i, p) in law.p_nodes(h).iter().enumerate() {
            for (j, d) in law.d_nodes().iter().enumerate() {
                let a = law
                    .node_action(h, i, j)
                    .map_or("", |a| law.action_names()[a].as_str());
                let v = law.node_value(h, i, j).to_string();
                wr.write_record([heading_str(h), &p.to_string(), &d.to_string(), a, &v])
                    .unwrap();
            }
        }
    }
    wr.into_inner().unwrap()
}

/// A law with names that need quoting and numbers of every shape; `distinct` random values
/// besides (more than the formatter's cache holds).
fn odd_law(rng: &mut ChaCha8Rng, n_p: usize, n_d: usize) -> ControlLaw {
    let names: Vec<String> = ["a,b", "say \"hi\"", "plain", "two\nlines", " sp ", "r\rx"]
        .map(String::from)
        .to_vec();
    let mut p = vec![0.0, 1e-7, 0.1 + 0.2, 0.015, 1.5e-300];
    p.extend((0..n_p).map(|k| 0.02 + k as f64 / 3.0));
    let mut d = vec![0.0, 0.125, 1e21, 26.0];
    d.extend((0..n_d).map(|k| 30.0 + k as f64 * 0.1));
    // A law's nodes increase.
    p.sort_by(f64::total_cmp);
    d.sort_by(f64::total_cmp);
    let n = (p.len() + 3) * d.len();
    let shapes = [
        0.0,
        384.0,
        1.5e300,
        2.5e-300,
        0.1 + 0.2,
        36.000_000_000_000_01,
        1e16,
        123_456.789,
    ];
    let table: Vec<u8> = (0..n)
        .map(|k| {
            if k % 7 == 0 {
                u8::MAX
            } else {
                rng.random_range(0..names.len() as u8)
            }
        })
        .collect();
    let values = table
        .iter()
        .map(|&a| match (a, rng.random_range(0..3)) {
            (u8::MAX, _) => f64::INFINITY,
            (_, 0) => rng.random::<f64>() * 1e4,
            _ => shapes[rng.random_range(0..shapes.len())],
        })
        .collect();
    ControlLaw::new(
        names,
        [p, vec![0.0, 0.5, 1.0]],
        d,
        Lookup::RoundUp,
        table,
        values,
    )
    .unwrap()
}

#[test]
fn control_law_csv_is_the_csv_writers_bytes() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (n_p, n_d) in [(0, 0), (3, 5), (60, 80)] {
        let law = odd_law(&mut rng, n_p, n_d);
        assert_eq!(csv_of(&law), reference_csv(&law), "{n_p} x {n_d}");
    }
    let pb = Problem::from_model(paper_model(), None, None, None).unwrap();
    let sol = solve_certified(
        &pb,
        &SolveOptions {
            n_p: 150,
            n_d: None,
        },
    )
    .unwrap();
    let law = sol.control_law(&pb);
    assert_eq!(csv_of(&law), reference_csv(&law));
}

/// `(model, δ, d0, n_p, n_d, SHA-256 of control_law.csv, bracket at the start)`.
type Case = (
    &'static str,
    Option<f64>,
    Option<f64>,
    usize,
    Option<usize>,
    &'static str,
    (f64, f64),
);

#[test]
fn certified_law_bytes_unchanged() {
    let cases: [Case; 4] = [
        (
            "paper",
            None,
            None,
            300,
            None,
            "a3db1989367fbbe225becdcd465c81db637a28337e967875a3dcafac6cb286cc",
            (327.0, 384.0),
        ),
        (
            "paper",
            Some(0.012),
            Some(40.0),
            400,
            Some(150),
            "d92a600ef0a20ff8c5f91a5325205e3a0a972aab1f59f450ee2c10be4e125732",
            (870.0, 1617.0),
        ),
        (
            "noisy",
            None,
            None,
            1000,
            None,
            "d40f746eb1c4cde6258983f1518bbc484165f49a716ae63058db4850770e0d31",
            (501.0, 588.0),
        ),
        (
            "noisy",
            None,
            Some(20.0),
            700,
            Some(123),
            "fe9154a1ba4669cac0d8f2532b19148cc14d8cb48299f42e5d9cb9c79fa8351c",
            (135.0, 150.0),
        ),
    ];
    for (model, delta, d0, n_p, n_d, sha, bracket) in cases {
        let m = if model == "paper" {
            paper_model()
        } else {
            Model::from_json(NOISY).unwrap()
        };
        let pb = Problem::from_model(m, delta, d0, None).unwrap();
        let sol = solve_certified(&pb, &SolveOptions { n_p, n_d }).unwrap();
        let s = pb.start();
        assert_eq!(sol.bracket(s.heading, s.p, s.d_m), bracket, "{model} {n_p}");
        assert_eq!(sol.upper_report.residual, 0.0);
        assert_eq!(sol.lower_report.residual, 0.0);
        let digest = Sha256::digest(csv_of(&sol.control_law(&pb)));
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(hex, sha, "{model} δ {delta:?} d0 {d0:?} {n_p} x {n_d:?}");
    }
}
