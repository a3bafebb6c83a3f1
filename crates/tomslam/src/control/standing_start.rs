//! The standing start: turns on the spot before the first drive, then an inner controller.

use super::{ControlError, Controller, DecisionContext, LegStart};
use crate::action::Action;

/// A *standing start*: turn on the spot `rotations` times before the first drive, then hand
/// every decision to the inner controller (a DP law, say).
///
/// Standing at the start, whose pose is known exactly, a filter that fuses every scan maps
/// the first beacons while it turns (a 36 s rotation at a 0.3 s scan period is 120 scans) far
/// better than one pass does; `p` then grows much more slowly for the rest of the corridor,
/// and the covariance planner finds this manoeuvre on its own. A p-only model cannot: a
/// rotation leaves `p` where it is, so no DP on it plans one. This wrapper adds it in front of
/// such a law, which then acts on the slower growth through its feedback on `p`. Behind a
/// viewpoint gate without its turn rule ([`crate::ekf::gate`], as on `paper`) a turn on the
/// spot fuses only the beacons it brings into view, and the standing start does not pay.
pub struct StandingStart {
    inner: Box<dyn Controller>,
    rotate: usize,
    rotations: usize,
    done: usize,
    /// Whether the last step was the inner controller's.
    inner_decides: bool,
}

impl StandingStart {
    /// Turns `rotations` times with the first rotation of `actions`, then runs `inner`.
    ///
    /// # Errors
    /// [`ControlError::UnknownAction`] when `actions` holds no rotation.
    pub fn new(
        inner: Box<dyn Controller>,
        actions: &[Action],
        rotations: usize,
    ) -> Result<Self, ControlError> {
        Ok(Self::with_rotation(
            inner,
            Self::rotation_of(actions)?,
            rotations,
        ))
    }

    /// Turns `rotations` times with action `rotate` (an index into the scenario's actions,
    /// from [`Self::rotation_of`]), then runs `inner`.
    pub fn with_rotation(inner: Box<dyn Controller>, rotate: usize, rotations: usize) -> Self {
        Self {
            inner,
            rotate,
            rotations,
            done: 0,
            inner_decides: false,
        }
    }

    /// The index of the first rotation of `actions`, the one a standing start turns with.
    ///
    /// # Errors
    /// [`ControlError::UnknownAction`] when `actions` holds no rotation.
    pub fn rotation_of(actions: &[Action]) -> Result<usize, ControlError> {
        actions
            .iter()
            .position(Action::is_rotation)
            .ok_or_else(|| ControlError::UnknownAction {
                name: "a rotation for the standing start".to_owned(),
                known: actions
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

impl Controller for StandingStart {
    fn name(&self) -> String {
        format!(
            "{}, after {} rotations at the start",
            self.inner.name(),
            self.rotations
        )
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        self.inner_decides = self.done == self.rotations;
        if !self.inner_decides {
            self.done += 1;
            return Ok(self.rotate);
        }
        self.inner.choose(ctx)
    }

    /// The inner controller's note, once it decides.
    fn decided_by(&self) -> Option<&str> {
        self.inner_decides
            .then(|| self.inner.decided_by())
            .flatten()
    }

    fn reset(&mut self) {
        self.done = 0;
        self.inner_decides = false;
        self.inner.reset();
    }

    /// The turns are made at the mission's start only.
    fn start_leg(&mut self, leg: &LegStart) {
        self.inner.start_leg(leg);
    }
}
