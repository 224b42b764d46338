//! The plots' one font: DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans.LICENSE`)
//! compiled into the binary and registered with plotters as "sans-serif", so a machine without
//! font libraries or fonts renders the same text.

use plotters::style::FontStyle;
use std::sync::Once;

/// The family every plot's text asks for.
pub const FONT: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font (once per process).
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid TrueType font"));
    });
}
