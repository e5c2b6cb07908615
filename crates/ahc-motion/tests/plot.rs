//! The joint-curve PNG: written, a PNG, the expected size, and not blank.

use ahc_motion::plot::{PANEL_H, PANEL_W};
use ahc_motion::{Posture, plot_clip, stand_up};

#[test]
fn plot_is_a_non_blank_png() {
    let dir = std::env::temp_dir().join(format!("ahc-motion-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("standup_supine.png");
    plot_clip(&stand_up(Posture::Supine, 50.0), &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");

    let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut rgb = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!(info.width as usize, 10 + 5 * (PANEL_W + 10));
    assert_eq!(info.height as usize, 10 + 4 * (PANEL_H + 10));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels: Vec<&[u8]> = rgb[..info.buffer_size()].chunks(3).collect();
    let count = |c: [u8; 3]| pixels.iter().filter(|p| **p == c).count();
    let (left, right) = (count([30, 80, 200]), count([200, 50, 40]));
    assert!(
        left > 1000 && right > 1000,
        "curves: {left} left, {right} right pixels"
    );
    assert!(
        count([110, 110, 110]) >= 20 * (2 * (PANEL_W + PANEL_H) - 4),
        "panel frames"
    );
    assert!(count([255, 255, 255]) < pixels.len(), "not blank");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unwritable_path_is_named() {
    let path = std::env::temp_dir().join("ahc-motion-no-such-dir/x/plot.png");
    let e = plot_clip(&stand_up(Posture::Prone, 30.0), &path).unwrap_err();
    assert!(
        e.to_string().contains("ahc-motion-no-such-dir/x/plot.png"),
        "{e}"
    );
}
