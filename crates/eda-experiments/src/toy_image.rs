//! A toy model's samples binned on the toy grid's pixels: what a run's record keeps of its
//! 100k samples, so that a committed record redraws its panel of the grid on a machine without
//! the sample files (a sample file is 800 kB, its image a few kB).

use serde::{Deserialize, Serialize};

/// Half the side of the square the grid shows, `[-VIEW, VIEW]^2`.
pub const VIEW: f64 = 4.5;
/// Pixels per side of a panel.
pub const PIXELS: usize = 72;

/// The pixel of point `(x, y)`, row-major from the bottom left, or None outside the view.
pub fn pixel(x: f32, y: f32) -> Option<usize> {
    let cell = |v: f32| ((v as f64 + VIEW) / (2.0 * VIEW) * PIXELS as f64).floor();
    let (column, row) = (cell(x), cell(y));
    let inside = |c: f64| (0.0..PIXELS as f64).contains(&c);
    (inside(column) && inside(row)).then(|| row as usize * PIXELS + column as usize)
}

/// How many of a model's samples fall in each pixel (`PIXELS^2` counts, row-major).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleImage {
    /// Samples per pixel.
    pub counts: Vec<u32>,
}

impl SampleImage {
    /// The image of `points` (x, y pairs); points outside the view are left out.
    pub fn of(points: &[f32]) -> Self {
        let mut counts = vec![0; PIXELS * PIXELS];
        for p in points.chunks_exact(2) {
            if let Some(i) = pixel(p[0], p[1]) {
                counts[i] += 1;
            }
        }
        Self { counts }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_land_in_their_pixel_and_points_outside_the_view_are_dropped() {
        let size = (2.0 * VIEW / PIXELS as f64) as f32;
        // The bottom-left pixel, the pixel right of it, the top-right pixel, and two outside.
        let corner = -VIEW as f32 + 0.5 * size;
        let points = [corner, corner, corner + size, corner, corner, corner, VIEW as f32 - 0.5 * size, VIEW as f32 - 0.5 * size, 5.0, 0.0, 0.0, -4.6];
        let image = SampleImage::of(&points);
        assert_eq!(image.counts.len(), PIXELS * PIXELS);
        assert_eq!(image.counts[0], 2);
        assert_eq!(image.counts[1], 1);
        assert_eq!(image.counts[PIXELS * PIXELS - 1], 1);
        assert_eq!(image.counts.iter().sum::<u32>(), 4, "the two points outside the view are not counted");
        assert_eq!(pixel(0.0, 0.0), Some(PIXELS / 2 * PIXELS + PIXELS / 2));
        assert_eq!(pixel(VIEW as f32, 0.0), None, "the view is half-open");
    }
}
