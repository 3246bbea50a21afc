//! The cone pre-pass: one conservative cone per tile of [`PREPASS_TILE`] x [`PREPASS_TILE`]
//! pixels, marched once, so that every ray of the tile starts where the cone reached safely
//! instead of at the camera (cone marching; the kernel's `prepass` entry point).
//!
//! **The bound.** Let `f` be the field times the step scale, so that it is 1-Lipschitz. The
//! tile's rays leave the camera `o` along unit directions `dᵢ`; the cone's axis is the unit
//! `a`, and its spread `δ ≥ maxᵢ |dᵢ − a|`. The corner rays give the maximum: the unit
//! directions within an angle of `a` meet the image plane in a convex region, which holds
//! the tile's pixel centres when it holds the four corners. At parameter `s`,
//! `|(o + dᵢ s) − (o + a s)| ≤ δ s`, so `f(o + dᵢ s) ≥ g(s) := f(o + a s) − δ s` for every
//! ray. Along the axis `g` falls by at most `1 + δ` per unit of `s`, so from a sample `sₖ`
//! with `gₖ > 0` it stays positive up to `sₖ + gₖ / (1 + δ)`: that is the cone's step (sphere
//! tracing of `g`). No ray of the tile can meet a surface before the cone's last sample,
//! which is where each of them starts; a ray's first surface is never skipped.
//!
//! The cone stops where `g < PREPASS_STOP f` (its width takes most of the distance), past the
//! maximum distance, or after the step budget; a camera inside a solid stops it at 0.

use crate::constants::{PREPASS_SLACK, PREPASS_STOP, PREPASS_TILE, PREPASS_WIDEN};
use crate::{Float, Marching, View, pixel_uv, ray_dir};

/// The tiles of a `width` x `height` image, across and down.
pub fn tiles(width: u32, height: u32) -> [u32; 2] {
    [width.div_ceil(PREPASS_TILE), height.div_ceil(PREPASS_TILE)]
}

/// The tile that holds pixel (x, y).
pub fn tile_of(x: u32, y: u32) -> [u32; 2] {
    [x / PREPASS_TILE, y / PREPASS_TILE]
}

/// The cone of tile `tile` of `view`: its axis (the normalised sum of the corner rays) and
/// its spread (the corner rays' largest distance from the axis, with the margin).
pub fn cone<F: Float>(view: &View, tile: [u32; 2]) -> (F::V3, F) {
    let (w, h) = (view.width, view.height);
    let (x0, y0) = (tile[0] * PREPASS_TILE, tile[1] * PREPASS_TILE);
    let (x1, y1) = (
        (x0 + PREPASS_TILE - 1).min(w - 1),
        (y0 + PREPASS_TILE - 1).min(h - 1),
    );
    let corner = |x, y| ray_dir(pixel_uv::<F>(x, y, w, h), &view.camera);
    let corners = [
        corner(x0, y0),
        corner(x1, y0),
        corner(x0, y1),
        corner(x1, y1),
    ];
    let axis = F::normalize(corners[0] + corners[1] + corners[2] + corners[3]);
    let mut spread = F::ZERO;
    for c in corners {
        spread = spread.max(F::length(c - axis));
    }
    (axis, spread * F::of(PREPASS_WIDEN) + F::of(PREPASS_SLACK))
}

/// Marches the cone from `origin` along `axis` with `spread`: where the tile's rays may start,
/// and the evaluations spent.
pub fn start<F: Float>(
    sdf: impl FnMut(F::V3) -> F,
    origin: F::V3,
    axis: F::V3,
    spread: F,
    m: &Marching,
) -> (F, u32) {
    start_visiting(sdf, origin, axis, spread, m, |_, _| {})
}

/// [`start`], handing `visit` each sample's field (times the step scale) and `g`, in order:
/// for the cross-check, which asks how near a tie each stop test was.
pub fn start_visiting<F: Float>(
    mut sdf: impl FnMut(F::V3) -> F,
    origin: F::V3,
    axis: F::V3,
    spread: F,
    m: &Marching,
    mut visit: impl FnMut(F, F),
) -> (F, u32) {
    let (scale, max_dist) = (F::of(m.step_scale), F::of(m.settings.max_dist));
    let (stop, fall) = (F::of(PREPASS_STOP), F::ONE + spread);
    let mut t = F::ZERO;
    let mut evaluations = 0;
    while evaluations < m.settings.max_steps {
        let d = sdf(origin + axis * t) * scale;
        evaluations += 1;
        let g = d - spread * t;
        visit(d, g);
        if g < stop * d || t > max_dist {
            break;
        }
        t = t + g / fall;
    }
    (t, evaluations)
}

/// Where the rays of pixel (x, y)'s tile start, and the evaluations spent: 0 and none where
/// `m` has no pre-pass.
pub fn pixel_start<F: Float>(
    sdf: impl FnMut(F::V3) -> F,
    view: &View,
    m: &Marching,
    x: u32,
    y: u32,
) -> (F, u32) {
    if !m.prepass {
        return (F::ZERO, 0);
    }
    let (axis, spread) = cone::<F>(view, tile_of(x, y));
    start(sdf, F::from_vec3(view.camera.position), axis, spread, m)
}
