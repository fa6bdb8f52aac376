//! One locomotion environment on MuJoCo, step for step as Gymnasium's v5 classes
//! (`MujocoEnv.step`, `_get_obs`, `_get_rew`, `is_healthy`, `reset_model`).

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::model_files::model_path;
use crate::{EnvError, LocomotionTask, ResetNoise, EPISODE_LIMIT};

/// Gymnasium's `info` reward terms of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardTerms {
    /// `forward_reward_weight * x_velocity`.
    pub forward: f64,
    /// `-ctrl_cost_weight * sum(action^2)` (computed in f32, as NumPy does for f32 actions).
    pub ctrl: f64,
    /// `healthy_reward` if healthy, else 0 (always 0 for HalfCheetah).
    pub survive: f64,
    /// `qpos[0]` after the step.
    pub x_position: f64,
    /// `(x_after - x_before) / dt`.
    pub x_velocity: f64,
}

/// What one step returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The observation after the step.
    pub observation: Vec<f64>,
    /// `forward + survive + ctrl`.
    pub reward: f64,
    /// The agent fell (unhealthy): no bootstrapping from here.
    pub terminated: bool,
    /// The 1000-step limit was reached (not a terminal state).
    pub truncated: bool,
    /// The reward terms.
    pub info: RewardTerms,
}

/// Hopper-v5, HalfCheetah-v5 or Walker2d-v5 on MuJoCo.
pub struct LocomotionEnv {
    task: LocomotionTask,
    data: MjData<Arc<MjModel>>,
    init_qpos: Vec<f64>,
    init_qvel: Vec<f64>,
    dt: f64,
    action_low: Vec<f32>,
    action_high: Vec<f32>,
    steps: usize,
    done: bool,
}

impl LocomotionEnv {
    /// Loads `task`'s model file (see [`crate::model_path`]).
    pub fn new(task: LocomotionTask) -> Result<Self, EnvError> {
        Ok(Self::with_model(task, load_model(task)?))
    }

    /// An environment on an already loaded model (shared by the environments of an evaluator).
    pub(crate) fn with_model(task: LocomotionTask, model: Arc<MjModel>) -> Self {
        let dt = model.opt().timestep * task.frame_skip() as f64;
        let (action_low, action_high) = model.actuator_ctrlrange().iter().map(|r| (r[0] as f32, r[1] as f32)).unzip();
        let data = MjData::new(model);
        let init_qpos = data.qpos().to_vec();
        let init_qvel = data.qvel().to_vec();
        Self { task, data, init_qpos, init_qvel, dt, action_low, action_high, steps: 0, done: true }
    }

    /// The task.
    pub fn task(&self) -> LocomotionTask {
        self.task
    }

    /// Seconds of simulated time per step (`timestep * frame_skip`).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The action box, from the model's actuator control ranges (as Gymnasium's f32 Box).
    pub fn action_box(&self) -> (&[f32], &[f32]) {
        (&self.action_low, &self.action_high)
    }

