//! The robustness sweep: the perturbations change what they say and nothing else, the points
//! are what the configuration asks for, a point holds exactly when its closed-loop numbers say
//! so, and the same seed gives the same result and the same files.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_distr::{Distribution, LogNormal};
use tomslam::control::{Controller, Hysteresis};
use tomslam::mission::monte_carlo::monte_carlo;
use tomslam::pipeline::ReproduceConfig;
use tomslam::pipeline::evaluate::sweep_stage;
use tomslam::progress::Silent;
use tomslam::report::robustness::{to_markdown, write_robustness};
use tomslam::scenario::Scenario;
use tomslam::study::robustness::{
    Perturbation, PointStats, RobustnessConfig, RobustnessPoint, crossed_time_ratio,
    paired_time_ratio, robustness,
};

#[test]
fn beacon_spacing_respaces_the_same_stretch_of_corridor() {
    let base = Scenario::paper();
    let (first, last) = (base.world.beacons[0].x, base.world.beacons[20].x);
    for (factor, count) in [(0.9, 23), (1.1, 19), (1.0, 21)] {
        let s = Perturbation::BeaconSpacing(factor).apply(&base);
        assert_eq!(s.world.walls, base.world.walls);
        assert_eq!(s.robot, base.robot);
        let b = &s.world.beacons;
        assert_eq!(b.len(), count, "×{factor}");
        // The row still runs from the first beacon to the last: only its density changed.
        assert_eq!((b[0].x, b[count - 1].x), (first, last));
        let gap = (last - first) / (count - 1) as f64;
        assert!(((gap / 1.5) - factor).abs() < 0.015, "×{factor}: gap {gap}");
        for (k, w) in b.windows(2).enumerate() {
            assert!(((w[1].x - w[0].x) - gap).abs() < 1e-9);
            // Alternately left and right, as in the base.
            assert_eq!(w[0].y, base.world.beacons[k % 2].y);
            assert_eq!(w[1].y, -w[0].y);
        }
    }
    assert_eq!(Perturbation::BeaconSpacing(1.0).apply(&base), base);
}

#[test]
fn beacon_stretch_scales_every_distance_from_the_start() {
    let base = Scenario::paper();
    let s = Perturbation::BeaconStretch(0.9).apply(&base);
    assert_eq!(s.world.walls, base.world.walls);
    let origin = base.path.points()[0];
    for (a, b) in base.world.beacons.iter().zip(&s.world.beacons) {
        assert!(((b.x - origin.x) - 0.9 * (a.x - origin.x)).abs() < 1e-12);
        assert_eq!(a.y, b.y);
    }
    // At ×0.9 the row ends short of the destination (26 m): no beacon at or past it.
    assert!(s.world.beacons.iter().all(|b| b.x < 26.0 - 0.5));
}

#[test]
fn corridor_width_scales_every_offset_across_the_corridor() {
    let base = Scenario::corridor();
    let s = Perturbation::CorridorWidth(0.9).apply(&base);
    for (a, b) in base.world.walls.iter().zip(&s.world.walls) {
        assert_eq!((a.a.x, a.b.x), (b.a.x, b.b.x));
        assert!((b.a.y - 0.9 * a.a.y).abs() < 1e-12 && (b.b.y - 0.9 * a.b.y).abs() < 1e-12);
    }
    for (a, b) in base.world.beacons.iter().zip(&s.world.beacons) {
        assert!(a.x == b.x && (b.y - 0.9 * a.y).abs() < 1e-12);
    }
    assert_eq!(s.robot, base.robot);
}

#[test]
fn noise_scales_the_standard_deviations_and_nominal_changes_nothing() {
    let base = Scenario::paper();
    assert_eq!(Perturbation::Nominal.apply(&base), base);
    let s = Perturbation::OdometryNoise(1.2).apply(&base);
    assert!((s.robot.noise.v_per_speed - 1.2 * base.robot.noise.v_per_speed).abs() < 1e-15);
    assert!(
        (s.robot.noise.v_var_per_speed_m_per_s - 1.44 * base.robot.noise.v_var_per_speed_m_per_s)
            .abs()
            < 1e-15
    );
    assert_eq!(s.world, base.world);
}

