//! The Loewner-order dominance test between two filter covariances.

use nalgebra::DMatrix;
use std::borrow::Cow;

/// Relative tolerance of [`loewner_le`]: `A ⪯ B` is accepted when `B − A + τ·I` is positive
/// definite with `τ = LOEWNER_TOL_REL · max(max diag B, f64::MIN_POSITIVE)`, i.e. when the
/// smallest eigenvalue of `B − A` is above `−τ`. The covariances are accumulated in `f64`
/// over thousands of Joseph updates, so two matrices that are equal in exact arithmetic
/// differ by about `1e-15` relative; `1e-12` absorbs that and nothing a plan could notice
/// (`p` is compared with `δ − margin` to far fewer digits).
pub const LOEWNER_TOL_REL: f64 = 1e-12;

/// Whether `a ⪯ b` in the Loewner order (`b − a` positive semi-definite), up to the
/// tolerance [`LOEWNER_TOL_REL`]. Both matrices must be square of the same size (else
/// `false`).
///
/// Cheap necessary conditions come first: every diagonal entry of `b − a` must be `≥ −τ`, and
/// every 2×2 principal minor of the robot block non-negative (up to `τ`); only then is a
/// Cholesky factorisation of `b − a + τ·I` attempted (`O(n³/6)`).
pub fn loewner_le(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n || b.ncols() != n {
        return false;
    }
    let scale = b.diagonal().iter().copied().fold(0.0, f64::max);
    let tau = LOEWNER_TOL_REL * scale.max(f64::MIN_POSITIVE);
    let diff = |i: usize, j: usize| b[(i, j)] - a[(i, j)];
    if (0..n).any(|i| diff(i, i) < -tau) {
        return false;
    }
    for i in 0..n.min(3) {
        for j in i + 1..n.min(3) {
            let (dii, djj, dij) = (diff(i, i) + tau, diff(j, j) + tau, diff(i, j));
            if dii * djj < dij * dij {
                return false;
            }
        }
    }
    let mut d = b - a;
    for i in 0..n {
        d[(i, i)] += tau;
    }
    d.cholesky().is_some()
}

/// Permutation of the state indices that sorts the landmarks by beacon label (the robot
/// block stays first); `None` when the state is already in that order. Landmarks without a
/// label sort last, in state order.
pub fn canonical_permutation(labels: &[Option<usize>]) -> Option<Vec<usize>> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by_key(|&j| (labels[j].is_none(), labels[j], j));
    if order.iter().enumerate().all(|(k, &j)| k == j) {
        return None;
    }
    let mut perm = vec![0, 1, 2];
    for j in order {
        perm.push(3 + 2 * j);
        perm.push(4 + 2 * j);
    }
    Some(perm)
}

/// The covariance with its rows and columns in the order `perm` (the canonical beacon order
/// of [`canonical_permutation`]); borrowed unchanged when `perm` is `None`.
pub fn permuted<'a>(p: &'a DMatrix<f64>, perm: Option<&[usize]>) -> Cow<'a, DMatrix<f64>> {
    match perm {
        None => Cow::Borrowed(p),
        Some(perm) => Cow::Owned(DMatrix::from_fn(perm.len(), perm.len(), |i, j| {
            p[(perm[i], perm[j])]
        })),
    }
}
