//! Energies of arbitrary points: the energy of the nearest neighbour in a reference draw
//! (TOY.md: "the energy belongs to the sample, not to a point of the plane").

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::toy_task::ToySamples;

/// A k-d tree over a reference draw, answering "energy of the nearest reference sample".
pub struct NearestEnergy {
    tree: ImmutableKdTree<f32, 2>,
    energies: Vec<f32>,
}

impl NearestEnergy {
    /// Indexes `reference` (its points and energies are copied).
    pub fn new(reference: &ToySamples) -> Self {
        let points: Vec<[f32; 2]> = (0..reference.len()).map(|i| reference.point(i)).collect();
        let tree = ImmutableKdTree::new_from_slice(&points).expect("a k-d tree over a non-empty reference");
        Self { tree, energies: reference.energies.clone() }
    }

    /// The nearest-neighbour energy of each point of `points` (`x0, y0, x1, y1, ...`).
    pub fn energies(&self, points: &[f32]) -> Vec<f32> {
        let queries: Vec<[f32; 2]> = points.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
        let nearest = self.tree.query_batch(&queries).nearest_one::<SquaredEuclidean<f32>>().execute();
        nearest.iter().map(|n| self.energies[n.item as usize]).collect()
    }

    /// The mean nearest-neighbour energy of `points`.
    pub fn mean_energy(&self, points: &[f32]) -> f64 {
        let energies = self.energies(points);
        energies.iter().map(|&e| e as f64).sum::<f64>() / energies.len() as f64
    }
}
