//! One entry of the field table: the field and the range of values it accepts, with the
//! constructors the table is written with.

/// The values a field accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// A finite number greater than zero, at most `max` if given.
    Positive {
        /// The largest value accepted, and what it would mean.
        max: Option<(f64, &'static str)>,
    },
    /// A finite number not below zero, at most `max` if given.
    NonNegative {
        /// The largest value accepted, and what it would mean.
        max: Option<(f64, &'static str)>,
    },
    /// A whole number from `min` to `max`.
    Count {
        /// The smallest value accepted.
        min: usize,
        /// The largest value accepted.
        max: usize,
    },
    /// A number in `[0, 1]` (`closed`) or `[0, 1)`.
    Fraction {
        /// Whether 1 is accepted.
        closed: bool,
    },
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// Anything of the type, with the rules in [`Field::rule`].
    Free,
}

/// One scenario field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    /// Dotted path in the TOML file; `actions[].name` for a field of every `[[actions]]` entry.
    pub path: &'static str,
    /// Unit of the value (`""` for none).
    pub unit: &'static str,
    /// The values accepted.
    pub range: Range,
    /// A rule beyond the range (`""` for none), checked by validation too.
    pub rule: &'static str,
    /// What the field means.
    pub meaning: &'static str,
}

pub(super) const fn pos(max: f64, what: &'static str) -> Range {
    Range::Positive {
        max: Some((max, what)),
    }
}

pub(super) const fn nonneg(max: f64, what: &'static str) -> Range {
    Range::NonNegative {
        max: Some((max, what)),
    }
}

pub(super) const fn field(
    path: &'static str,
    unit: &'static str,
    range: Range,
    rule: &'static str,
    meaning: &'static str,
) -> Field {
    Field {
        path,
        unit,
        range,
        rule,
        meaning,
    }
}
