//! `sdf_march::shade::occlusion`.
// Ambient occlusion: 1 open, 0 enclosed.
fn occlusion(p: vec3<f32>, n: vec3<f32>) -> f32 {
    var occ = 0.0;
    var w = 1.0;
    for (var i = 0u; i < AO_SAMPLES; i++) {
        let h = AO_START + AO_SPAN * f32(i) / f32(AO_SAMPLES - 1u);
        let d = field(p + n * h);
        occ += (h - d) * w;
        w *= AO_FALLOFF;
    }
    return clamp(1.0 - AO_STRENGTH * occ, 0.0, 1.0);
}
