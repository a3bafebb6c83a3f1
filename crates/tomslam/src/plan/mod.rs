//! Time-optimal planning on the filter's own covariance recursion.
//!
//! The DP law of [`crate::dp`] plans on a model of `p` alone, but the EKF's covariance
//! growth depends on the whole covariance — the map, the correlations, which beacons are in
//! view. Given the path, though, the covariance is nearly deterministic: the Kalman
//! covariance recursion does not depend on the measurements, only on where the estimate is.
//! This module plans on that recursion directly.
//!
//! # Prediction ([`PlanState::after`])
//!
//! From the filter's current state (mean, covariance, map) a candidate action is predicted
//! with the *filter's own* [`EkfSlam::predict`](crate::ekf::EkfSlam::predict) and
//! [`EkfSlam::update`](crate::ekf::EkfSlam::update) on a clone — no second copy of the
//! equations — following the closed loop of [`crate::mission`]: per `dt` tick the steering
//! rate of [`crate::mission::steer`] on the mean while driving (the nominal rate while
//! rotating), noise-free motion, and every `scan_every = round(period / dt)` ticks
//! (counted from the mission start, so the tick phase carries over between actions) a
//! [`predicted_scan`]: the mapped landmarks the scenario's sensor would detect from the mean
//! pose (range, field of view, line of sight through [`crate::world::World::visible`], the
//! predicate of [`crate::sim::sensor::scan`], in increasing beacon order), observed at
//! `z = h(mean pose, landmark mean)`. The innovation is zero, so the mean does not move and
//! only the covariance changes. Beacons the filter has not mapped are not assumed
//! ([`PriorMap::Mapped`], the conservative default: fewer observations can only give a
//! larger covariance); [`PriorMap::Scenario`] assumes the scenario's beacons are known in
//! position, so a beacon not yet mapped is initialised by the normal update path when it is
//! first predicted visible. Reports and controller names say when the prior map is used.
//! The scenario's viewpoint gate ([`crate::ekf::gate`]) decides which of the predicted
//! observations are fused, as in the closed loop; its per-beacon record is part of the state.
//!
//! **Evaluation order.** [`PlanState::after`] evaluates this recursion with fewer passes
//! over `P` than one [`EkfSlam::predict`](crate::ekf::EkfSlam::predict) per tick and one
//! [`EkfSlam::update`](crate::ekf::EkfSlam::update) per scan would take: the ticks between two
//! scans go through [`EkfSlam::predict_steps`](crate::ekf::EkfSlam::predict_steps) (the mean
//! and the robot block per tick, bit for bit as per tick; the robot–map block once per scan
//! with the product of the tick Jacobians), the update keeps only the upper triangle of `P`
//! current and it is mirrored once per action, and the predicted scans reuse their buffers.
//! [`PlanState::after_per_tick`] is the plain per-tick form; `tests/it/plan_predict.rs`
//! holds the two to the same mean, map and gate and the same covariance to 1e-12 relative
//! (both Jacobian variants, with and without the gate, with beacons mapped mid-action).
//!
//! **Nominal mean at the nodes.** After every predicted action the robot mean is set to the
//! path pose at arc length `s = d0 − d` (heading along the path, reversed when facing the
//! start; [`nominal_pose`]). The mean at a decision node then depends on the node only —
//! what makes the dominance below exact. On a straight path with noise-free truth the
//! filter's own mean is exactly there already, so this is a no-op up to rounding (the test
//! `predicted_p_equals_filter_p_noise_free` checks it to 1e-9); on a curved path it removes
//! the small steering transient the real filter keeps. The first action from the root starts
//! at the filter's actual mean.
//!
//! # Search ([`plan`])
//!
//! Best-first (A*) search over action sequences to the destination (`d ≤ 0`) with the
//! predicted `p ≤ δ − margin` at every decision step, the final one included. A label is a
//! decision node (`d` on the lattice of action steps, heading, tick phase) with its time and
//! predicted filter. Its priority is `f = t + h(d, heading)`, with `h` the exact minimum time
//! to cover `d` with forward actions alone (ignoring `p`; at least `d / v_max`) plus the
//! shortest rotation when facing the start: admissible and consistent, so the first
//! destination label popped is optimal. Driving back past the start (`d > d0`) and labels at
//! the mission's time limit are not generated.
//!
//! Pruning, all provably safe:
//!
//! * **Bound.** A fast heuristic plan is computed first — the warm start if one is given,
//!   and the speed-mix heuristic (multisets of forward actions that just cover `d`, fastest
//!   total first) — and every child with `f ≥` the incumbent's time is skipped *before* its
//!   covariance is predicted. A better plan found on the way becomes the incumbent.
//! * **Dominance.** Label `a` dominates `b` at the same node (same `d`, heading, tick
//!   phase and gate key, [`crate::ekf::gate::FusionGate::key`]: the same observations will
//!   be fused) with the same mapped set when `t_a ≤ t_b` and `P_a ⪯ P_b` in the Loewner order
//!   (compared in canonical beacon order). Why this is safe: at the same node the means are
//!   the same (nominal mean; the landmark means are the filter's and the scenario's, equal up
//!   to rounding of about 1e-16 m), so every future action sees the same Jacobians and the
//!   same predicted detections. The prediction `P ↦ F P Fᵀ + G Σ Gᵀ`, the update with the
//!   optimal gain `P ↦ P − P Hᵀ (H P Hᵀ + R)⁻¹ H P` (the filter's Joseph form evaluates
//!   exactly this for the optimal gain) and the augmentation `P ↦ A·blkdiag(P, R)·Aᵀ` are all
//!   monotone in the Loewner order, and so is `p` (max diagonal of `P_rr`, its trace, the
//!   full-state max diagonal, `det P_rr`). So after any common continuation `P_a' ⪯ P_b'` and
//!   `p_a' ≤ p_b'` at every decision step: whatever completes `b` also completes `a`, no later.
//!   The test is [`dominance::loewner_le`]: diagonal and robot-block 2×2 minors first, then a
//!   Cholesky factorisation of `P_b − P_a + τI` with `τ = 1e-12 · max diag P_b`
//!   ([`dominance::LOEWNER_TOL_REL`]); `tests/it/plan_filter.rs` checks the monotonicity as a
//!   property. (Measured on the corridor: two orders of the same actions are almost never
//!   Loewner-comparable, so the bound does most of the pruning.)
//!
//! The search returns a typed [`PlanOutcome`]: `Optimal` over the action lattice (for the
//! prediction), `Infeasible` (proved by exhausting the search), or `Budget` — stopped at a
//! deterministic expansion budget (never wall-clock) with the best plan found and its gap to
//! the proved lower bound `min(incumbent, min f over the open list)`. A beam search
//! ([`SearchMode::Beam`]) is available and labelled `Heuristic`. Counters record labels
//! generated, expanded, pruned by dominance and by the bound. Children are predicted in
//! parallel with rayon and merged in action order, so the result is the same for any thread
//! count.
//!
//! # Control ([`Planner`])
//!
//! A receding-horizon [`crate::control::Controller`]: at each decision step it replans from
//! the filter's current state, warm-started with the previous plan's remaining actions,
//! and answers the first action; with no plan it falls back to the allowed action with the
//! smallest predicted next `p`, counted in a shared counter.

