//! DPM-Solver in its data-prediction form (DPM-Solver++), singlestep, orders 1 to 3.
//!
//! The solver only needs `eps_theta` ([`NoisePredictor`]); it turns it into the data
//! prediction `x0 = (a_t - sigma_t eps) / alpha_t` and integrates the diffusion ODE in the
//! log-SNR `lambda` from `t = 1` to `t_end`. A budget of `steps` model evaluations is split into
//! outer steps as in the reference implementation: order 2 with 15 evaluations is seven
//! second-order steps and one first-order step.

use burn::tensor::{Device, Tensor};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::action_box::clip_to_box;
use crate::noise_predictor::NoisePredictor;
use crate::noising::standard_normal;
use crate::schedule::VpSchedule;
use crate::ModelError;

/// How the outer time points are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepSpacing {
    /// Uniform in `t` (the reference configuration).
    TimeUniform,
    /// Uniform in the log-SNR `lambda`.
    LogSnr,
}

/// Solver settings; the defaults are METHOD.md's reference configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DpmSolverConfig {
    /// Order of the singlestep solver, 1 to 3.
    pub order: usize,
    /// Number of model evaluations.
    pub steps: usize,
    /// Spacing of the outer time points.
    pub spacing: StepSpacing,
    /// The final time (no denoising step after it).
    pub t_end: f64,
    /// Clip the final actions to `[low, high]` per dimension (None: no clipping, as on toys).
    pub clip: Option<(Vec<f32>, Vec<f32>)>,
}

impl Default for DpmSolverConfig {
    fn default() -> Self {
        Self { order: 2, steps: 15, spacing: StepSpacing::TimeUniform, t_end: 1e-3, clip: None }
    }
}

/// Rows per piece of `DpmSolver::solve_in_chunks`: 512 rows of the 1024-wide inner layer
/// are 2 MB, and at 4096 rows it timed best of 128, 256, 512 and 1024 on two cores.
const CHUNK_ROWS: usize = 512;

/// The solver: a config plus the schedule its models were trained under.
#[derive(Debug, Clone)]
pub struct DpmSolver {
    config: DpmSolverConfig,
    schedule: VpSchedule,
}

impl DpmSolver {
    /// Checks the config and builds the solver.
    pub fn new(config: DpmSolverConfig, schedule: VpSchedule) -> Result<Self, ModelError> {
        let bad = |field: &str, why: String| Err(ModelError::Config { field: field.into(), why });
        if !(1..=3).contains(&config.order) {
            return bad("order", format!("{} is not 1, 2 or 3", config.order));
        }
        if config.steps == 0 {
            return bad("steps", "must be at least 1".into());
        }
        if !(config.t_end > 0.0 && config.t_end < 1.0) {
            return bad("t_end", format!("{} is not in (0, 1)", config.t_end));
        }
        if let Some((low, high)) = &config.clip {
            if low.len() != high.len() || low.iter().zip(high).any(|(l, h)| !(l <= h)) {
                return bad("clip", "low and high must have equal lengths and low <= high".into());
            }
        }
        Ok(Self { config, schedule })
    }

    /// The settings.
    pub fn config(&self) -> &DpmSolverConfig {
        &self.config
    }

    /// The orders of the outer steps for the evaluation budget (the reference split).
    pub fn step_orders(&self) -> Vec<usize> {
        let steps = self.config.steps;
        match self.config.order {
            1 => vec![1; steps],
            2 if steps % 2 == 0 => vec![2; steps / 2],
            2 => [vec![2; steps / 2], vec![1]].concat(),
            _ => match steps % 3 {
                0 if steps >= 3 => [vec![3; steps / 3 - 1], vec![2, 1]].concat(),
                1 => [vec![3; steps / 3], vec![1]].concat(),
                _ => [vec![3; steps / 3], vec![2]].concat(),
            },
        }
    }

    /// The outer time points, from 1 down to `t_end`, one more than the number of outer steps.
    pub fn time_points(&self, outer_steps: usize) -> Vec<f64> {
        let (t0, t1) = (1.0, self.config.t_end);
        match self.config.spacing {
            StepSpacing::TimeUniform => {
                (0..=outer_steps).map(|i| t0 + (t1 - t0) * i as f64 / outer_steps as f64).collect()
            }
            StepSpacing::LogSnr => {
                let (l0, l1) = (self.schedule.lambda(t0), self.schedule.lambda(t1));
                (0..=outer_steps)
                    .map(|i| self.schedule.t_of_lambda(l0 + (l1 - l0) * i as f64 / outer_steps as f64))
                    .collect()
            }
        }
    }

