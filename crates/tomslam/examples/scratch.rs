//! scratch
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::{Jacobians, Scenario};

fn main() {
    for j in [
        Jacobians::Standard,
        Jacobians::FirstEstimates,
        Jacobians::Ideal,
    ] {
        let mut s = Scenario::paper();
        s.filter.jacobians = j;
        for scale in [0.0, 0.1, 0.3, 1.0] {
            for script in ["fwd5*35", "fwd5*20,rotate,back15*5,rotate,fwd5*35"] {
                let mut acc = 0.0;
                let mut last_y = 0.0;
                let n = 8;
                for seed in 1..=n {
                    let mut c = Script::parse(script, &s.actions).unwrap();
                    let o = RunOptions {
                        seed,
                        record_scans: true,
                        truth_noise_scale: scale,
                        ..RunOptions::default()
                    };
                    let log = run_mission(&s, &mut c, &o).unwrap();
                    acc += log.steps.iter().map(|k| k.p).fold(0.0, f64::max);
                    last_y += log.scans.last().map(|r| r.truth.y_m.abs()).unwrap_or(0.0);
                }
                println!(
                    "{j} {script} truth noise x{scale}: mean p at destination {:.5}, mean |true y| at end {:.3}",
                    acc / n as f64,
                    last_y / n as f64
                );
            }
        }
    }
}
