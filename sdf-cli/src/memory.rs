//! Work that cannot fit in memory is refused before it starts, with what it needs and what
//! there is, instead of ending in the out-of-memory killer or hours of swapping: at the
//! largest size (16384 x 16384), the records behind `--aov` or a check take tens of GB.

use crate::Failure;

/// Bytes a pixel at the peak, by what holds it, rounded up from the peak resident memory of
/// release `sdf render` and `sdf check` at 2048 x 2048, 8192 x 8192 and 16384 x 16384
/// (lavapipe and the CPU mirror), less the process's own.
pub mod per_pixel {
    /// The 8-bit picture: read back, as RGB, and its PNG (measured 4 to 7; 3.6 in bands).
    pub const PICTURE: u64 = 8;
    /// Every pixel's record, decoded: a render on the CPU mirror, or the GPU's records
    /// (measured 40 to 43 with the picture).
    pub const RECORDS: u64 = 48;
    /// The AOVs' float channels and their encoding, beside the records (measured 41 to 47).
    pub const AOV: u64 = 56;
}

/// Bytes that the GPU's records hold whatever the size: a band and its readback.
pub const GPU_BAND: u64 = 2 * (256 << 20);

/// Refuses `what` (e.g. "a render of 16384 x 16384 with --aov") if it needs more than the
/// `bytes` of memory the system has available; where the system does not say, lets it run.
pub fn ensure_fits(what: &str, bytes: u64) -> Result<(), Failure> {
    check(what, bytes, available())
}

fn check(what: &str, bytes: u64, available: Option<u64>) -> Result<(), Failure> {
    match available {
        Some(free) if bytes > free => Err(Failure::bad_input(format!(
            "{what} needs about {} of memory, and {} is available: ask for fewer pixels",
            size(bytes),
            size(free)
        ))),
        _ => Ok(()),
    }
}

/// Memory available to a new process: Linux's `MemAvailable` (free memory and what the
/// kernel can reclaim); `None` elsewhere.
fn available() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn size(bytes: u64) -> String {
    let gb = bytes as f64 / 1e9;
    if gb >= 1.0 {
        format!("{gb:.1} GB")
    } else {
        format!("{:.0} MB", bytes as f64 / 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_over_what_is_available_is_refused_with_both_figures() {
        let what = "a render of 16384 x 16384 with --aov";
        let need = 16384 * 16384 * (per_pixel::RECORDS + per_pixel::AOV);
        let refused = check(what, need, Some(24 << 30)).expect_err("over");
        let text = refused.message;
        assert!(text.contains(what) && text.contains("27.9 GB"), "{text}");
        assert!(text.contains("25.8 GB is available"), "{text}");
        assert!(check(what, need, Some(need)).is_ok());
        assert!(check(what, need, None).is_ok(), "unknown: let it run");
    }

    #[test]
    fn this_system_says_what_is_available() {
        if cfg!(target_os = "linux") {
            assert!(available().is_some_and(|b| b > 0));
        }
    }
}