#[test]
fn points_are_one_perturbation_at_a_time_with_fins_only_where_there_are_fins() {
    let config = RobustnessConfig::new(ReproduceConfig::quick(&Scenario::paper(), 1));
    let paper = config.points(&Scenario::paper());
    assert_eq!(paper.len(), 1 + 4 + 2 + 2);
    assert_eq!(paper[0], Perturbation::Nominal);
    assert!(!paper.iter().any(|p| matches!(p, Perturbation::FinDepth(_))));
    let corridor = config.points(&Scenario::corridor());
    assert_eq!(corridor.len(), 1 + 4 + 2 + 2 + 2);
    assert!(corridor.contains(&Perturbation::FinDepth(1.1)));
    // The stretch is asked for, and comes last.
    assert!(
        !paper
            .iter()
            .any(|p| matches!(p, Perturbation::BeaconStretch(_)))
    );
    let mut stretched = config.clone();
    stretched.stretch_factors = vec![0.9];
    let points = stretched.points(&Scenario::paper());
    assert_eq!(points.len(), 1 + 4 + 2 + 2 + 1);
    assert_eq!(points.last(), Some(&Perturbation::BeaconStretch(0.9)));
}

fn holds_by_its_numbers(p: &RobustnessPoint) -> bool {
    let all = |s: &PointStats| s.reached == s.runs && s.steps_over_delta == 0;
    match (&p.dp, &p.heuristic) {
        (Some(d), Some(h)) => all(d) && (h.reached == 0 || d.time_mean_s <= h.time_mean_s),
        (Some(d), None) => all(d),
        (None, _) => false,
    }
}

#[test]
fn a_small_sweep_is_deterministic_and_holds_by_its_numbers() {
    let base = Scenario::paper();
    let mut reproduce = ReproduceConfig::quick(&base, 3);
    reproduce.runs = 1;
    // A third of the collection runs: the test checks bookkeeping, not the fit.
    reproduce.collect.seeds_per_pair = 1;
    let config = RobustnessConfig {
        reproduce,
        noise_factors: vec![],
        geometry_factors: vec![],
        stretch_factors: vec![],
        floor_check: Some(1e-4),
        collections: 1,
        hysteresis_sweep: false,
        planner: false,
        standing_start: 0,
    };
    let a = robustness(&base, &config, &Silent).unwrap();
    let b = robustness(&base, &config, &Silent).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.points.len(), 1);
    let p = &a.points[0];
    assert_eq!(p.law_from_start, p.certified_s.is_some());
    assert_eq!(p.law_from_start, p.no_law.is_none());
    assert_eq!(p.law_from_start, p.dp.is_some());
    assert_eq!(p.holds, holds_by_its_numbers(p));
    assert!(p.law_with_low_floor.is_some());
    let h = p.heuristic.as_ref().unwrap();
    assert_eq!(h.runs, 1);
    assert_eq!(h.times_s.len(), 1);
    assert_eq!(h.times_s[0].is_some(), h.reached == 1);
    // One seed: no interval.
    assert!(p.time_ratio.is_none());
    // One collection: no per-collection results.
    assert!(p.collections.is_empty());
    let md = to_markdown(&a);
    assert!(md.contains("| nominal |"), "{md}");
    // The table says how the beacon-row points change the map, only when it has them.
    assert!(
        !md.contains("*Beacon spacing*") && !md.contains("*stretched*"),
        "{md}"
    );
    let mut rows = a.clone();
    for kind in [
        Perturbation::BeaconSpacing(0.9),
        Perturbation::BeaconStretch(0.9),
    ] {
        let mut q = rows.points[0].clone();
        q.perturbation = kind;
        q.label = kind.label();
        rows.points.push(q);
    }
    let md = to_markdown(&rows);
    assert!(
        md.contains("*Beacon spacing* changes the map's density"),
        "{md}"
    );
    assert!(md.contains("A *stretched* beacon row"), "{md}");
    assert!(md.contains("| beacon row stretched ×0.9 |"), "{md}");
    let dir = tempfile::tempdir().unwrap();
    let files = write_robustness(&a, dir.path()).unwrap();
    assert_eq!(files.len(), 4);
    let json = std::fs::read(dir.path().join("robustness.json")).unwrap();
    let again = tempfile::tempdir().unwrap();
    write_robustness(&b, again.path()).unwrap();
    assert_eq!(
        json,
        std::fs::read(again.path().join("robustness.json")).unwrap()
    );
}

