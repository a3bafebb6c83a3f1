//! Measures the planner: the open-loop plan from the start, then closed-loop missions over
//! seeds against fixed-speed hysteresis controllers. Release build:
//! `cargo run --release -p tomslam --example plan_closed_loop -- [SEEDS] [BUDGET]`.

use std::sync::Arc;
use std::time::Instant;
use tomslam::control::{Controller, Hysteresis};
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanOptions, PlanState, Planner, PriorMap, plan};
use tomslam::scenario::Scenario;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let budget: usize = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(PlanOptions::default().max_expansions);
    let s = Arc::new(Scenario::corridor());
    let start = PlanState::start(&s).expect("start state");
    for margin in [0.0, 0.0005] {
        let opts = PlanOptions {
            prior_map: PriorMap::Scenario,
            margin,
            max_expansions: budget,
            ..PlanOptions::default()
        };
        let t0 = Instant::now();
        let r = plan(&s, &start, &opts, None).expect("plan");
        let plan_s = t0.elapsed().as_secs_f64();
        let p = r.outcome.plan().map(|p| p.duration_s);
        println!(
            "open loop margin {margin}: {} {:?} s, lower bound {} s, {:.3} s wall, {:?}",
            r.outcome.kind(),
            p,
            r.lower_bound_s,
            plan_s,
            r.counters
        );
    }
    type Make = Box<dyn Fn() -> Box<dyn Controller>>;
    let mut makes: Vec<(String, Make)> = Vec::new();
    for margin in [0.0, 0.0005] {
        let s2 = s.clone();
        makes.push((
            format!("planner:{margin}"),
            Box::new(move || {
                Box::new(
                    Planner::new(
                        s2.clone(),
                        PlanOptions {
                            prior_map: PriorMap::Scenario,
                            margin,
                            max_expansions: budget,
                            ..PlanOptions::default()
                        },
                    )
                    .expect("planner"),
                )
            }),
        ));
    }
    for v in [0.075, 0.1] {
        let s2 = s.clone();
        makes.push((
            format!("hysteresis {v}"),
            Box::new(move || Box::new(Hysteresis::new(&s2.actions, v, 0.015, 0.009).expect("h"))),
        ));
    }
    for (name, make) in &makes {
        let (mut reached, mut over, mut time, mut wall, mut decisions) = (0, 0, 0.0, 0.0, 0);
        let mut worst_p: f64 = 0.0;
        for seed in 1..=seeds {
            let mut c = make();
            let t0 = Instant::now();
            let log = run_mission(
                &s,
                c.as_mut(),
                &RunOptions {
                    seed,
                    record_scans: false,
                    ..RunOptions::default()
                },
            )
            .expect("mission");
            wall += t0.elapsed().as_secs_f64();
            decisions += log.summary.steps;
            reached += usize::from(log.summary.reached);
            over += log.summary.steps_over_delta;
            time += log.summary.time_s;
            worst_p = worst_p.max(log.summary.max_p);
        }
        println!(
            "{name}: {reached}/{seeds} reached, mean time {:.1} s, {over} steps over δ, max p {:.5}, {:.3} s wall per decision",
            time / seeds as f64,
            worst_p,
            wall / decisions as f64
        );
    }
}
