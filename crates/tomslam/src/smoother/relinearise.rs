//! The relinearisation rule: relinearising the variables whose steps are over the
//! thresholds and eliminating the chain again.

use super::elimination::Block;
use super::{Smoother, SmootherError};
use crate::geometry::wrap_angle;
use nalgebra::{DVector, Vector2, Vector3};

impl Smoother {
    /// Relinearises every variable and re-solves, until no step exceeds the thresholds or
    /// after [`SmootherConfig::max_iterations`]·10 iterations: a batch Gauss–Newton solve of
    /// the whole problem.
    ///
    /// # Errors
    /// As [`Smoother::update`].
    ///
    /// [`SmootherConfig::max_iterations`]: crate::smoother::SmootherConfig::max_iterations
    pub fn relinearise_all(&mut self) -> Result<(), SmootherError> {
        self.relinearise(true)
    }

    /// The relinearisation rule (see the module documentation); with `all`, every variable
    /// is relinearised from the first keyframe.
    pub(super) fn relinearise(&mut self, all: bool) -> Result<(), SmootherError> {
        let iterations = if all {
            10 * self.config.max_iterations.max(1)
        } else {
            self.config.max_iterations
        };
        for _ in 0..iterations {
            let steps = self.back_substitute()?;
            let over = |d: &Vector3<f64>| {
                d.xy().norm() > self.config.position_threshold_m
                    || d[2].abs() > self.config.heading_threshold_rad
            };
            let any_over = steps.iter().any(over)
                || (0..self.landmarks.len()).any(|j| {
                    Vector2::new(self.delta[3 + 2 * j], self.delta[4 + 2 * j]).norm()
                        > self.config.position_threshold_m
                });
            if !any_over {
                return Ok(());
            }
            let mut start = usize::MAX;
            for (k, d) in steps.iter().enumerate() {
                if all || over(d) {
                    self.keyframes[k].lin += d;
                    self.keyframes[k].lin[2] = wrap_angle(self.keyframes[k].lin[2]);
                    start = start.min(k.saturating_sub(1));
                }
            }
            for j in 0..self.landmarks.len() {
                let d = Vector2::new(self.delta[3 + 2 * j], self.delta[4 + 2 * j]);
                if all || d.norm() > self.config.position_threshold_m {
                    self.landmarks[j].lin += d;
                    start = start.min(self.landmarks[j].first_keyframe);
                }
            }
            self.reeliminate(start)?;
            self.stats.relinearisations += 1;
        }
        Ok(())
    }

    /// Eliminates the chain again from the nearest checkpoint at or before keyframe `start`,
    /// every factor linearised at the current linearisation points, and solves the block.
    fn reeliminate(&mut self, start: usize) -> Result<(), SmootherError> {
        let every = self.config.checkpoint_every.max(1);
        let (c, mut block) = self
            .checkpoints
            .range(..=start)
            .next_back()
            .map_or((0, Block::empty()), |(&c, b)| (c, b.clone()));
        let tip = self.keyframes.len() - 1;
        let zero = DVector::zeros(3 + 2 * self.landmarks.len());
        for k in c..=tip {
            if k != c && k.is_multiple_of(every) {
                self.checkpoints.insert(k, block.clone());
            }
            self.add_factors(k, &mut block, &zero)?;
            if k < tip {
                let conditional = self.eliminate(k, &mut block, &Vector3::zeros())?;
                self.keyframes[k].conditional = Some(conditional);
            }
            self.stats.reeliminated += 1;
        }
        self.block = block;
        self.solve(tip)
    }
}