#[test]
fn the_baselines_are_the_planner_and_the_fastest_setting_of_the_points_sweep_within_delta() {
    // `paper` cut to its first 10 m: the planner's searches are most of the test's time.
    let text = tomslam::scenario::PAPER_TOML.replace(
        "points = [[0.0, 0.0], [26.0, 0.0]]",
        "points = [[0.0, 0.0], [10.0, 0.0]]",
    );
    assert_ne!(text, tomslam::scenario::PAPER_TOML);
    let base = Scenario::from_toml_str(&text).unwrap();
    let mut reproduce = ReproduceConfig::quick(&base, 3);
    reproduce.runs = 2;
    reproduce.collect.seeds_per_pair = 1;
    let config = RobustnessConfig {
        reproduce: reproduce.clone(),
        noise_factors: vec![],
        geometry_factors: vec![],
        stretch_factors: vec![],
        floor_check: None,
        collections: 1,
        hysteresis_sweep: true,
        planner: true,
        standing_start: 2,
    };
    let r = robustness(&base, &config, &Silent).unwrap();
    let p = &r.points[0];
    assert_eq!(p.holds, holds_by_its_numbers(p));
    // On 10 m the fitted model has a law from the start, so the standing start runs too.
    assert!(p.law_from_start);
    let b = p.best_hysteresis.as_ref().unwrap();
    let sweep = sweep_stage(&base, &reproduce, &Silent).unwrap();
    // Four speeds × rotate back above δ and 0.8 δ × forward again at 0.3 δ and 0.6 δ.
    assert_eq!(b.settings, 16);
    assert_eq!(b.settings, sweep.len());
    let delta = base.task.delta;
    for e in &sweep {
        assert!(e.lower < e.upper, "{e:?}");
        assert!(e.upper == delta || e.upper == 0.012, "{e:?}");
    }
    let within: Vec<_> = sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .collect();
    assert_eq!(b.within_delta, within.len());
    match &b.best {
        Some(h) => {
            // Picked on the sweep's training seeds: the fastest setting within δ there.
            let fastest = within
                .iter()
                .map(|e| e.time_mean_s)
                .fold(f64::INFINITY, f64::min);
            assert!(within.iter().any(|e| e.speed_m_per_s == h.speed_m_per_s
                && e.upper == h.upper
                && e.lower == h.lower
                && e.time_mean_s == fastest));
            // Evaluated on the point's seeds, apart from the training ones.
            let setting =
                Hysteresis::new(&base.actions, h.speed_m_per_s, h.upper, h.lower).unwrap();
            let make = || -> Box<dyn Controller> { Box::new(setting.clone()) };
            let evaluated =
                monte_carlo(&base, make, reproduce.runs, reproduce.seed, &Silent).unwrap();
            assert_ne!(reproduce.sweep_training_seed(), reproduce.seed);
            assert_eq!(h.stats.runs, reproduce.runs);
            assert_eq!(h.stats.reached, evaluated.reached);
            if evaluated.reached > 0 {
                assert_eq!(h.stats.time_mean_s, evaluated.time_mean_s);
            }
            if p.dp.is_none() {
                assert!(h.dp_ratio.is_none());
            }
        }
        None => assert!(within.is_empty()),
    }
    let md = to_markdown(&r);
    assert!(md.contains("| settings within δ |"), "{md}");
    // The planner ran on the point's seeds; its per-run counts are those of its runs.
    let planner = p.planner.as_ref().unwrap();
    let ps = planner.stats.as_ref().unwrap();
    assert_eq!(ps.runs, 2);
    assert!(ps.rotations_at_start_per_run <= ps.rotations_per_run);
    assert!(md.contains("| DP / planner [95 %] |"), "{md}");
    if p.dp.is_none() {
        assert!(planner.dp_ratio.is_none());
    }
    // The same law after the standing start: two turns on the spot at the start of every
    // run, a verdict by its own numbers.
    match &p.dp_standing_start {
        Some(st) => {
            assert!(p.law_from_start);
            assert_eq!(st.rotations, 2);
            assert_eq!(st.stats.runs, 2);
            assert!(st.stats.rotations_at_start_per_run >= 2.0);
            let h = p.heuristic.as_ref().unwrap();
            assert_eq!(
                st.holds,
                st.stats.reached == st.stats.runs
                    && st.stats.steps_over_delta == 0
                    && (h.reached == 0 || st.stats.time_mean_s <= h.time_mean_s)
            );
            assert!(
                md.contains("The same DP laws after a standing start"),
                "{md}"
            );
        }
        None => assert!(!p.law_from_start),
    }
    // Without the option, no sweep and no table.
    let plain = RobustnessConfig {
        hysteresis_sweep: false,
        planner: false,
        standing_start: 0,
        ..config
    };
    let q = robustness(&base, &plain, &Silent).unwrap();
    assert!(q.points[0].best_hysteresis.is_none());
    assert!(q.points[0].planner.is_none());
    assert!(q.points[0].dp_standing_start.is_none());
    assert_eq!(q.points[0].dp, p.dp);
    assert!(!to_markdown(&q).contains("| settings within δ |"));
    assert!(!to_markdown(&q).contains("| DP / planner [95 %] |"));
}