    /// Generalised positions.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// Generalised velocities.
    pub fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }

    /// Steps taken in the current episode.
    pub fn episode_steps(&self) -> usize {
        self.steps
    }

    /// A new episode: MuJoCo's default state plus the task's reset noise, drawn from `seed`.
    pub fn reset(&mut self, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (scale, normal_velocity) = match self.task.reset_noise() {
            ResetNoise::Uniform { scale } => (scale, false),
            ResetNoise::UniformPositionNormalVelocity { scale } => (scale, true),
        };
        let qpos: Vec<f64> = self.init_qpos.iter().map(|q| q + rng.random_range(-scale..scale)).collect();
        let qvel: Vec<f64> = self
            .init_qvel
            .iter()
            .map(|v| v + if normal_velocity { scale * rng.sample::<f64, _>(StandardNormal) } else { rng.random_range(-scale..scale) })
            .collect();
        self.set_state(&qpos, &qvel).expect("lengths come from the model")
    }

    /// A new episode from the given state (Gymnasium's `mj_resetData` then `set_state`).
    pub fn set_state(&mut self, qpos: &[f64], qvel: &[f64]) -> Result<Vec<f64>, EnvError> {
        if qpos.len() != self.init_qpos.len() || qvel.len() != self.init_qvel.len() {
            return Err(EnvError::Invalid {
                what: format!("{}: state of {} + {} values, the model has nq = {}, nv = {}", self.task, qpos.len(), qvel.len(), self.init_qpos.len(), self.init_qvel.len()),
            });
        }
        self.data.reset();
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward();
        self.steps = 0;
        self.done = false;
        Ok(self.observation())
    }

    /// A new episode from the state an [`observation`](Self::observation) describes, with x
    /// set to 0 (no task's dynamics or reward depends on it). Exact unless the task clipped a
    /// velocity in the observation.
    pub fn set_observation(&mut self, observation: &[f64]) -> Result<Vec<f64>, EnvError> {
        let (nq, nv) = (self.init_qpos.len(), self.init_qvel.len());
        if observation.len() != nq - 1 + nv {
            return Err(EnvError::Invalid { what: format!("{}: an observation of {} values, the task has {}", self.task, observation.len(), nq - 1 + nv) });
        }
        let qpos: Vec<f64> = std::iter::once(0.0).chain(observation[..nq - 1].iter().copied()).collect();
        self.set_state(&qpos, &observation[nq - 1..])
    }

    /// qpos without the x coordinate, then qvel (clipped to +-10 where the task clips).
    pub fn observation(&self) -> Vec<f64> {
        let clip = self.task.velocity_clip();
        let velocity = self.data.qvel().iter().map(|&v| clip.map_or(v, |c| v.clamp(-c, c)));
        self.data.qpos()[1..].iter().copied().chain(velocity).collect()
    }

    fn is_healthy(&self) -> bool {
        let Some(ranges) = self.task.healthy_ranges() else { return true };
        let qpos = self.data.qpos();
        let inside = |x: f64, (lo, hi): (f64, f64)| lo < x && x < hi;
        let state_ok = ranges.state.is_none_or(|range| qpos[2..].iter().chain(self.data.qvel()).all(|&x| inside(x, range)));
        state_ok && inside(qpos[1], ranges.z) && inside(qpos[2], ranges.angle)
    }

    /// One environment step: `frame_skip` physics steps with `ctrl = action`, then Gymnasium's
    /// reward, termination and truncation. The action is not clipped (MuJoCo clamps controls to
    /// the control range; the control cost uses the action as given).
    pub fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let bad = |why: String| Err(EnvError::Action { env: self.task.gymnasium_id().into(), why });
        if self.done {
            return Err(EnvError::Invalid { what: format!("{}: the episode is over; reset before stepping", self.task) });
        }
        if action.len() != self.action_low.len() {
            return bad(format!("{} values, the action space has {}", action.len(), self.action_low.len()));
        }
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return bad(format!("non-finite value {} at index {i}", action[i]));
        }
        let x_before = self.data.qpos()[0];
        for (c, &a) in self.data.ctrl_mut().iter_mut().zip(action) {
            *c = a as f64;
        }
        for _ in 0..self.task.frame_skip() {
            self.data.step();
        }
        // Gymnasium then calls mj_rnePostConstraint, which fills only cacc/cfrc_*: nothing these
        // observations, rewards or later steps read.
        let x_after = self.data.qpos()[0];
        let x_velocity = (x_after - x_before) / self.dt;
        let forward = self.task.forward_reward_weight() * x_velocity;
        let healthy = self.is_healthy();
        let survive = if healthy { self.task.healthy_reward() } else { 0.0 };
        let squares: f32 = action.iter().map(|a| a * a).sum();
        let ctrl = -((self.task.ctrl_cost_weight() as f32 * squares) as f64);
        self.steps += 1;
        let terminated = self.task.healthy_ranges().is_some() && !healthy;
        let truncated = self.steps >= EPISODE_LIMIT;
        self.done = terminated || truncated;
        Ok(Step {
            observation: self.observation(),
            reward: forward + survive + ctrl,
            terminated,
            truncated,
            info: RewardTerms { forward, ctrl, survive, x_position: x_after, x_velocity },
        })
    }
}

/// Loads and shares `task`'s model.
pub(crate) fn load_model(task: LocomotionTask) -> Result<Arc<MjModel>, EnvError> {
    let path = model_path(task)?;
    MjModel::from_xml(&path).map(Arc::new).map_err(|e| EnvError::Model { path, why: format!("MuJoCo cannot load it: {e}") })
}
