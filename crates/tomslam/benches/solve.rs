//! Certified solve of the paper preset on the default grid (2000 p nodes, the exact d spacing:
//! 209 nodes) and at 100×100, 1000×1000 and 4000×1000.

use criterion::{Criterion, criterion_group, criterion_main};
use tomslam::dp::certified::DEFAULT_N_P;
use tomslam::dp::{Problem, SolveOptions, solve_certified};
use tomslam::model::paper_model;

fn bench(c: &mut Criterion) {
    let pb = Problem::from_model(paper_model(), None, None, None).unwrap();
    let mut g = c.benchmark_group("certified_paper");
    g.sample_size(10);
    let default = (DEFAULT_N_P, None);
    for (n_p, n_d) in [
        default,
        (100, Some(100)),
        (1000, Some(1000)),
        (4000, Some(1000)),
    ] {
        let opts = SolveOptions { n_p, n_d };
        let name = match n_d {
            Some(n_d) => format!("{n_p}x{n_d}"),
            None => format!("{n_p}x_exact_d"),
        };
        g.bench_function(name, |b| b.iter(|| solve_certified(&pb, &opts).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