#[test]
fn the_time_ratio_pairs_seeds_and_drops_those_either_missed() {
    let a = [Some(900.0), None, Some(1100.0), Some(1000.0)];
    let b = [Some(1000.0), Some(800.0), None, Some(1000.0)];
    let r = paired_time_ratio(&a, &b, 1).unwrap();
    assert_eq!(r.seeds, 2);
    assert!((r.ratio - 1900.0 / 2000.0).abs() < 1e-12);
    assert_eq!(r, paired_time_ratio(&a, &b, 1).unwrap());
    // Equal times on every seed: the ratio is 1 in every resample.
    let same = [Some(700.0), Some(1300.0), Some(950.0)];
    let r = paired_time_ratio(&same, &same, 7).unwrap();
    assert_eq!((r.ratio, r.ci95), (1.0, [1.0, 1.0]));
    // Fewer than two common seeds: nothing to resample.
    assert!(paired_time_ratio(&[Some(1.0), None], &[None, Some(1.0)], 1).is_none());
    assert!(paired_time_ratio(&[Some(1.0)], &[Some(2.0)], 1).is_none());
}

/// With several collections per point every collection gets its own seed, fit and law; the
/// point pools their runs in collection order and holds by the pooled numbers.
#[test]
fn several_collections_fit_apart_and_pool_their_runs() {
    let base = Scenario::paper();
    let mut reproduce = ReproduceConfig::quick(&base, 5);
    reproduce.runs = 2;
    reproduce.collect.seeds_per_pair = 1;
    let config = RobustnessConfig {
        reproduce,
        noise_factors: vec![],
        geometry_factors: vec![],
        stretch_factors: vec![],
        floor_check: None,
        collections: 2,
        hysteresis_sweep: false,
        planner: false,
        standing_start: 0,
    };
    let r = robustness(&base, &config, &Silent).unwrap();
    assert_eq!(r, robustness(&base, &config, &Silent).unwrap());
    let p = &r.points[0];
    assert_eq!(p.collections.len(), 2);
    assert_eq!(
        p.collections.iter().map(|c| c.seed).collect::<Vec<_>>(),
        [5, 6]
    );
    assert_eq!(
        p.law_from_start,
        p.collections.iter().all(|c| c.certified_s.is_some())
    );
    assert_eq!(p.holds, holds_by_its_numbers(p));
    if let Some(dp) = &p.dp {
        assert_eq!(dp.runs, 4);
        let pooled: Vec<Option<f64>> = p
            .collections
            .iter()
            .flat_map(|c| c.dp.as_ref().unwrap().times_s.clone())
            .collect();
        assert_eq!(dp.times_s, pooled);
        let over: usize = p
            .collections
            .iter()
            .map(|c| c.dp.as_ref().unwrap().steps_over_delta)
            .sum();
        assert_eq!(dp.steps_over_delta, over);
        // The bracket spans the collections' brackets.
        let [lo, hi] = p.certified_s.unwrap();
        for c in &p.collections {
            let [a, b] = c.certified_s.unwrap();
            assert!(lo <= a && b <= hi);
        }
    } else {
        assert!(p.no_law.as_ref().unwrap().starts_with("collection seed"));
    }
    // The two collections' data differ, so their laws' certified values do.
    assert_ne!(p.collections[0].certified_s, p.collections[1].certified_s);
    let md = to_markdown(&r);
    assert!(md.contains("crossed bootstrap"), "{md}");
    assert!(md.contains("- nominal: "), "{md}");
}

