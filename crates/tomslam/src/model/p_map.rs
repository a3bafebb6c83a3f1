//! The error map `f_i` of eq. (9) (`PMap`), its floor rule, and its evaluation and bounds on intervals.

use serde::{Deserialize, Serialize};

/// The paper's floor: `|p|` below this maps to it (Section IV-A).
pub const PAPER_P_FLOOR: f64 = 0.0005;

fn default_p_floor() -> f64 {
    PAPER_P_FLOOR
}

/// What a power law does at and below its floor `p_floor`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FloorRule {
    /// The paper's (Section IV-A): `f(p) = p_floor` for `p < p_floor`, `max(0, g(p))` above.
    /// `f` jumps at the floor, from `p_floor` to `g(p_floor)`: a forward action from just
    /// below the floor costs nothing in `p`, and a backward action may land below it, so a DP
    /// on such a model can plan back-and-forth moves near `p = 0` that SLAM does not repay.
    #[default]
    Paper,
    /// Continuous: `f(p) = max(p_floor, g(max(p, p_floor)))`. Below the floor an action acts
    /// as from the floor, and no action takes `p` below it: the floor is the smallest error
    /// bound the model knows, as the fit (which leaves rows below the floor out) knows it.
    Continuous,
}

impl FloorRule {
    /// Whether this is the paper's rule (the default, left out of JSON).
    pub fn is_paper(&self) -> bool {
        *self == FloorRule::Paper
    }
}

/// The map `f_i` of eq. (9), on error-bound magnitudes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PMap {
    /// `f(p) = p` (the paper's rotation, `f_9(p) = −p` in signed form).
    Identity,
    /// `f(p) = max(0, p + α p^β)` for `p ≥ p_floor`, `p_floor` below (Section IV-A).
    PowerLaw {
        /// Coefficient `α` (units of `p^(1−β)`); negative when the action shrinks the error.
        alpha: f64,
        /// Exponent `β`: any finite value where `p_floor > 0` (the smooth part is evaluated at
        /// `p ≥ p_floor` only), `β > 0` where `p_floor = 0`. The paper's fits have `β` near
        /// 0.5; an increment that shrinks as `p` grows has `β < 0`.
        beta: f64,
        /// Floor: `p < p_floor` maps to `p_floor` (default 0.0005).
        #[serde(default = "default_p_floor")]
        p_floor: f64,
        /// What the map does at the floor (default: the paper's rule).
        #[serde(default, skip_serializing_if = "FloorRule::is_paper")]
        floor: FloorRule,
    },
    /// Piecewise-linear interpolation through `[p, f(p)]` points (strictly increasing `p`).
    Tabulated {
        /// The breakpoints `[p, f(p)]`.
        points: Vec<[f64; 2]>,
    },
}

impl PMap {
    /// `f(p)` for a magnitude `p ≥ 0`; never negative.
    pub fn eval(&self, p: f64) -> f64 {
        match self {
            PMap::Identity => p,
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => match floor {
                FloorRule::Paper if p < *p_floor => *p_floor,
                FloorRule::Paper => (p + alpha * p.powf(*beta)).max(0.0),
                FloorRule::Continuous => {
                    let q = p.max(*p_floor);
                    (q + alpha * q.powf(*beta)).max(*p_floor)
                }
            },
            PMap::Tabulated { points } => {
                let k = points.partition_point(|q| q[0] <= p);
                let (a, b) = if k == 0 {
                    (points[0], points[1])
                } else if k >= points.len() {
                    (points[points.len() - 2], points[points.len() - 1])
                } else {
                    (points[k - 1], points[k])
                };
                let t = (p - a[0]) / (b[0] - a[0]);
                (a[1] + t * (b[1] - a[1])).max(0.0)
            }
        }
    }

    /// The smooth part `g(p) = p + α p^β` of a power law and its candidate extrema on `[lo, hi]`.
    fn power_candidates(alpha: f64, beta: f64, lo: f64, hi: f64, out: &mut Vec<f64>) {
        let g = |p: f64| (p + alpha * p.powf(beta)).max(0.0);
        out.push(g(lo));
        out.push(g(hi));
        // g'' = αβ(β−1)p^(β−2) has one sign, so g has at most one interior extremum, where
        // 1 + αβ p^(β−1) = 0.
        if alpha * beta < 0.0 && beta != 1.0 {
            let p_star = (-1.0 / (alpha * beta)).powf(1.0 / (beta - 1.0));
            if p_star.is_finite() && p_star > lo && p_star < hi {
                out.push(g(p_star));
            }
        }
    }

    fn candidates_on(&self, lo: f64, hi: f64) -> Vec<f64> {
        let mut c = Vec::with_capacity(4);
        match self {
            PMap::Identity => {
                c.push(lo);
                c.push(hi);
            }
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => {
                if lo < *p_floor {
                    // The constant part below the floor.
                    c.push(match floor {
                        FloorRule::Paper => *p_floor,
                        FloorRule::Continuous => self.eval(*p_floor),
                    });
                }
                if hi >= *p_floor {
                    Self::power_candidates(*alpha, *beta, lo.max(*p_floor), hi, &mut c);
                }
                if floor == &FloorRule::Continuous {
                    // max(p_floor, ·) is nondecreasing, so it maps the extrema of g to
                    // those of f.
                    for v in &mut c {
                        *v = v.max(*p_floor);
                    }
                }
            }
            PMap::Tabulated { points } => {
                c.push(self.eval(lo));
                c.push(self.eval(hi));
                for q in points {
                    if q[0] > lo && q[0] < hi {
                        c.push(q[1].max(0.0));
                    }
                }
            }
        }
        c
    }

    /// `sup f` over the closed interval `[lo, hi]` (exact: endpoints, breakpoints, extrema).
    pub fn sup_on(&self, lo: f64, hi: f64) -> f64 {
        self.candidates_on(lo, hi)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// `inf f` over the closed interval `[lo, hi]`.
    pub fn inf_on(&self, lo: f64, hi: f64) -> f64 {
        self.candidates_on(lo, hi)
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether `f` is nondecreasing on `[0, hi]` (checked exactly on the map's structure).
    pub fn is_nondecreasing_on(&self, hi: f64) -> bool {
        match self {
            PMap::Identity => true,
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => {
                if *p_floor > hi {
                    return true;
                }
                if floor == &FloorRule::Continuous {
                    // Constant below the floor, max(p_floor, g) above: nondecreasing when g is.
                    let mut c = Vec::new();
                    Self::power_candidates(*alpha, *beta, *p_floor, hi, &mut c);
                    return c.len() == 2 && c[1] >= c[0];
                }
                let g_floor = (p_floor + alpha * p_floor.powf(*beta)).max(0.0);
                // The jump at the floor must go up, and the smooth part must not decrease.
                g_floor >= *p_floor && self.inf_on(*p_floor, hi) >= g_floor && {
                    let mut c = Vec::new();
                    Self::power_candidates(*alpha, *beta, *p_floor, hi, &mut c);
                    c.len() == 2 && c[1] >= c[0]
                }
            }
            PMap::Tabulated { points } => points.windows(2).all(|w| w[1][1] >= w[0][1]),
        }
    }
}
