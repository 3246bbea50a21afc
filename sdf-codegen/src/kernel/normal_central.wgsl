//! Central differences: `sdf_march::shade::gradient_estimate`, `NormalMethod::Central`.
//! The field is called from one place in a loop rather than from six: drivers inline every
//! call, so each call site is another copy of the whole scene in the compiled kernel (half
//! the pipeline creation time of a 100-primitive scene on lavapipe). The same six
//! evaluations and the same differences as the CPU's, bit for bit.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
    var ahead = vec3<f32>(0.0);
    var g = vec3<f32>(0.0);
    for (var i = 0u; i < 6u; i++) {
        let axis = i / 2u;
        var e = vec3<f32>(0.0);
        e[axis] = h;
        if (i & 1u) == 0u {
            ahead[axis] = field(p + e);
        } else {
            g[axis] = ahead[axis] - field(p - e);
        }
    }
    return safe_normalize(g);
}