#[test]
fn the_crossed_ratio_with_one_law_is_the_paired_one_and_pools_every_pair() {
    let a = vec![Some(900.0), None, Some(1100.0), Some(1000.0)];
    let b = [Some(1000.0), Some(800.0), None, Some(1000.0)];
    assert_eq!(
        crossed_time_ratio(std::slice::from_ref(&a), &b, 3),
        paired_time_ratio(&a, &b, 3)
    );
    let c = vec![Some(1200.0), Some(700.0), Some(1.0), None];
    let r = crossed_time_ratio(&[a.clone(), c.clone()], &b, 3).unwrap();
    // Pairs: law a on seeds 0 and 3, law c on seeds 0 and 1.
    assert_eq!(r.seeds, 4);
    assert!((r.ratio - (900.0 + 1000.0 + 1200.0 + 700.0) / 3800.0).abs() < 1e-12);
    assert_eq!(Some(r), crossed_time_ratio(&[a, c], &b, 3));
    assert!(crossed_time_ratio(&[vec![None], vec![Some(1.0)]], &[Some(1.0)], 1).is_none());
}

/// When each law (each collection's fit) has its own effect on the time, the crossed interval
/// keeps about its coverage of the ratio over laws, while treating all the laws' runs as
/// independent seeds (the paired bootstrap on the pooled pairs) gives intervals far too
/// narrow.
#[test]
fn the_crossed_interval_covers_the_ratio_when_laws_differ_and_the_pooled_one_does_not() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mean_one = |sigma: f64| LogNormal::new(-sigma * sigma / 2.0, sigma).unwrap();
    let (law_effect, seed_effect) = (mean_one(0.15), mean_one(0.3));
    let base = LogNormal::new(1200f64.ln(), 0.3).unwrap();
    let (k, n, ratio) = (8, 20, 0.9);
    let (mut crossed, mut pooled) = (0, 0);
    for trial in 0..200 {
        let b: Vec<Option<f64>> = (0..n).map(|_| Some(base.sample(&mut rng))).collect();
        let rows: Vec<Vec<Option<f64>>> = (0..k)
            .map(|_| {
                let u = law_effect.sample(&mut rng);
                b.iter()
                    .map(|t| t.map(|t| ratio * u * t * seed_effect.sample(&mut rng)))
                    .collect()
            })
            .collect();
        let c = crossed_time_ratio(&rows, &b, trial).unwrap();
        crossed += usize::from((c.ci95[0]..=c.ci95[1]).contains(&ratio));
        let flat: Vec<Option<f64>> = rows.concat();
        let again: Vec<Option<f64>> = (0..k).flat_map(|_| b.clone()).collect();
        let p = paired_time_ratio(&flat, &again, trial).unwrap();
        pooled += usize::from((p.ci95[0]..=p.ci95[1]).contains(&ratio));
    }
    // Measured: 189 and 136 of 200.
    assert!(
        (175..=198).contains(&crossed),
        "crossed interval covered {crossed} of 200"
    );
    assert!(pooled <= 160, "pooled interval covered {pooled} of 200");
}

