//! Video sinks on frames from the real renderer: MP4 checked with ffprobe, GIF decoded with
//! the `gif` crate; files appear only when complete.

mod common;

use std::path::Path;
use std::process::Command;

use ahc_render::{Camera, Frame, RenderError, Renderer, VideoWriter, write_png};
use ahc_sim::robot;

/// `n` frames of the G1 toppling (zero actions: PD alone cannot balance it), 320 x 240.
fn toppling_frames(n: usize) -> Vec<Frame> {
    let (g1, mut sim) = common::g1_on_plane();
    let mut r = Renderer::new(&g1.model, 320, 240).unwrap();
    let cam = Camera::tracking_named(&g1.model, robot::names::PELVIS).unwrap();
    let zero = [0.0f32; ahc_sim::NUM_JOINTS];
    (0..n)
        .map(|_| {
            for _ in 0..5 {
                sim.step(&zero);
            }
            r.render(sim.data(), &cam).unwrap()
        })
        .collect()
}

/// ffprobe's `key=value` lines for the first video stream, frames counted by decoding.
fn probe(path: &Path) -> std::collections::HashMap<String, String> {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,pix_fmt,nb_read_frames,avg_frame_rate",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(path)
        .output()
        .expect("ffprobe runs (scripts/setup-render.sh installs it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn mp4_of_ten_rendered_frames_has_ten_h264_frames_of_the_right_size() {
    let frames = toppling_frames(10);
    assert_ne!(frames[0], frames[9], "the robot did not move");
    let dir = common::scratch("mp4");
    let path = dir.join("clip.mp4");
    let mut w = VideoWriter::create(&path, 25.0).unwrap();
    for f in &frames {
        w.push(f).unwrap();
    }
    assert_eq!(w.frames(), 10);
    assert!(!path.exists(), "the MP4 appeared before finish");
    assert_eq!(w.finish().unwrap(), path);
    let p = probe(&path);
    assert_eq!(p["codec_name"], "h264");
    assert_eq!(p["pix_fmt"], "yuv420p");
    assert_eq!((p["width"].as_str(), p["height"].as_str()), ("320", "240"));
    assert_eq!(p["nb_read_frames"], "10");
    assert_eq!(p["avg_frame_rate"], "25/1");
    assert_eq!(files_in(&dir), ["clip.mp4"], "temporaries left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gif_of_ten_rendered_frames_decodes_to_ten_frames() {
    let frames = toppling_frames(10);
    let dir = common::scratch("gif");
    let path = dir.join("clip.GIF");
    let mut w = VideoWriter::create(&path, 20.0).unwrap();
    for f in &frames {
        w.push(f).unwrap();
    }
    w.finish().unwrap();

    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&path).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (320, 240));
    let mut n = 0;
    while let Some(frame) = dec.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 5, "20 fps is 5 centiseconds a frame");
        // The quantized picture stays close to the rendered one at the image centre.
        let i = 4 * (120 * 320 + 160);
        let got = [frame.buffer[i], frame.buffer[i + 1], frame.buffer[i + 2]];
        let j = 3 * (120 * 320 + 160);
        let want = [frames[n].rgb[j], frames[n].rgb[j + 1], frames[n].rgb[j + 2]];
        assert!(
            common::diff(got, want) < 40,
            "frame {n}: {got:?} vs {want:?}"
        );
        n += 1;
    }
    assert_eq!(n, 10);
    assert_eq!(files_in(&dir), ["clip.GIF"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn odd_sizes_are_padded_for_yuv420p_and_size_changes_are_errors() {
    let dir = common::scratch("odd");
    let path = dir.join("odd.mp4");
    let mut w = VideoWriter::create(&path, 10.0).unwrap();
    for k in 0..3u8 {
        w.push(&Frame::filled(33, 21, [80 * k, 40, 200])).unwrap();
    }
    let err = w
        .push(&Frame::filled(32, 20, [0; 3]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("frame 3 is 32x20, the video is 33x21"),
        "{err}"
    );
    w.finish().unwrap();
    let p = probe(&path);
    assert_eq!((p["width"].as_str(), p["height"].as_str()), ("34", "22"));
    assert_eq!(p["nb_read_frames"], "3");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unfinished_or_empty_videos_leave_nothing_and_bad_extensions_name_the_path() {
    let dir = common::scratch("abandon");
    for name in ["a.mp4", "a.gif"] {
        let path = dir.join(name);
        let mut w = VideoWriter::create(&path, 30.0).unwrap();
        w.push(&Frame::filled(16, 16, [9, 9, 9])).unwrap();
        drop(w);
        let err = VideoWriter::create(&path, 30.0)
            .unwrap()
            .finish()
            .unwrap_err();
        assert!(matches!(err, RenderError::NoFrames { .. }), "{err}");
    }
    assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));

    let bad = dir.join("clip.webm");
    let err = VideoWriter::create(&bad, 30.0).err().unwrap().to_string();
    assert!(err.contains(&bad.display().to_string()), "{err}");
    assert!(err.contains(".mp4 or .gif"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn png_round_trips_a_rendered_frame() {
    let frame = toppling_frames(1).remove(0);
    let dir = common::scratch("png");
    let path = dir.join("sub/snap.png");
    write_png(&frame, &path).unwrap();
    let dec = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.width, info.height, info.color_type),
        (320, 240, png::ColorType::Rgb)
    );
    assert_eq!(&buf[..info.buffer_size()], &frame.rgb[..]);
    assert_eq!(files_in(&dir.join("sub")), ["snap.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
