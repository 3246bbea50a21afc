//! Generated scenes of a chosen size, for benchmarks and scaling tests.

/// Scene text with about `nodes` shape nodes (counted as [`sdf_dsl::Shape::node_count`]): a
/// union of varied objects (primitives under transforms and smooth blends), laid out on a
/// grid so that no two are identical and nothing folds away.
pub fn generated(nodes: usize) -> String {
    let mut objects = Vec::new();
    let mut count = 1; // the union
    let mut i = 0usize;
    while count < nodes {
        let (x, y, z) = (
            (i % 10) as f32 * 1.5,
            ((i / 10) % 10) as f32 * 1.5,
            (i / 100) as f32 * 1.5,
        );
        let r = 0.3 + (i % 7) as f32 * 0.05;
        let (text, n) = match i % 6 {
            0 => (
                format!("sphere({r:?}).translate(vec3({x:?}, {y:?}, {z:?}))"),
                2,
            ),
            1 => (
                format!(
                    "box3(vec3({r:?}, 0.4, 0.3)).rotate_y({:?}).translate(vec3({x:?}, {y:?}, {z:?}))",
                    i as f32 * 0.1
                ),
                3,
            ),
            2 => (
                format!("torus({r:?}, 0.1).translate(vec3({x:?}, {y:?}, {z:?}))"),
                2,
            ),
            3 => (
                format!(
                    "smooth_union(0.2, sphere({r:?}).translate(vec3({x:?}, {y:?}, {z:?})), box3(vec3(0.3, 0.3, 0.3)).translate(vec3({x:?}, {:?}, {z:?})))",
                    y + 0.4
                ),
                5,
            ),
            4 => (
                format!(
                    "capsule(vec3({x:?}, {y:?}, {z:?}), vec3({:?}, {:?}, {z:?}), 0.1)",
                    x + 0.5,
                    y + 0.3
                ),
                1,
            ),
            _ => (
                format!("cylinder({r:?}, 0.5).rotate_x(0.7).translate(vec3({x:?}, {y:?}, {z:?}))"),
                3,
            ),
        };
        objects.push(text);
        count += n;
        i += 1;
    }
    if objects.len() == 1 {
        return objects.remove(0);
    }
    objects.join(" |\n")
}

/// A square grid of unit spacing for `n` cells, centred on the origin: its half width and
/// the (x, z) of cell `i`, row by row.
fn square(n: usize) -> (f32, impl Fn(usize) -> (f32, f32)) {
    let side = (n as f64).sqrt().ceil() as usize;
    let half = (side.max(1) - 1) as f32 / 2.0;
    (half, move |i| {
        ((i % side) as f32 - half, (i / side) as f32 - half)
    })
}

/// The grid of `scripts/grid`, built with the builder API: `n` spheres and boxes
/// (alternating) on a square grid of unit spacing over a floor, with the camera that script
/// writes (so that the grid fills the view).
pub fn grid(n: usize) -> sdf_dsl::Scene {
    use sdf_dsl::prelude::*;
    let (half, at) = square(n);
    let cell = |i: usize| {
        let (x, z) = at(i);
        let shape = if i.is_multiple_of(2) {
            sphere(0.35)
        } else {
            box3(vec3(0.3, 0.3, 0.3))
        };
        shape.translate(vec3(x, 0.0, z))
    };
    let shape = union_all((0..n).map(cell)) | plane(vec3(0.0, 1.0, 0.0), 0.35);
    sdf_dsl::Scene {
        shape,
        camera: Some(Camera {
            position: glam::Vec3::new(0.0, half * 1.2 + 2.0, -(half * 1.6 + 3.0)),
            look_at: glam::Vec3::ZERO,
            zoom: 1.2,
        }),
        light: None,
    }
}

/// A molecule: `n` spheres of radii 0.3 to 0.5 along a random walk (steps of 0.6), each of
/// its own colour, joined by a chain of `n - 1` smooth unions of radius 0.3, with a camera
/// that frames it.
pub fn molecule(n: usize, seed: u64) -> sdf_dsl::Scene {
    use sdf_dsl::prelude::*;
    let mut rng = crate::rng::Rng::new(seed);
    let mut at = glam::DVec3::ZERO;
    let mut atoms = Vec::with_capacity(n);
    let (mut lo, mut hi) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
    for _ in 0..n {
        let r = rng.range(0.3, 0.5) as f32;
        let c = at.as_vec3();
        let colour = vec3(
            rng.range(0.2, 1.0) as f32,
            rng.range(0.2, 1.0) as f32,
            rng.range(0.2, 1.0) as f32,
        );
        atoms.push(sphere(r).color(colour).translate(vec3(c.x, c.y, c.z)));
        (lo, hi) = (lo.min(at), hi.max(at));
        at += rng.direction() * 0.6;
    }
    let centre = ((lo + hi) * 0.5).as_vec3();
    let size = (hi - lo).max_element() as f32 + 2.0;
    sdf_dsl::Scene {
        shape: smooth_union_all(0.3, atoms),
        camera: Some(Camera {
            position: centre + glam::Vec3::new(0.3, 0.5, -1.0).normalize() * size * 1.3,
            look_at: centre,
            zoom: 1.0,
        }),
        light: None,
    }
}

/// A slab drilled with `n` holes on a grid (coloured spheres and boxes alternating), as a
/// chain of subtractions: `slab - h1 - h2 ...`, as a loop in Rust builds it.
pub fn perforated(n: usize) -> sdf_dsl::Scene {
    use sdf_dsl::prelude::*;
    let (half, at) = square(n);
    let hole = |i: usize| {
        let (x, z) = at(i);
        let shape = if i.is_multiple_of(2) {
            sphere(0.35)
        } else {
            box3(vec3(0.25, 0.6, 0.25))
        };
        let shade = (i % 5) as f32 / 5.0;
        shape
            .color(vec3(0.9, shade, 0.3))
            .translate(vec3(x, 0.3, z))
    };
    let slab = box3(vec3(half + 1.0, 0.3, half + 1.0)).color(vec3(0.7, 0.7, 0.8));
    let shape = (0..n).map(hole).fold(slab, |acc, h| acc - h);
    sdf_dsl::Scene {
        shape,
        camera: Some(Camera {
            position: glam::Vec3::new(0.0, half * 1.4 + 2.0, -(half * 1.2 + 2.0)),
            look_at: glam::Vec3::ZERO,
            zoom: 1.2,
        }),
        light: None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn generated_scenes_have_the_requested_size() {
        for n in [10, 100, 1000] {
            let scene = sdf_dsl::parse_scene(&super::generated(n)).expect("parses");
            let count = scene.shape.node_count();
            assert!(count >= n && count <= n + 5, "{n}: {count}");
        }
    }
}