/// The interval covers the true ratio about 95 % of the time when each seed's two times are
/// log-normal around a known ratio, and excludes 1 when the ratio is far from it (power).
#[test]
fn the_time_ratio_interval_covers_the_true_ratio_and_sees_a_real_difference() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    // A factor of mean 1 per seed: exp(N(−σ²/2, σ²)).
    let sigma: f64 = 0.3;
    let spread = LogNormal::new(-sigma * sigma / 2.0, sigma).unwrap();
    let base = LogNormal::new(1200f64.ln(), 0.3).unwrap();
    let trial = |rng: &mut rand_chacha::ChaCha8Rng, ratio: f64, n: usize, seed: u64| {
        let b: Vec<Option<f64>> = (0..n).map(|_| Some(base.sample(rng))).collect();
        let a: Vec<Option<f64>> = b
            .iter()
            .map(|t| t.map(|t| ratio * t * spread.sample(rng)))
            .collect();
        paired_time_ratio(&a, &b, seed).unwrap()
    };
    // The true ratio of means: E[a]/E[b] = ratio (the factor is independent of b).
    let covered = (0..200)
        .filter(|&k| {
            let r = trial(&mut rng, 0.8, 40, k);
            (r.ci95[0]..=r.ci95[1]).contains(&0.8)
        })
        .count();
    assert!((175..=198).contains(&covered), "covered {covered} of 200");
    // A 40 % difference over 20 seeds is seen nearly always; none, nearly never.
    let seen = |rng: &mut rand_chacha::ChaCha8Rng, ratio: f64| {
        (0..100)
            .filter(|&k| {
                let r = trial(rng, ratio, 20, k);
                !(r.ci95[0]..=r.ci95[1]).contains(&1.0)
            })
            .count()
    };
    let (s14, s10) = (seen(&mut rng, 1.4), seen(&mut rng, 1.0));
    assert!(s14 >= 95);
    assert!(s10 <= 12);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    /// The ratio of sums is a weighted mean of the per-seed ratios, in the full sample and in
    /// every resample: the estimate and both ends of the interval lie between the smallest
    /// and the largest per-seed ratio, in order.
    #[test]
    fn the_time_ratio_lies_between_the_per_seed_ratios(
        times in proptest::collection::vec((1.0f64..5000.0, 1.0f64..5000.0), 2..30),
        seed in any::<u64>(),
    ) {
        let a: Vec<Option<f64>> = times.iter().map(|t| Some(t.0)).collect();
        let b: Vec<Option<f64>> = times.iter().map(|t| Some(t.1)).collect();
        let r = paired_time_ratio(&a, &b, seed).unwrap();
        let per_seed: Vec<f64> = times.iter().map(|t| t.0 / t.1).collect();
        let lo = per_seed.iter().copied().fold(f64::INFINITY, f64::min) * (1.0 - 1e-12);
        let hi = per_seed.iter().copied().fold(0.0, f64::max) * (1.0 + 1e-12);
        prop_assert!(lo <= r.ci95[0] && r.ci95[0] <= r.ci95[1] && r.ci95[1] <= hi);
        prop_assert!(lo <= r.ratio && r.ratio <= hi);
        prop_assert_eq!(r.seeds, times.len());
    }
}
