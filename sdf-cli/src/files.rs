//! Output files, written atomically, and progress bars that only a terminal sees.

use std::io::IsTerminal;
use std::path::Path;

use crate::Failure;

/// Writes a JSON value to `path`, pretty-printed, atomically.
pub fn write_json(path: &Path, json: &serde_json::Value) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(json).expect("a JSON value serialises");
    write_atomically(path, text.as_bytes())
}

/// Refuses an output `path` (given with `flag`) whose name ends in an extension other than
/// `ext`: the bytes written are always of that format, and a `.jpg` holding a PNG would
/// mislead. A name without an extension (`out`), and one that names something other than a
/// file (`/dev/stdout`, a pipe), are taken as they are.
pub fn expect_extension(flag: &str, path: &Path, ext: &str) -> Result<(), Failure> {
    if is_special(path) {
        return Ok(());
    }
    match path.extension() {
        Some(e) if !e.eq_ignore_ascii_case(ext) => Err(Failure::bad_input(format!(
            "{flag} {}: this is written as .{ext}, so its name must end in .{ext}",
            path.display()
        ))),
        _ => Ok(()),
    }
}

/// Writes a file through a temporary file and a rename, so no half-written output remains.
/// A path that names something other than a file (`/dev/null`, `/dev/stdout`, a pipe) is
/// written straight to: a rename would put a file in its place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let fail =
        |e: std::io::Error| Failure::runtime(format!("cannot write {}: {e}", path.display()));
    if is_special(path) {
        return std::fs::write(path, bytes).map_err(fail);
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Failure::bad_input(format!("{} is not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}

/// Whether `path` names something other than a file or a folder: a device or a pipe.
fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// PNG bytes of an 8-bit RGB image.
pub fn png(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>, Failure> {
    let image = image::RgbImage::from_raw(width, height, rgb)
        .ok_or_else(|| Failure::runtime("the image has the wrong size"))?;
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Failure::runtime(format!("cannot encode the PNG: {e}")))?;
    Ok(bytes)
}

/// A progress bar on standard error when it is a terminal; hidden otherwise.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}
