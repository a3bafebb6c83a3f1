//! Times one planner mission on each scenario variant (a measurement aid, not a test).

use std::time::Instant;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::pipeline::{ReproduceConfig, plan::planner};
use tomslam::scenario::Scenario;
use tomslam::study::variants::variants;

fn main() {
    let base = Scenario::corridor();
    let config = ReproduceConfig::full(&base, 1);
    for (name, s) in variants(&base) {
        let Ok(mut p) = planner(&s, &config) else {
            println!("{name}: no planner");
            continue;
        };
        let t0 = Instant::now();
        let log = run_mission(&s, &mut p, &RunOptions::default());
        let wall = t0.elapsed().as_secs_f64();
        match log {
            Ok(l) => println!(
                "{name}: {} {:.0} s, {} steps, over δ {}, fallbacks {}, wall {wall:.1} s, stats {:?}",
                l.summary.reached,
                l.summary.time_s,
                l.summary.steps,
                l.summary.steps_over_delta,
                l.summary.decided_by(tomslam::plan::FALLBACK),
                p.stats()
            ),
            Err(e) => println!("{name}: error {e}"),
        }
    }
}
