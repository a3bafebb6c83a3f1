//! Synthetic recovery of the power law with noise (confidence-interval coverage), must-error
//! cases and the log reader (TESTING.md, model fitting).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tomslam::model::fit::{FitError, LogFormat, fit_power_law, read_fit_rows};

/// 200 seeds, 40 rows, Gaussian noise: each 95 % interval covers the truth 181..197 times
/// (the central 99 % of Binomial(200, 0.95)).
#[test]
fn ci95_coverage_over_200_seeds() {
    let (alpha, beta) = (0.013, 0.47);
    let x: Vec<f64> = (0..40).map(|k| 0.0005 + 0.0145 * k as f64 / 39.0).collect();
    let noise = Normal::new(0.0, 2e-5).unwrap();
    let (mut cover_a, mut cover_b) = (0, 0);
    for seed in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let y: Vec<f64> = x
            .iter()
            .map(|x| alpha * x.powf(beta) + noise.sample(&mut rng))
            .collect();
        let f = fit_power_law("syn", &x, &y, None).unwrap();
        cover_a += usize::from(f.ci95[0][0] <= alpha && alpha <= f.ci95[0][1]);
        cover_b += usize::from(f.ci95[1][0] <= beta && beta <= f.ci95[1][1]);
    }
    assert!((181..=197).contains(&cover_a), "α covered {cover_a}/200");
    assert!((181..=197).contains(&cover_b), "β covered {cover_b}/200");
}

#[test]
fn must_error_cases() {
    let x = [0.001, 0.002, 0.004];
    let y = [1e-4, 2e-4, 3e-4];
    assert!(matches!(
        fit_power_law("a", &x[..2], &y[..2], None),
        Err(FitError::TooFewRows { rows: 2, .. })
    ));
    assert!(matches!(
        fit_power_law("a", &[0.003; 4], &[1e-4; 4], None),
        Err(FitError::ConstantP { .. })
    ));
    // A start at which the residuals are not finite: LM stops, and the status is reported.
    match fit_power_law("a", &x, &y, Some((f64::NAN, 1.0))) {
        Err(FitError::NoConvergence { action, status }) => {
            assert_eq!(action, "a");
            assert!(!status.is_empty());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn log_reader_formats_and_bad_rows() {
    let collect = "action,p_k,p_k1,d_k,heading,run,seed,step\n\
                   fwd5,0.001,0.0012,10,toward_goal,0,1,0\n\
                   fwd5,0.0012,0.0014,9.25,toward_goal,0,1,1\n";
    let (rows, f) = read_fit_rows(collect.as_bytes()).unwrap();
    assert_eq!(f, LogFormat::Transitions);
    assert_eq!(rows.len(), 2);
    assert_eq!((rows[1].p_k, rows[1].p_next), (0.0012, 0.0014));

    let steps = "step,time_s,action,d_m,p,heading,true_x_m\n\
                 0,0,fwd5,26,0,toward_goal,0\n\
                 1,15,rotate,25.25,0.0005,toward_goal,0.75\n\
                 2,51,,25.25,0.0005,toward_start,0.75\n\
                 0,0,fwd10,26,0,toward_goal,0\n\
                 1,15,,24.5,0.0005,toward_goal,1.5\n";
    let (rows, f) = read_fit_rows(steps.as_bytes()).unwrap();
    assert_eq!(f, LogFormat::Steps);
    let got: Vec<(&str, f64, f64)> = rows
        .iter()
        .map(|r| (r.action.as_str(), r.p_k, r.p_next))
        .collect();
    assert_eq!(
        got,
        [
            ("fwd5", 0.0, 0.0005),
            ("rotate", 0.0005, 0.0005),
            ("fwd10", 0.0, 0.0005)
        ]
    );

    for (text, needle) in [
        ("action,p_k,p_next\nfwd5,0.001,NaN\n", "data row 1"),
        (
            "action,p_k,p_next\nfwd5,0.001,0.002\nfwd5,inf,0.002\n",
            "data row 2",
        ),
        (
            "action,p_k,p_next\nfwd5,0.001,0.002\nfwd5,0.001\n",
            "data row 2",
        ),
        ("action,p_k,p_next\nfwd5,abc,0.002\n", "not a number"),
        ("a,b,c\n1,2,3\n", "header"),
    ] {
        let e = read_fit_rows(text.as_bytes()).unwrap_err();
        assert!(e.to_string().contains(needle), "{text:?}: {e}");
    }
}
