use std::time::Instant;
use tomslam::plan::*;
use tomslam::scenario::Scenario;
fn main() {
    let s = Scenario::corridor();
    let st = PlanState::start(&s).unwrap();
    let budget: usize = std::env::args()
        .nth(1)
        .map(|x| x.parse().unwrap())
        .unwrap_or(2000);
    let margin: f64 = std::env::args()
        .nth(2)
        .map(|x| x.parse().unwrap())
        .unwrap_or(0.0);
    let opts = PlanOptions {
        prior_map: PriorMap::Scenario,
        max_expansions: budget,
        margin,
        ..Default::default()
    };
    let t0 = Instant::now();
    let r = plan(&s, &st, &opts, None).unwrap();
    println!(
        "{:.3} s: {} lb {} inc {:?} {:?}",
        t0.elapsed().as_secs_f64(),
        r.outcome.kind(),
        r.lower_bound_s,
        r.incumbent_s,
        r.counters
    );
    if let Some(p) = r.outcome.plan() {
        println!(
            "dur {} maxp {:.5} {:?}",
            p.duration_s,
            p.max_p,
            p.actions
                .iter()
                .map(|&a| s.actions[a].name.clone())
                .collect::<Vec<_>>()
        );
    }
    if let PlanOutcome::Budget {
        gap_s,
        lower_bound_s,
        ..
    } = &r.outcome
    {
        println!("gap {gap_s:?} lb {lower_bound_s}");
    }
}
