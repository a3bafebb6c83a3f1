//! Loewner order and the canonical landmark order used by the planner's dominance pruning
//! (moved from a unit-test module in `plan/dominance.rs`, which `[lib] test = false` never ran).

use nalgebra::DMatrix;
use tomslam::plan::dominance::{canonical_permutation, loewner_le, permuted};

#[test]
fn loewner_order_on_small_matrices() {
    let a = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
    let b = DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 1.0, 3.0]);
    assert!(loewner_le(&a, &b));
    assert!(!loewner_le(&b, &a));
    assert!(loewner_le(&a, &a), "equal matrices are ordered both ways");
    // Larger diagonal but not ordered: b − a = [[1, 2], [2, 1]] has eigenvalue −1.
    let c = DMatrix::from_row_slice(2, 2, &[3.0, 3.0, 3.0, 3.0]);
    assert!(!loewner_le(&a, &c));
    // Different sizes are never ordered.
    assert!(!loewner_le(&a, &DMatrix::identity(3, 3)));
    // A 4×4 case caught only by the Cholesky stage (diagonal and robot minors pass).
    let mut e = DMatrix::<f64>::zeros(4, 4);
    e[(3, 3)] = 1.0;
    e[(2, 2)] = 1.0;
    e[(2, 3)] = 2.0;
    e[(3, 2)] = 2.0;
    let base = DMatrix::<f64>::identity(4, 4);
    assert!(!loewner_le(&base, &(&base + &e)));
}

#[test]
fn canonical_order_sorts_landmarks_by_beacon() {
    assert_eq!(canonical_permutation(&[Some(1), Some(4)]), None);
    let perm = canonical_permutation(&[Some(4), None, Some(1)]).unwrap();
    assert_eq!(perm, vec![0, 1, 2, 7, 8, 3, 4, 5, 6]);
    let p = DMatrix::from_fn(9, 9, |i, j| (10 * i + j) as f64);
    let q = permuted(&p, Some(&perm));
    assert_eq!(q[(3, 4)], p[(7, 8)]);
    assert_eq!(q[(5, 0)], p[(3, 0)]);
}
