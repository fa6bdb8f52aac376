//! The six 2D bandit tasks of TOY.md: behavior generators that return each point with its
//! energy. Constants follow TOY.md exactly; equally spaced constructions (moons, rings) are
//! shuffled so that any prefix of a draw is itself a fair sample.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use rand::seq::SliceRandom;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::DataError;

/// One of the 2D bandit tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ToyTask {
    /// Swiss roll (noise 1.0, scaled by 1/5); energy `(x^2 + y^2) / 9`.
    Swissroll,
    /// Eight Gaussians on a circle; energy `index / 7`.
    #[serde(rename = "8gaussians")]
    EightGaussians,
    /// Two moons; energy 1 on the lower moon.
    Moons,
    /// Four concentric rings with energies 0.667, 0.333, 1, 0 from the outside in.
    Rings,
    /// A 4x2 checkerboard; energy 1 on half of its columns.
    Checkerboard,
    /// Two spirals; energy `clip(1 - m / 10, 0, 1)` along the arm parameter `m`.
    #[serde(rename = "2spirals")]
    TwoSpirals,
}

/// Points `[n, 2]` (row-major) with one energy per point.
#[derive(Debug, Clone, PartialEq)]
pub struct ToySamples {
    /// `x0, y0, x1, y1, ...`.
    pub points: Vec<f32>,
    /// The energy of each point, in the same order.
    pub energies: Vec<f32>,
}

impl ToySamples {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.energies.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.energies.is_empty()
    }

    /// The `i`-th point.
    pub fn point(&self, i: usize) -> [f32; 2] {
        [self.points[2 * i], self.points[2 * i + 1]]
    }

    /// The mean energy.
    pub fn mean_energy(&self) -> f64 {
        self.energies.iter().map(|&e| e as f64).sum::<f64>() / self.len() as f64
    }

    /// The draw as a bandit dataset: one-step episodes with a constant one-value observation
    /// (TOY.md: "use an empty or constant state"), the energy as reward, every step terminal.
    pub fn to_transitions(&self, task: ToyTask, seed: u64) -> Result<crate::Transitions, DataError> {
        let n = self.len();
        let meta = crate::TransitionsMeta { environment: format!("toy/{task}"), source: "generator".into(), seed, observation_dim: 1, action_dim: 2 };
        let columns = crate::TransitionColumns {
            observations: vec![0.0; n],
            actions: self.points.clone(),
            next_observations: vec![0.0; n],
            rewards: self.energies.clone(),
            terminals: vec![true; n],
            timeouts: vec![false; n],
            episode_ids: (0..n as u64).collect(),
        };
        crate::Transitions::new(meta, columns, &format!("toy/{task} draw"))
    }

    pub(crate) fn with_capacity(n: usize) -> Self {
        Self { points: Vec::with_capacity(2 * n), energies: Vec::with_capacity(n) }
    }

    fn push(&mut self, point: [f64; 2], energy: f64) {
        self.points.push(point[0] as f32);
        self.points.push(point[1] as f32);
        self.energies.push(energy as f32);
    }

    fn shuffle(&mut self, rng: &mut impl Rng) {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.shuffle(rng);
        let old = std::mem::replace(self, Self::with_capacity(order.len()));
        for i in order {
            let p = old.point(i);
            self.push([p[0] as f64, p[1] as f64], old.energies[i] as f64);
        }
    }
}

impl ToyTask {
    /// All six tasks in TOY.md's order.
    pub const ALL: [ToyTask; 6] = [
        ToyTask::Swissroll,
        ToyTask::EightGaussians,
        ToyTask::Moons,
        ToyTask::Rings,
        ToyTask::Checkerboard,
        ToyTask::TwoSpirals,
    ];

    /// The task's name as written in configs and results.
    pub fn name(self) -> &'static str {
        match self {
            ToyTask::Swissroll => "swissroll",
            ToyTask::EightGaussians => "8gaussians",
            ToyTask::Moons => "moons",
            ToyTask::Rings => "rings",
            ToyTask::Checkerboard => "checkerboard",
            ToyTask::TwoSpirals => "2spirals",
        }
    }

    /// Draws `n` behavior samples with their energies.
    pub fn sample(self, n: usize, rng: &mut impl Rng) -> ToySamples {
        match self {
            ToyTask::Swissroll => swissroll(n, rng),
            ToyTask::EightGaussians => eight_gaussians(n, rng),
            ToyTask::Moons => moons(n, rng),
            ToyTask::Rings => rings(n, rng),
            ToyTask::Checkerboard => checkerboard(n, rng),
            ToyTask::TwoSpirals => two_spirals(n, rng),
        }
    }
}

impl fmt::Display for ToyTask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ToyTask {
    type Err = DataError;

    fn from_str(s: &str) -> Result<Self, DataError> {
        ToyTask::ALL.into_iter().find(|task| task.name() == s).ok_or_else(|| DataError::UnknownTask {
            name: s.to_string(),
            known: ToyTask::ALL.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
        })
    }
}

