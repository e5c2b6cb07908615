//! PNG output: size, colour ramp ends, boundary lines, error names the path.

use std::fs::File;
use std::path::PathBuf;

use ahc_terrain::png::ramp;
use ahc_terrain::{
    EvalTask, EvalTerrainConfig, HeightField, build_eval, write_png, write_terrain_png,
};

fn out(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn read_rgb(path: &PathBuf) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn field_png_has_one_pixel_per_vertex_and_the_ramp_ends() {
    let mut f = HeightField::new(7, 5, 0.1, [0.0, 0.0]);
    f.set(6, 4, 1.0); // highest: top-right pixel (row 0 is the highest iy)
    f.set(0, 0, -1.0); // lowest: bottom-left pixel
    let path = out("field.png");
    write_png(&f, &path).unwrap();
    let (w, h, px) = read_rgb(&path);
    assert_eq!((w, h), (7, 5));
    let at = |col: usize, row: usize| &px[(row * 7 + col) * 3..(row * 7 + col) * 3 + 3];
    assert_eq!(at(6, 0), ramp(1.0));
    assert_eq!(at(0, 4), ramp(0.0));
    let [r, g, b] = ramp(0.0);
    assert!(b > r && b > g, "low end is blue");
    let [r, g, b] = ramp(1.0);
    assert!(r > 200 && g > 200 && b < 100, "high end is yellow");
}

#[test]
fn terrain_png_draws_patch_boundaries() {
    let t = build_eval(&EvalTerrainConfig::default(), EvalTask::Locomotion, 0).unwrap();
    let path = out("eval.png");
    write_terrain_png(&t, &path).unwrap();
    let (w, h, px) = read_rgb(&path);
    assert_eq!((w as usize, h as usize), (t.field.nx, t.field.ny));
    // Vertex (80, 80) is the low corner of the plane patch: a boundary pixel.
    let row = t.field.ny - 1 - 80;
    let p = (row * t.field.nx + 80) * 3;
    assert_eq!(&px[p..p + 3], &[235, 235, 235]);
    // Vertex (1, 1) is in the border: ground colour, not a line.
    let row = t.field.ny - 2;
    let p = (row * t.field.nx + 1) * 3;
    assert_ne!(&px[p..p + 3], &[235, 235, 235]);
}

#[test]
fn io_error_names_the_path() {
    let f = HeightField::new(2, 2, 0.1, [0.0, 0.0]);
    // A missing folder is created; a folder that cannot be (a file is in the way) is an
    // error naming the path, and the write leaves nothing behind.
    let made = out("made-dir/x.png");
    let _ = std::fs::remove_dir_all(made.parent().unwrap());
    write_png(&f, &made).unwrap();
    assert!(made.is_file());
    let blocker = out("a-file");
    std::fs::write(&blocker, b"x").unwrap();
    let path = blocker.join("x.png");
    let msg = write_png(&f, &path).unwrap_err().to_string();
    assert!(msg.contains("a-file"), "{msg}");
}
