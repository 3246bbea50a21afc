//! Edited kernels, for the examples that time them against the generated one
//! (`examples/loop_costs.rs`, `examples/frame_costs.rs`, each including this as a module).

/// `source` with each `(from, to)` replaced, which must be there.
pub fn edited(source: &str, edits: &[(&str, &str)]) -> String {
    edits.iter().fold(source.to_string(), |s, (from, to)| {
        assert!(s.contains(from), "the kernel no longer contains `{from}`");
        s.replace(from, to)
    })
}

/// The examples' arguments: the scene of the standard set to time (`None`: all of them, or
/// `all`) and the image size (`WIDTHxHEIGHT`, default 1920 x 1080).
pub fn args() -> (Option<String>, (u32, u32)) {
    let only = std::env::args().nth(1).filter(|s| s != "all");
    let size = std::env::args()
        .nth(2)
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((1920, 1080));
    (only, size)
}
