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
