//! Certified solve of the paper preset at 100×100, 1000×1000 and 4000×1000.

use criterion::{Criterion, criterion_group, criterion_main};
use tomslam::dp::{Problem, SolveOptions, solve_certified};
use tomslam::model::paper_model;

fn bench(c: &mut Criterion) {
    let pb = Problem::from_model(paper_model(), None, None, None).unwrap();
    let mut g = c.benchmark_group("certified_paper");
    g.sample_size(10);
    for (n_p, n_d) in [(100, 100), (1000, 1000), (4000, 1000)] {
        let opts = SolveOptions {
            n_p,
            n_d: Some(n_d),
        };
        g.bench_function(format!("{n_p}x{n_d}"), |b| {
            b.iter(|| solve_certified(&pb, &opts).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
