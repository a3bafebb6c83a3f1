//! The smoother back end's cost: a fixed mission on `paper` (forward 15 actions at 5 cm/s, a
//! turn, 15 back: about 2800 scans) with the smoother and with the EKF, end to end. Divide
//! by the scans of the mission (printed once) for the cost per scan.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::{Backend, Scenario};

const MISSION: &str = "fwd5*15,rotate,back5*15";

fn mission(backend: Backend) -> usize {
    let mut scenario = Scenario::paper();
    scenario.filter.backend = backend;
    let mut c = Script::parse(MISSION, &scenario.actions).unwrap();
    let log = run_mission(
        &scenario,
        &mut c,
        &RunOptions {
            seed: 1,
            record_scans: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    log.scans.len()
}

fn backends(c: &mut Criterion) {
    eprintln!("{MISSION} on paper: {} scans", mission(Backend::Ekf));
    let mut g = c.benchmark_group("backend_mission");
    g.sample_size(10);
    for backend in [Backend::Ekf, Backend::Smoother] {
        g.bench_function(backend.name(), |b| b.iter(|| black_box(mission(backend))));
    }
    g.finish();
}

criterion_group!(benches, backends);
criterion_main!(benches);
