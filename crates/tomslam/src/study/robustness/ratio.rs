//! Mean-time ratios with bootstrap intervals: paired over seeds, crossed over laws and seeds.

use rand::{RngExt, SeedableRng};
use serde::Serialize;

/// One controller's mean time over another's on the same seeds, with a 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimeRatio {
    /// Mean time of the first over mean time of the second, over the seeds both reached.
    pub ratio: f64,
    /// The 2.5 % and 97.5 % quantiles of the same ratio over [`RATIO_RESAMPLES`] resamples
    /// of those seeds (drawn with replacement, each seed keeping both of its times; with
    /// several laws, of the laws and the seeds).
    pub ci95: [f64; 2],
    /// Seeds on which both reached (with several laws: pairs of a law and a seed on which
    /// both reached).
    pub seeds: usize,
}

/// Resamples of the paired bootstrap in [`paired_time_ratio`].
pub const RATIO_RESAMPLES: usize = 2000;

/// The ratio of mean times `a / b` over the seeds where both have a time (`a[i]`, `b[i]` are
/// the times of seed `i`), with a 95 % percentile interval from a paired bootstrap: each
/// resample draws that many seeds with replacement and keeps both times of every seed drawn,
/// so the interval reflects the seed-to-seed spread of the difference, not of each
/// controller alone. Deterministic for a given `seed`. `None` with fewer than two such seeds
/// or a zero mean.
pub fn paired_time_ratio(a: &[Option<f64>], b: &[Option<f64>], seed: u64) -> Option<TimeRatio> {
    let pairs: Vec<(f64, f64)> = a.iter().zip(b).filter_map(|(x, y)| x.zip(*y)).collect();
    let n = pairs.len();
    let ratio_of = |sum: (f64, f64)| (sum.1 > 0.0).then(|| sum.0 / sum.1);
    let sum = |it: &mut dyn Iterator<Item = (f64, f64)>| {
        it.fold((0.0, 0.0), |(sa, sb), (x, y)| (sa + x, sb + y))
    };
    let ratio = mean_ratio(a, b)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ratios: Vec<f64> = (0..RATIO_RESAMPLES)
        .filter_map(|_| ratio_of(sum(&mut (0..n).map(|_| pairs[rng.random_range(0..n)]))))
        .collect();
    if ratios.is_empty() {
        return None;
    }
    Some(interval(ratio, ratios, n))
}

/// The ratio of mean times `a / b` over the seeds where both have a time: the estimate of
/// [`paired_time_ratio`], without its interval. `None` with fewer than two such seeds or a
/// zero mean.
pub(super) fn mean_ratio(a: &[Option<f64>], b: &[Option<f64>]) -> Option<f64> {
    let (mut sa, mut sb, mut n) = (0.0, 0.0, 0usize);
    for (x, y) in a.iter().zip(b).filter_map(|(x, y)| x.zip(*y)) {
        sa += x;
        sb += y;
        n += 1;
    }
    (n >= 2 && sb > 0.0).then(|| sa / sb)
}

/// The estimate with the 2.5 % and 97.5 % quantiles of its resampled values (not empty).
fn interval(ratio: f64, mut resampled: Vec<f64>, seeds: usize) -> TimeRatio {
    resampled.sort_by(f64::total_cmp);
    let at = |q: f64| resampled[((resampled.len() - 1) as f64 * q).round() as usize];
    TimeRatio {
        ratio,
        ci95: [at(0.025), at(0.975)],
        seeds,
    }
}

/// The ratio of mean times of several laws (`rows[c][i]`: law `c` on seed `i`) over one
/// controller (`b[i]`) on the same seeds, over every pair `(c, i)` where both have a time,
/// with a 95 % percentile interval from a crossed bootstrap: each resample draws the laws and
/// the seeds, each with replacement, and keeps every pair of a drawn law and a drawn seed. The
/// interval so reflects how much the ratio depends on the law (the data it was fitted on) as
/// well as on the seeds; the paired bootstrap over all pairs would treat the laws' runs as
/// independent seeds and come out too narrow. Deterministic for a given `seed`. `None` with
/// fewer than two such pairs or a zero mean; with one law, [`paired_time_ratio`].
pub fn crossed_time_ratio(
    rows: &[Vec<Option<f64>>],
    b: &[Option<f64>],
    seed: u64,
) -> Option<TimeRatio> {
    if let [row] = rows {
        return paired_time_ratio(row, b, seed);
    }
    let (k, n) = (rows.len(), b.len());
    let time = |c: usize, i: usize| rows[c].get(i).copied().flatten().zip(b[i]);
    let ratio_of = |laws: &[usize], seeds: &[usize]| {
        let (mut sa, mut sb, mut pairs) = (0.0, 0.0, 0usize);
        for &c in laws {
            for (x, y) in seeds.iter().filter_map(|&i| time(c, i)) {
                sa += x;
                sb += y;
                pairs += 1;
            }
        }
        (sb > 0.0).then(|| (sa / sb, pairs))
    };
    let every_law: Vec<usize> = (0..k).collect();
    let every_seed: Vec<usize> = (0..n).collect();
    let (ratio, pairs) = ratio_of(&every_law, &every_seed)?;
    if pairs < 2 {
        return None;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ratios: Vec<f64> = (0..RATIO_RESAMPLES)
        .filter_map(|_| {
            let laws: Vec<usize> = (0..k).map(|_| rng.random_range(0..k)).collect();
            let seeds: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            ratio_of(&laws, &seeds).map(|r| r.0)
        })
        .collect();
    if ratios.is_empty() {
        return None;
    }
    Some(interval(ratio, ratios, pairs))
}
