//! Pictures of a render's per-pixel outputs, the same for every backend: the shaded colour,
//! depth, normals, the chapter's step-count map and the outcome map.

use super::{Float, Outcome, Render};

/// Which output of a render a picture shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Picture {
    /// The shaded colour, clamped to [0, 1], without gamma.
    #[default]
    Color,
    /// Hits in grey from white (nearest hit of the image) to dark grey (farthest); others black.
    Depth,
    /// Normals mapped from [-1, 1] to [0, 1]; others black.
    Normal,
    /// Marching steps over the budget, green (few) to red (many), as the chapter draws them.
    Steps,
    /// Hits green, misses black, iteration limits red.
    Outcome,
}

impl Picture {
    pub const ALL: [Picture; 5] = [
        Picture::Color,
        Picture::Depth,
        Picture::Normal,
        Picture::Steps,
        Picture::Outcome,
    ];

    /// The code the kernel's picture stage reads.
    pub fn code(self) -> u32 {
        self as u32
    }
}

impl<F: Float> Render<F> {
    /// The picture as 8-bit RGB, rows from the top. `max_steps` scales the step-count map.
    pub fn rgb8(&self, picture: Picture, max_steps: u32) -> Vec<u8> {
        let hits = || {
            self.pixels
                .iter()
                .filter(|p| p.ray.outcome == Outcome::Hit)
                .map(|p| p.ray.t.to_f64())
        };
        let near = hits().fold(f64::INFINITY, f64::min);
        let far = hits().fold(f64::NEG_INFINITY, f64::max);
        let span = (far - near).max(1e-9);
        self.pixels
            .iter()
            .flat_map(|p| {
                let hit = p.ray.outcome == Outcome::Hit;
                let rgb: [f64; 3] = match picture {
                    Picture::Color => F::array(p.color).map(|c| c.to_f64()),
                    Picture::Depth if hit => [1.0 - 0.75 * (p.ray.t.to_f64() - near) / span; 3],
                    Picture::Normal if hit => F::array(p.normal).map(|c| 0.5 + 0.5 * c.to_f64()),
                    Picture::Steps => {
                        // (A refinement may end a few steps past the budget.)
                        let f = (p.ray.steps as f64 / max_steps.max(1) as f64).min(1.0);
                        [f, 1.0 - f, 0.0]
                    }
                    Picture::Outcome => match p.ray.outcome {
                        Outcome::Hit => [0.2, 0.8, 0.2],
                        Outcome::Miss => [0.0; 3],
                        Outcome::Limit => [0.9, 0.1, 0.1],
                    },
                    _ => [0.0; 3],
                };
                rgb.map(|c| {
                    let c = if c.is_finite() { c } else { 0.0 };
                    (c.clamp(0.0, 1.0) * 255.0).round() as u8
                })
            })
            .collect()
    }
}
