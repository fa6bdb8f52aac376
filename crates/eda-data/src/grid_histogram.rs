//! The fixed histogram of TOY.md: 30 x 30 equal bins over `[-4.5, 4.5]^2` plus one bin for
//! everything outside, and the total variation distance between two such histograms.

/// Bins per axis.
pub const GRID_BINS: usize = 30;
/// The grid covers `[-GRID_HALF_WIDTH, GRID_HALF_WIDTH)` on both axes.
pub const GRID_HALF_WIDTH: f64 = 4.5;
/// 900 grid bins and the outside bin (the last one).
pub const HISTOGRAM_BINS: usize = GRID_BINS * GRID_BINS + 1;

/// A normalised histogram on the TOY.md grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridHistogram {
    probabilities: Vec<f64>,
}

/// The bin of a point: row-major over (x, y), or the outside bin.
pub fn grid_bin(point: [f32; 2]) -> usize {
    let width = 2.0 * GRID_HALF_WIDTH / GRID_BINS as f64;
    let cell = |v: f32| ((v as f64 + GRID_HALF_WIDTH) / width).floor();
    let (i, j) = (cell(point[0]), cell(point[1]));
    let inside = |c: f64| (0.0..GRID_BINS as f64).contains(&c);
    if inside(i) && inside(j) { i as usize * GRID_BINS + j as usize } else { HISTOGRAM_BINS - 1 }
}

impl GridHistogram {
    /// The histogram of `points` (`x0, y0, x1, y1, ...`), each with weight 1.
    pub fn from_points(points: &[f32]) -> Self {
        Self::from_weighted_points(points, None)
    }

    /// The histogram of `points` with one non-negative weight per point (self-normalised).
    /// `None` weighs every point 1.
    pub fn from_weighted_points(points: &[f32], weights: Option<&[f64]>) -> Self {
        let mut mass = vec![0.0; HISTOGRAM_BINS];
        for (i, p) in points.chunks_exact(2).enumerate() {
            mass[grid_bin([p[0], p[1]])] += weights.map_or(1.0, |w| w[i]);
        }
        let total: f64 = mass.iter().sum();
        Self { probabilities: mass.into_iter().map(|m| m / total).collect() }
    }

    /// Bin probabilities, the outside bin last.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// `0.5 * sum |p - q|` over the 901 bins.
    pub fn total_variation(&self, other: &GridHistogram) -> f64 {
        0.5 * self.probabilities.iter().zip(&other.probabilities).map(|(p, q)| (p - q).abs()).sum::<f64>()
    }

    /// The TV expected between two independent `n`-sample histograms of this distribution,
    /// from the normal approximation of each bin's binomial count:
    /// `E|p1 - p2| = sqrt(2 p (1 - p) / n) * sqrt(2 / pi)` per bin.
    pub fn expected_sampling_tv(&self, n: usize) -> f64 {
        let n = n as f64;
        self.probabilities.iter().map(|&p| (p * (1.0 - p) / (std::f64::consts::PI * n)).sqrt()).sum()
    }
}
