//! The charts' font: DejaVu Sans from the system, registered once with plotters' `ab_glyph`
//! text renderer (no font is committed or compiled in).

use std::path::PathBuf;
use std::sync::OnceLock;

use crate::ReportError;

/// Where Debian (and most distributions) put DejaVu Sans; `AHC_FONT` overrides.
fn candidates() -> Vec<PathBuf> {
    let mut v = Vec::new();
    if let Ok(p) = std::env::var("AHC_FONT") {
        v.push(PathBuf::from(p));
    }
    v.push("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into());
    v.push("/usr/share/fonts/TTF/DejaVuSans.ttf".into());
    v.push("/usr/share/fonts/dejavu/DejaVuSans.ttf".into());
    v
}

static REGISTERED: OnceLock<Result<(), Vec<PathBuf>>> = OnceLock::new();

/// Registers the font as plotters' "sans-serif" (idempotent, thread-safe).
pub fn ensure() -> Result<(), ReportError> {
    let r = REGISTERED.get_or_init(|| {
        let tried = candidates();
        for p in &tried {
            if let Ok(bytes) = std::fs::read(p) {
                // plotters keeps the bytes for the process's lifetime.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font(
                    "sans-serif",
                    plotters::style::FontStyle::Normal,
                    bytes,
                )
                .is_ok()
                {
                    return Ok(());
                }
            }
        }
        Err(tried)
    });
    r.clone().map_err(|tried| ReportError::NoFont { tried })
}
