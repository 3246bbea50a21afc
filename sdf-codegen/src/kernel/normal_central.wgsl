//! Central differences: `sdf_march::shade::gradient_estimate`, `NormalMethod::Central`.
//! Drivers inline every call of the field, so each call site is another copy of the whole
//! scene in the compiled kernel: a scene of more than a few primitives (`unrolled` off)
//! calls it from one place in a loop (half the pipeline creation time of a 100-primitive
//! scene on lavapipe; a grid of 100 is 45% slower on an H100 with six copies); a small one
//! from six, which lets the six evaluations overlap (the sphere's
//! picture path 11% faster on an H100). The same six evaluations and the same differences
//! as the CPU's, bit for bit, either way.
fn normal(p: vec3<f32>) -> vec3<f32> {
    let h = NORMAL_STEP;
    near_begin(p); //#if near
    //#if unrolled
    let gx = field(p + vec3<f32>(h, 0.0, 0.0)) - field(p - vec3<f32>(h, 0.0, 0.0));
    let gy = field(p + vec3<f32>(0.0, h, 0.0)) - field(p - vec3<f32>(0.0, h, 0.0));
    let gz = field(p + vec3<f32>(0.0, 0.0, h)) - field(p - vec3<f32>(0.0, 0.0, h));
    let g = vec3<f32>(gx, gy, gz);
    //#endif
    //#if !unrolled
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
    //#endif
    scene_near_mode = 0u; //#if near
    return safe_normalize(g);
}
