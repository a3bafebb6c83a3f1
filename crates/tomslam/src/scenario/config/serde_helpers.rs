//! Serde helpers of the tables: lists of fixed-size arrays read strictly, and zeros left out.

use serde::{Deserialize, Deserializer};

/// A list of fixed-size number arrays (`[x, y]` points, `[x1, y1, x2, y2]` walls) in which an
/// array of any other length is an error naming its index, rather than silently truncated.
pub(super) fn exact_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Vec<[f64; N]>, D::Error> {
    let items: Vec<Vec<f64>> = Vec::deserialize(d)?;
    items
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
                serde::de::Error::custom(format!(
                    "item [{i}] has {} numbers; expected {N}",
                    v.len()
                ))
            })
        })
        .collect()
}

// serde's `skip_serializing_if` passes a reference.
#[allow(clippy::trivially_copy_pass_by_ref)]
pub(super) fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
