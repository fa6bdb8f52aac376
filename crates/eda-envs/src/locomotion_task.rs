//! The three locomotion tasks and their constants, each read from Gymnasium 1.4.0's
//! `envs/mujoco/{hopper,half_cheetah,walker2d}_v5.py` (defaults of their constructors).

use std::fmt;
use std::str::FromStr;

use crate::{EnvError, ReferenceReturns};

/// Gymnasium's `max_episode_steps` for the three v5 tasks: the episode is truncated (not
/// terminated) after this many steps.
pub const EPISODE_LIMIT: usize = 1000;

/// How `reset` perturbs the initial state (`scale` = `reset_noise_scale`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ResetNoise {
    /// qpos and qvel both `+ U(-scale, scale)` (Hopper, Walker2d).
    Uniform {
        /// The noise scale.
        scale: f64,
    },
    /// qpos `+ U(-scale, scale)`, qvel `+ scale N(0, 1)` (HalfCheetah).
    UniformPositionNormalVelocity {
        /// The noise scale.
        scale: f64,
    },
}

/// Hopper-v5, HalfCheetah-v5 or Walker2d-v5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LocomotionTask {
    /// Hopper-v5: |S| = 11, |A| = 3.
    Hopper,
    /// HalfCheetah-v5: |S| = 17, |A| = 6.
    HalfCheetah,
    /// Walker2d-v5: |S| = 17, |A| = 6.
    Walker2d,
}

/// Health conditions of the tasks that can fall (`z, angle = qpos[1:3]`, open intervals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HealthyRanges {
    /// Range of the torso height z.
    pub z: (f64, f64),
    /// Range of the torso angle.
    pub angle: (f64, f64),
    /// Range of every entry of `concat(qpos, qvel)[2:]` (Hopper only).
    pub state: Option<(f64, f64)>,
}

impl LocomotionTask {
    /// All three, in table order.
    pub const ALL: [LocomotionTask; 3] = [LocomotionTask::Hopper, LocomotionTask::HalfCheetah, LocomotionTask::Walker2d];

    /// The lower-case name used in configs and dataset names.
    pub fn name(self) -> &'static str {
        match self {
            LocomotionTask::Hopper => "hopper",
            LocomotionTask::HalfCheetah => "halfcheetah",
            LocomotionTask::Walker2d => "walker2d",
        }
    }

    /// Gymnasium's id.
    pub fn gymnasium_id(self) -> &'static str {
        match self {
            LocomotionTask::Hopper => "Hopper-v5",
            LocomotionTask::HalfCheetah => "HalfCheetah-v5",
            LocomotionTask::Walker2d => "Walker2d-v5",
        }
    }

    /// The model file in Gymnasium's `envs/mujoco/assets`.
    pub fn model_file(self) -> &'static str {
        match self {
            LocomotionTask::Hopper => "hopper.xml",
            LocomotionTask::HalfCheetah => "half_cheetah.xml",
            LocomotionTask::Walker2d => "walker2d_v5.xml",
        }
    }

    /// Physics steps per environment step.
    pub fn frame_skip(self) -> usize {
        match self {
            LocomotionTask::HalfCheetah => 5,
            LocomotionTask::Hopper | LocomotionTask::Walker2d => 4,
        }
    }

    /// `forward_reward_weight`.
    pub fn forward_reward_weight(self) -> f64 {
        1.0
    }

    /// `ctrl_cost_weight`.
    pub fn ctrl_cost_weight(self) -> f64 {
        match self {
            LocomotionTask::HalfCheetah => 0.1,
            LocomotionTask::Hopper | LocomotionTask::Walker2d => 1e-3,
        }
    }

    /// `healthy_reward`, paid on every healthy step (0 for HalfCheetah, which cannot fall).
    pub fn healthy_reward(self) -> f64 {
        match self {
            LocomotionTask::HalfCheetah => 0.0,
            LocomotionTask::Hopper | LocomotionTask::Walker2d => 1.0,
        }
    }

    /// The health conditions; `None` for HalfCheetah (it never terminates).
    pub fn healthy_ranges(self) -> Option<HealthyRanges> {
        match self {
            LocomotionTask::Hopper => Some(HealthyRanges { z: (0.7, f64::INFINITY), angle: (-0.2, 0.2), state: Some((-100.0, 100.0)) }),
            LocomotionTask::Walker2d => Some(HealthyRanges { z: (0.8, 2.0), angle: (-1.0, 1.0), state: None }),
            LocomotionTask::HalfCheetah => None,
        }
    }

    /// The reset perturbation.
    pub fn reset_noise(self) -> ResetNoise {
        match self {
            LocomotionTask::HalfCheetah => ResetNoise::UniformPositionNormalVelocity { scale: 0.1 },
            LocomotionTask::Hopper | LocomotionTask::Walker2d => ResetNoise::Uniform { scale: 5e-3 },
        }
    }

    /// The observation clips qvel to `[-10, 10]` (Hopper, Walker2d; not HalfCheetah).
    pub fn velocity_clip(self) -> Option<f64> {
        match self {
            LocomotionTask::HalfCheetah => None,
            LocomotionTask::Hopper | LocomotionTask::Walker2d => Some(10.0),
        }
    }

    /// |S|: qpos without the x coordinate, then qvel.
    pub fn observation_dim(self) -> usize {
        match self {
            LocomotionTask::Hopper => 11,
            LocomotionTask::HalfCheetah | LocomotionTask::Walker2d => 17,
        }
    }

    /// |A| (one motor per actuated joint).
    pub fn action_dim(self) -> usize {
        match self {
            LocomotionTask::Hopper => 3,
            LocomotionTask::HalfCheetah | LocomotionTask::Walker2d => 6,
        }
    }

    /// D4RL's reference returns (LOCOMOTION.md).
    pub fn reference_returns(self) -> ReferenceReturns {
        match self {
            LocomotionTask::Hopper => ReferenceReturns { random: -20.272305, expert: 3234.3 },
            LocomotionTask::HalfCheetah => ReferenceReturns { random: -280.178953, expert: 12135.0 },
            LocomotionTask::Walker2d => ReferenceReturns { random: 1.629008, expert: 4592.3 },
        }
    }
}

impl fmt::Display for LocomotionTask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LocomotionTask {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self, EnvError> {
        Self::ALL.into_iter().find(|t| t.name() == s || t.gymnasium_id() == s).ok_or_else(|| EnvError::UnknownTask { name: s.into() })
    }
}
