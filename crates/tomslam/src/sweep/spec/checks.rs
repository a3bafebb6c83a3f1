//! The checks the spec's parsers share: the error of an invalid field, and a list's first
//! duplicate.

use crate::sweep::SweepError;

pub(super) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

pub(super) fn first_duplicate<T: PartialEq + Clone>(items: &[T]) -> Option<T> {
    items
        .iter()
        .enumerate()
        .find(|(i, x)| items[..*i].contains(x))
        .map(|(_, x)| x.clone())
}
