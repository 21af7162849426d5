//! K independent learning worlds stepped together inside Rust with rayon (one world per task;
//! results collected in order, so thread count never changes them). A world whose episode ends is
//! reset at once with the next seed of its own sequence (`seed + k + K·episode`), and the step
//! reports the outcome it ended with.

use crate::bridge::{BridgeError, ControlStep, LearningWorld};
use rayon::prelude::*;
use stringnet_math::Vec3;

/// A batch of worlds.
pub struct WorldBatch {
    worlds: Vec<LearningWorld>,
    episodes: Vec<u64>,
    base_seed: u64,
    auto_reset: bool,
}

/// What one batched control step did, per world.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchStep {
    /// Per world: rewards, flags and the outcome of the episode that ended (if any).
    pub steps: Vec<ControlStep>,
}

impl WorldBatch {
    /// `worlds` (at least one, all of one scenario and learner); `auto_reset` restarts an ended
    /// world within the step.
    pub fn new(worlds: Vec<LearningWorld>, auto_reset: bool) -> WorldBatch {
        let episodes = vec![0; worlds.len()];
        WorldBatch { worlds, episodes, base_seed: 0, auto_reset }
    }

    /// Number of worlds K.
    pub fn len(&self) -> usize {
        self.worlds.len()
    }

    /// Whether the batch has no world.
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }

    /// The first world (every world has the same shape).
    pub fn first(&self) -> Option<&LearningWorld> {
        self.worlds.first()
    }

    /// Resets every world; world k gets seed `seed + k`.
    pub fn reset(&mut self, seed: u64) -> Result<(), BridgeError> {
        self.base_seed = seed;
        self.episodes.fill(0);
        let kk = self.worlds.len();
        let seeds: Vec<u64> = (0..kk).map(|k| episode_seed(seed, k, kk, 0)).collect();
        self.worlds.par_iter_mut().zip(seeds).try_for_each(|(w, s)| w.reset(s))
    }

    /// One control step of every world; `actions_mps2` is `K × n_learners` commands.
    pub fn step(&mut self, actions_mps2: &[Vec3]) -> Result<BatchStep, BridgeError> {
        let n = self.worlds.first().map_or(0, LearningWorld::n_learners);
        let auto_reset = self.auto_reset;
        let kk = self.worlds.len();
        let base = self.base_seed;
        let results: Vec<Result<ControlStep, BridgeError>> = self
            .worlds
            .par_iter_mut()
            .zip(self.episodes.par_iter_mut())
            .enumerate()
            .map(|(k, (w, episode))| {
                let start = (k * n).min(actions_mps2.len());
                let end = ((k + 1) * n).min(actions_mps2.len());
                let step = w.step(&actions_mps2[start..end]);
                let ended = step.terminated || step.truncated;
                if ended && auto_reset {
                    *episode += 1;
                    w.reset(episode_seed(base, k, kk, *episode))?;
                }
                Ok(step)
            })
            .collect();
        Ok(BatchStep { steps: results.into_iter().collect::<Result<_, _>>()? })
    }

    /// Observations of every world, `K × n_learners × dim` floats.
    pub fn observe(&mut self, dim: usize, out: &mut [f32]) {
        let n = self.worlds.first().map_or(0, LearningWorld::n_learners);
        out.par_chunks_mut((n * dim).max(1)).zip(self.worlds.par_iter_mut()).for_each(|(o, w)| w.observe(o));
    }

    /// Simulated time [s] of every world.
    pub fn times_s(&self) -> Vec<f64> {
        self.worlds.iter().map(LearningWorld::t_s).collect()
    }
}

/// The seed of world `k` (of `kk`) in its episode number `episode`: `base + k + kk·episode`.
fn episode_seed(base: u64, k: usize, kk: usize, episode: u64) -> u64 {
    base.wrapping_add(k as u64).wrapping_add((kk as u64).wrapping_mul(episode))
}