    /// Draws `per_state` actions for each row of `states` (`[B, |S|]`, or `None` and `batch`
    /// rows for a state-free model). Returns `[B * per_state, |A|]`, rows grouped by state.
    /// Solved in pieces ([`DpmSolver::solve_in_chunks`]).
    pub fn sample(
        &self,
        model: &impl NoisePredictor,
        states: Option<Tensor<2>>,
        batch: usize,
        per_state: usize,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Tensor<2>, ModelError> {
        let action_dim = model.action_dim();
        let states = match (states, model.state_dim()) {
            (None, 0) => None,
            (Some(s), d) if d > 0 => {
                let dims = s.dims();
                if dims[1] != d || dims[0] != batch {
                    return Err(ModelError::Shape {
                        what: "states".into(),
                        expected: format!("[{batch}, {d}]"),
                        got: dims.to_vec(),
                    });
                }
                // Repeat each state `per_state` times, keeping rows grouped by state.
                Some(s.unsqueeze_dim::<3>(1).repeat_dim(1, per_state).reshape([batch * per_state, d]))
            }
            (_, d) => {
                return Err(ModelError::Shape {
                    what: "states".into(),
                    expected: if d == 0 { "none (state-free model)".into() } else { format!("[{batch}, {d}]") },
                    got: vec![],
                })
            }
        };
        if let Some((low, _)) = &self.config.clip {
            if low.len() != action_dim {
                return Err(ModelError::Shape {
                    what: "sampler.clip".into(),
                    expected: format!("{action_dim} bounds"),
                    got: vec![low.len()],
                });
            }
        }
        let x = standard_normal(batch * per_state, action_dim, rng, device);
        Ok(self.sample_from_noise(model, x, states))
    }

    /// The samples that the noise `x` (`[B, |A|]`, at `t = 1`) solves to, clipped as the config
    /// says: [`DpmSolver::sample`] with the caller's noise (for noise shared across rows).
    pub fn sample_from_noise(&self, model: &impl NoisePredictor, x: Tensor<2>, states: Option<Tensor<2>>) -> Tensor<2> {
        let x = self.solve_in_chunks(model, x, states);
        match &self.config.clip {
            Some((low, high)) => clip_to_box(x, low, high),
            None => x,
        }
    }

    /// [`DpmSolver::solve`] on pieces of 512 rows, in parallel on the current rayon
    /// pool. Every row's trajectory depends on that row alone and a GEMM's rows do not depend on
    /// the other rows, so the result is `solve`'s bit for bit (tested); a piece's activations
    /// stay in cache and a lone run uses both cores (issue 26: 2.2x on two cores at 4096 rows).
    pub fn solve_in_chunks(&self, model: &impl NoisePredictor, x: Tensor<2>, states: Option<Tensor<2>>) -> Tensor<2> {
        use rayon::prelude::*;
        let [rows, action_dim] = x.dims();
        if rows <= CHUNK_ROWS {
            return self.solve(model, x, states);
        }
        let pieces: Vec<(Tensor<2>, Option<Tensor<2>>)> = (0..rows)
            .step_by(CHUNK_ROWS)
            .map(|start| {
                let range = start..(start + CHUNK_ROWS).min(rows);
                let s = states.as_ref().map(|s| s.clone().slice([range.clone(), 0..s.dims()[1]]));
                (x.clone().slice([range, 0..action_dim]), s)
            })
            .collect();
        let solved: Vec<Tensor<2>> = pieces.into_par_iter().map(|(x, s)| self.solve(model, x, s)).collect();
        Tensor::cat(solved, 0)
    }

    /// Integrates from `x` at `t = 1` to `t_end`.
    pub fn solve(&self, model: &impl NoisePredictor, mut x: Tensor<2>, states: Option<Tensor<2>>) -> Tensor<2> {
        let orders = self.step_orders();
        let times = self.time_points(orders.len());
        for (i, &order) in orders.iter().enumerate() {
            let (s, t) = (times[i], times[i + 1]);
            x = match order {
                1 => self.first_order(model, x, &states, s, t),
                2 => self.second_order(model, x, &states, s, t),
                _ => self.third_order(model, x, &states, s, t),
            };
        }
        x
    }

    /// `x0 = (a_t - sigma_t eps_theta) / alpha_t`.
    fn data_prediction(&self, model: &impl NoisePredictor, x: Tensor<2>, states: &Option<Tensor<2>>, t: f64) -> Tensor<2> {
        let (alpha, sigma) = (self.schedule.alpha(t), self.schedule.sigma(t));
        let eps = model.predict_noise(x.clone(), states.clone(), t);
        (x - eps * sigma) * (1.0 / alpha)
    }

    /// The intermediate time whose log-SNR is a fraction `r` of the way from `s` to `t`.
    fn between(&self, s: f64, t: f64, r: f64) -> f64 {
        let (ls, lt) = (self.schedule.lambda(s), self.schedule.lambda(t));
        self.schedule.t_of_lambda(ls + r * (lt - ls))
    }

    /// `x_t = (sigma_t / sigma_s) x - alpha_t (e^{-h} - 1) x0_s`, from a given `x0_s`.
    fn ddim(&self, x: Tensor<2>, x0: Tensor<2>, s: f64, t: f64) -> Tensor<2> {
        let sch = &self.schedule;
        let h = sch.lambda(t) - sch.lambda(s);
        x * (sch.sigma(t) / sch.sigma(s)) - x0 * (sch.alpha(t) * (-h).exp_m1())
    }

    fn first_order(&self, model: &impl NoisePredictor, x: Tensor<2>, states: &Option<Tensor<2>>, s: f64, t: f64) -> Tensor<2> {
        let x0_s = self.data_prediction(model, x.clone(), states, s);
        self.ddim(x, x0_s, s, t)
    }

    /// DPM-Solver++(2S) with `r1 = 1/2`.
    fn second_order(&self, model: &impl NoisePredictor, x: Tensor<2>, states: &Option<Tensor<2>>, s: f64, t: f64) -> Tensor<2> {
        let sch = &self.schedule;
        let r1 = 0.5;
        let s1 = self.between(s, t, r1);
        let h = sch.lambda(t) - sch.lambda(s);
        let x0_s = self.data_prediction(model, x.clone(), states, s);
        let x_s1 = self.ddim(x.clone(), x0_s.clone(), s, s1);
        let x0_s1 = self.data_prediction(model, x_s1, states, s1);
        let phi_1 = (-h).exp_m1();
        self.ddim(x, x0_s.clone(), s, t) - (x0_s1 - x0_s) * (0.5 / r1 * sch.alpha(t) * phi_1)
    }

    /// DPM-Solver++(3S) with `r1 = 1/3`, `r2 = 2/3`.
    fn third_order(&self, model: &impl NoisePredictor, x: Tensor<2>, states: &Option<Tensor<2>>, s: f64, t: f64) -> Tensor<2> {
        let sch = &self.schedule;
        let (r1, r2) = (1.0 / 3.0, 2.0 / 3.0);
        let (s1, s2) = (self.between(s, t, r1), self.between(s, t, r2));
        let h = sch.lambda(t) - sch.lambda(s);
        let phi_1 = (-h).exp_m1();
        let phi_2 = phi_1 / h + 1.0;
        let phi_22 = (-r2 * h).exp_m1() / (r2 * h) + 1.0;
        let x0_s = self.data_prediction(model, x.clone(), states, s);
        let x_s1 = self.ddim(x.clone(), x0_s.clone(), s, s1);
        let x0_s1 = self.data_prediction(model, x_s1, states, s1);
        let x_s2 = self.ddim(x.clone(), x0_s.clone(), s, s2) + (x0_s1 - x0_s.clone()) * (r2 / r1 * sch.alpha(s2) * phi_22);
        let x0_s2 = self.data_prediction(model, x_s2, states, s2);
        self.ddim(x, x0_s.clone(), s, t) + (x0_s2 - x0_s) * (sch.alpha(t) * phi_2 / r2)
    }
}