//! # Measured (corridor and `paper`, release build, two shared cores)
//!
//! One predicted 15 s action (prior map) costs 110–170 µs on the corridor (state of 7–37)
//! and 80–200 µs on `paper` (9–39), 1.3–1.5× less than the plain per-tick evaluation
//! before it, measured alternating in one run (`tomslam bench` prints both; absolute
//! times move with the load of the shared machine). From halfway down (six `fwd15` from
//! the start): 150 µs on the corridor (state of 25) and 148 µs on `paper` (27), against 210
//! and 210 µs. Of the 148 µs about 60 are the update's Joseph form over the whole upper
//! triangle of `P` (176 observations per action, `O(n²)` each, exact and kept); the rest is
//! the per-tick and per-observation work of the filter's own equations (steering,
//! Jacobians, innovations, detection). From the start the speed-mix incumbent is 210 s (14
//! actions); the default budget (1500 expansions, about 0.75 s, 1.0 s with the per-tick
//! prediction) stops at `Budget` with a proved lower bound of 195 s; the exact search
//! proves 210 s optimal after about 8500 expansions (about 5.6 s with the per-tick
//! prediction). In closed loop the warm-started replanning took about 0.07 s per decision
//! with the per-tick prediction. Conservative planning
//! ([`PriorMap::Mapped`]) finds no plan from the start — only the two beacons seen at
//! `t = 0` are known — and its fallback rotates in place: on this corridor only the prior
//! map reaches the destination.
//!
//! # Where the prediction has no plan: `paper`
//!
//! The prediction runs the filter's equations with zero innovations along the nominal path.
//! On `paper` a turn back then earns little: `fwd5` driven all the way ends at a predicted
//! `p` of 0.0175 (δ = 0.015), and one excursion (rotate, `back15` five times, rotate) after
//! 7.5, 15 or 21 m lowers the predicted `p` at the destination by 0.3–5.5 %; on `corridor`
//! the same excursion lowers it by 7–38 % (`tests/it/plan_revisits.rs`). Turning back
//! whenever the next `fwd5` would pass 0.013–0.015, and backing up 2 to 40 steps of `back5`
//! or `back15` each time, still ends 0.5–3.5 m short of the destination after 40 turn-backs.
//! So the best-first search on `paper` ends at its budget without a plan; there the planner
//! runs in its turn-back regime instead ([`Planner`]: the turn-back planner with the fast
//! finish on the sampled search's excursion rule).
//!
//! In SLAM the same excursion lowers `p` at the destination by about 11 % with the standard
//! filter and with the ideal EKF (Jacobians at the true state, [`crate::ekf::Jacobians::Ideal`]),
//! and by 5.4 % with first estimates, whose numbers are the prediction's. With a noise-free
//! truth all three filters are the prediction; the realised trajectory's noise is what makes
//! the loop pay, and a noise-free prediction along the nominal path cannot see it.
//!
//! Sampled futures do see it: a [`crate::mission::Continuation`] resumes the closed loop from a
//! filter with fresh motion and sensor noise (the truth starting at the estimate), and over 8
//! seeds it gives the same excursion's gain as SLAM, about 11 % (`tests/it/plan_excursion.rs`).
//! Resetting the mean to the nominal path after every sampled action, which would keep the
//! dominance exact, breaks it: the filter's landmark estimates have moved with the innovations,
//! and the reset makes it over-confident (p at the destination 0.007 instead of 0.017).
//!
//! # An open-loop plan where the search has none: [`sampled`]
//!
//! [`SearchMode::Sampled`] plans over the excursion rule's macro-actions in sampled futures:
//! each rule of the grid runs in lockstep on the particles (every particle takes the same
//! action; the most cautious decides), and the fastest rule with which every particle reaches
//! within `δ` gives the plan, labelled [`PlanOutcome::Sampled`] with its gap to the proved
//! lower bound. [`sampled::SearchChoice::Auto`] picks it where the slowest forward action driven
//! all the way is predicted to pass `δ − margin`.
//!
//! # A rule where the search has no plan: [`excursion`]
//!
//! The excursion rule drives slowly on new ground and fast over ground already driven, turns
//! back when the filter's own one-step prediction would pass `δ − margin`, and backs up until
//! `p` is down to a fraction of `δ`. The reproduction sweeps a grid of such rules on its
//! training seeds and runs the best on the evaluation seeds beside the other controllers.
//!
//! A lookahead over such macro-actions in sampled continuations, with the DP law's value as
//! the cost-to-go, did worse than the DP law alone: the p-only model's value function is not
//! the SLAM's cost-to-go.

pub mod controller;
pub mod dominance;
pub mod excursion;
pub mod margin;
pub mod predict;
pub mod realise;
pub mod sampled;
pub mod search;
mod settings;
pub mod turn_back;

pub use controller::{FALLBACK, Planner, PlannerStats};
pub use predict::{
    PlanState, Prepared, PriorMap, Recursion, action_ticks, detect, nominal_pose, predict_sequence,
    predicted_scan, scan_every,
};
pub use realise::{Realisation, realise};
pub use search::{
    D_QUANTUM_M, IncumbentSource, Plan, PlanError, PlanOptions, PlanOutcome, PlanReport,
    PlannedStep, SearchCounters, plan,
};
pub use settings::{D_REACHED_M, DEFAULT_MARGIN, SearchMode};
