//! Writes the generated library as CSV and one joint-curve PNG per clip into the folder given
//! as the first argument (default `out/motion`).

fn main() -> Result<(), ahc_motion::MotionError> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/motion".into());
    for path in ahc_motion::write_library(&dir)? {
        let clip = ahc_motion::load_csv(&path, ahc_motion::LAFAN_FPS)?;
        let png = path.with_extension("png");
        ahc_motion::plot_clip(&clip, &png)?;
        println!(
            "{} ({} frames) -> {}",
            path.display(),
            clip.len(),
            png.display()
        );
    }
    Ok(())
}
