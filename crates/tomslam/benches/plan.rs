//! The covariance planner: one predicted action from the corridor start (prior map), one
//! from halfway down the corridor on `corridor` and on `paper` (with the covariance form and
//! the plain per-tick recursion beside it), and the open-loop plan from the start with the
//! default budget.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tomslam::plan::{PlanOptions, PlanState, PriorMap, Recursion, plan};
use tomslam::scenario::Scenario;

/// Six `fwd15` actions (13.5 m) from the start: halfway down the corridor, about a dozen
/// landmarks mapped.
fn midway(s: &Scenario, start: &PlanState) -> PlanState {
    let fwd15 = s.action_index("fwd15").expect("fwd15");
    let mut mid = start.clone();
    for _ in 0..6 {
        mid = mid.after(s, fwd15, PriorMap::Scenario).expect("predict");
    }
    mid
}

fn bench(c: &mut Criterion) {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).expect("start state");
    let fwd15 = s.action_index("fwd15").expect("fwd15");
    let mut g = c.benchmark_group("plan");
    g.bench_function("predict_fwd15_from_start", |b| {
        b.iter(|| black_box(&start).after(&s, fwd15, PriorMap::Scenario))
    });
    let mid = midway(&s, &start);
    g.bench_function("predict_fwd15_midway", |b| {
        b.iter(|| black_box(&mid).after(&s, fwd15, PriorMap::Scenario))
    });
    let paper = Scenario::paper();
    let paper_mid = midway(&paper, &PlanState::start(&paper).expect("start state"));
    let paper_fwd15 = paper.action_index("fwd15").expect("fwd15");
    g.bench_function("paper_predict_fwd15_midway", |b| {
        b.iter(|| black_box(&paper_mid).after(&paper, paper_fwd15, PriorMap::Scenario))
    });
    g.bench_function("paper_predict_fwd15_midway_covariance_form", |b| {
        b.iter(|| {
            black_box(&paper_mid).after_in(
                &paper,
                paper_fwd15,
                PriorMap::Scenario,
                Recursion::Covariance,
            )
        })
    });
    g.bench_function("paper_predict_fwd15_midway_per_tick", |b| {
        b.iter(|| black_box(&paper_mid).after_per_tick(&paper, paper_fwd15, PriorMap::Scenario))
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
