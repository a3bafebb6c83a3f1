//! NIST StRD DanWood and fit error cases.

use tomslam::model::fit::{FitError, FitRow, W0Rule, fit_model, fit_power_law, t_quantile_975};
use tomslam::model::paper_model;

const X: [f64; 6] = [1.309, 1.471, 1.490, 1.565, 1.611, 1.680];
const Y: [f64; 6] = [2.138, 3.421, 3.597, 4.340, 4.882, 5.660];

fn lre(x: f64, c: f64) -> f64 {
    -((x - c).abs() / c.abs()).log10()
}

#[test]
fn danwood_both_starts() {
    for start in [(1.0, 5.0), (0.7, 4.0)] {
        let f = fit_power_law("danwood", &X, &Y, Some(start)).unwrap();
        assert!(lre(f.alpha, 7.688_622_617_6e-1) >= 6.0, "{}", f.alpha);
        assert!(lre(f.beta, 3.860_405_587_1) >= 6.0, "{}", f.beta);
    }
    let f = fit_power_law("danwood", &X, &Y, None).unwrap();
    assert!(lre(f.beta, 3.860_405_587_1) >= 6.0);
}

#[test]
fn t_quantile_matches_statrs() {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    for nu in [1usize, 2, 3, 5, 10, 50] {
        let t = StudentsT::new(0.0, 1.0, nu as f64)
            .unwrap()
            .inverse_cdf(0.975);
        assert!((t_quantile_975(nu) - t).abs() < 2e-3, "{nu}");
    }
}

#[test]
fn synthetic_recovery_and_errors() {
    let rows: Vec<FitRow> = (1..40)
        .map(|k| {
            let p = 0.0005 * k as f64;
            FitRow {
                action: "fwd10".into(),
                p_k: p,
                p_next: p + 0.013 * p.powf(0.47),
            }
        })
        .collect();
    let (m, rep) = fit_model(&paper_model(), &rows, 0.0005, W0Rule::MaxAbs).unwrap();
    let f = rep.actions[2].fit.as_ref().unwrap();
    assert!((f.alpha - 0.013).abs() / 0.013 < 1e-10 && (f.beta - 0.47).abs() < 1e-10);
    assert!(m.actions[2].w0 < 1e-12);
    let few = &rows[..2];
    assert!(matches!(
        fit_model(&paper_model(), few, 0.0005, W0Rule::MaxAbs),
        Err(FitError::TooFewRows { .. })
    ));
    let constant: Vec<FitRow> = (0..5).map(|_| rows[3].clone()).collect();
    assert!(matches!(
        fit_model(&paper_model(), &constant, 0.0005, W0Rule::MaxAbs),
        Err(FitError::ConstantP { .. })
    ));
    let mut bad = rows.clone();
    bad[4].p_next = f64::NAN;
    let e = fit_model(&paper_model(), &bad, 0.0005, W0Rule::MaxAbs).unwrap_err();
    assert!(e.to_string().contains("row 5"), "{e}");
}
