//! Synthetic recovery of the power law with noise (confidence-interval coverage), must-error
//! cases and the log reader (model fitting).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tomslam::model::fit::{
    FitError, LogFormat, Weighting, fit_power_law, fit_power_law_weighted, read_fit_rows,
};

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

/// Noise whose standard deviation is proportional to `x` (as SLAM's one-step model errors
/// are, about): the relative weighting is weighted least squares with the right weights, so
/// its 95 % intervals keep their coverage over 200 seeds, and it estimates β with a smaller
/// spread across seeds than ordinary least squares does (Gauss–Markov). Its reported
/// residuals are the unweighted model errors.
#[test]
fn relative_weighting_on_noise_proportional_to_p() {
    let (alpha, beta) = (0.0205, 0.47);
    let x: Vec<f64> = (0..60)
        .map(|k| 0.0005 * 30f64.powf(k as f64 / 59.0))
        .collect();
    let noise = Normal::new(0.0, 0.08).unwrap();
    let (mut cover_a, mut cover_b) = (0, 0);
    let (mut sq_rel, mut sq_ols) = (0.0, 0.0);
    for seed in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let y: Vec<f64> = x
            .iter()
            .map(|x| alpha * x.powf(beta) + x * noise.sample(&mut rng))
            .collect();
        let rel = fit_power_law_weighted("syn", &x, &y, None, Weighting::Relative).unwrap();
        let ols = fit_power_law("syn", &x, &y, None).unwrap();
        cover_a += usize::from(rel.ci95[0][0] <= alpha && alpha <= rel.ci95[0][1]);
        cover_b += usize::from(rel.ci95[1][0] <= beta && beta <= rel.ci95[1][1]);
        sq_rel += (rel.beta - beta).powi(2);
        sq_ols += (ols.beta - beta).powi(2);
        if seed == 0 {
            let raw: Vec<f64> = x
                .iter()
                .zip(&y)
                .map(|(x, y)| rel.alpha * x.powf(rel.beta) - y)
                .collect();
            for (r, e) in rel.residuals.iter().zip(&raw) {
                assert!((r - e).abs() <= 1e-15, "{r} vs {e}");
            }
            let ssr: f64 = raw.iter().map(|r| r * r).sum();
            assert!((rel.ssr - ssr).abs() <= 1e-12 * ssr);
        }
    }
    assert!((181..=197).contains(&cover_a), "α covered {cover_a}/200");
    assert!((181..=197).contains(&cover_b), "β covered {cover_b}/200");
    assert!(
        sq_rel < 0.7 * sq_ols,
        "mean squared error of β: relative {:.2e}, uniform {:.2e}",
        sq_rel / 200.0,
        sq_ols / 200.0
    );
}

#[test]
fn both_weightings_recover_a_noiseless_power_law() {
    let x: Vec<f64> = (1..=12).map(|k| 0.001 * k as f64).collect();
    let y: Vec<f64> = x.iter().map(|x| -0.0175 * x.powf(0.6)).collect();
    for w in [Weighting::Uniform, Weighting::Relative] {
        let f = fit_power_law_weighted("syn", &x, &y, None, w).unwrap();
        assert!((f.alpha + 0.0175).abs() < 1e-9, "{w:?}: α = {}", f.alpha);
        assert!((f.beta - 0.6).abs() < 1e-7, "{w:?}: β = {}", f.beta);
    }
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