fn normal(rng: &mut impl Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// scikit-learn's `make_swiss_roll(noise=1.0)`, coordinates 0 and 2, divided by 5.
fn swissroll(n: usize, rng: &mut impl Rng) -> ToySamples {
    let mut out = ToySamples::with_capacity(n);
    for _ in 0..n {
        let t = 1.5 * PI * (1.0 + 2.0 * rng.random::<f64>());
        let x = (t * t.cos() + normal(rng)) / 5.0;
        let y = (t * t.sin() + normal(rng)) / 5.0;
        out.push([x, y], (x * x + y * y) / 9.0);
    }
    out
}

/// The center of 8gaussians component `index`, before scaling: counter-clockwise from (0, 1).
pub fn eight_gaussians_center(index: usize) -> [f64; 2] {
    let angle = PI / 2.0 + index as f64 * PI / 4.0;
    [angle.cos(), angle.sin()]
}

fn eight_gaussians(n: usize, rng: &mut impl Rng) -> ToySamples {
    let mut out = ToySamples::with_capacity(n);
    for _ in 0..n {
        let index = rng.random_range(0..8);
        let c = eight_gaussians_center(index);
        let x = (4.0 * c[0] + 0.5 * normal(rng)) / 1.414;
        let y = (4.0 * c[1] + 0.5 * normal(rng)) / 1.414;
        out.push([x, y], index as f64 / 7.0);
    }
    out
}

/// `linspace(0, end, count)` with or without its end point, as numpy.
fn linspace(end: f64, count: usize, endpoint: bool) -> impl Iterator<Item = f64> {
    let intervals = if endpoint { count.saturating_sub(1).max(1) } else { count.max(1) };
    (0..count).map(move |i| end * i as f64 / intervals as f64)
}

/// scikit-learn's `make_moons(noise=0.1)` (upper moon gets `n / 2` points), then `2p + (-1, -0.2)`.
fn moons(n: usize, rng: &mut impl Rng) -> ToySamples {
    let upper = n / 2;
    let mut out = ToySamples::with_capacity(n);
    for theta in linspace(PI, upper, true) {
        let p = [theta.cos() + 0.1 * normal(rng), theta.sin() + 0.1 * normal(rng)];
        out.push([2.0 * p[0] - 1.0, 2.0 * p[1] - 0.2], 0.0);
    }
    for theta in linspace(PI, n - upper, true) {
        let p = [1.0 - theta.cos() + 0.1 * normal(rng), 0.5 - theta.sin() + 0.1 * normal(rng)];
        out.push([2.0 * p[0] - 1.0, 2.0 * p[1] - 0.2], 1.0);
    }
    out.shuffle(rng);
    out
}

/// The energy of a rings point by its squared radius before noise.
fn rings_energy(r2: f64) -> f64 {
    if r2 >= 8.5 {
        0.667
    } else if r2 >= 5.0 {
        0.333
    } else if r2 >= 2.0 {
        1.0
    } else {
        0.0
    }
}

/// Four circles of `n / 4` points (the innermost takes the remainder), times 3, plus noise.
fn rings(n: usize, rng: &mut impl Rng) -> ToySamples {
    let quarter = n / 4;
    let counts = [quarter, quarter, quarter, n - 3 * quarter];
    let mut out = ToySamples::with_capacity(n);
    for (radius, count) in [1.0, 0.75, 0.5, 0.25].into_iter().zip(counts) {
        for angle in linspace(2.0 * PI, count, false) {
            let p = [3.0 * radius * angle.cos(), 3.0 * radius * angle.sin()];
            let energy = rings_energy(p[0] * p[0] + p[1] * p[1]);
            out.push([p[0] + 0.08 * normal(rng), p[1] + 0.08 * normal(rng)], energy);
        }
    }
    out.shuffle(rng);
    out
}

fn checkerboard(n: usize, rng: &mut impl Rng) -> ToySamples {
    let mut out = ToySamples::with_capacity(n);
    for _ in 0..n {
        let x1 = 4.0 * rng.random::<f64>() - 2.0;
        let coin = if rng.random::<bool>() { 2.0 } else { 0.0 };
        let x2 = rng.random::<f64>() - coin + x1.floor().rem_euclid(2.0);
        let x = 2.0 * x1;
        let energy = if (x > 0.0 && x <= 2.0) || x <= -2.0 { 1.0 } else { 0.0 };
        out.push([x, 2.0 * x2], energy);
    }
    out
}

/// Arm 1 takes `n - n / 2` points, arm 2 (arm 1 negated, before the noise) the rest.
fn two_spirals(n: usize, rng: &mut impl Rng) -> ToySamples {
    let mut out = ToySamples::with_capacity(n);
    for i in 0..n {
        let m = rng.random::<f64>().sqrt() * 540.0 * (2.0 * PI) / 360.0;
        let sign = if i < n - n / 2 { 1.0 } else { -1.0 };
        let x = sign * (-m.cos() * m + 0.5 * rng.random::<f64>()) / 3.0 + 0.1 * normal(rng);
        let y = sign * (m.sin() * m + 0.5 * rng.random::<f64>()) / 3.0 + 0.1 * normal(rng);
        out.push([x, y], (1.0 - m / 10.0).clamp(0.0, 1.0));
    }
    out.shuffle(rng);
    out
}
