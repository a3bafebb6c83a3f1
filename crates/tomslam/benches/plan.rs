//! The covariance planner: one predicted action from the corridor start (prior map), and the
//! open-loop plan from the start with the default budget.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tomslam::plan::{PlanOptions, PlanState, PriorMap, plan};
use tomslam::scenario::Scenario;

fn bench(c: &mut Criterion) {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).expect("start state");
    let fwd15 = s.action_index("fwd15").expect("fwd15");
    let mut g = c.benchmark_group("plan");
    g.bench_function("predict_fwd15_from_start", |b| {
        b.iter(|| black_box(&start).after(&s, fwd15, PriorMap::Scenario))
    });
    // Halfway down the corridor, with about a dozen landmarks mapped.
    let mut mid = start.clone();
    for _ in 0..6 {
        mid = mid.after(&s, fwd15, PriorMap::Scenario).expect("predict");
    }
    g.bench_function("predict_fwd15_midway", |b| {
        b.iter(|| black_box(&mid).after(&s, fwd15, PriorMap::Scenario))
    });
    g.sample_size(10);
    let options = PlanOptions {
        prior_map: PriorMap::Scenario,
        ..PlanOptions::default()
    };
    g.bench_function("plan_from_start_default_budget", |b| {
        b.iter(|| plan(&s, &start, &options, None).expect("plan"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
