//! The report builds from a small recorded run: the charts exist, decode as PNG of the stated
//! size and are not blank; the Markdown names start and end values computed by hand.

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ahc-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn report_from_a_recorded_run() {
    let run = scratch("run");
    let mut csv = String::from(
        "iteration,episode_return/task,episode_return/style,value_loss/task,episode/stood_share,perf/steps_per_second\n",
    );
    for i in 0..40 {
        let f = i as f64;
        csv.push_str(&format!(
            "{i},{},{},{},{},{}\n",
            0.1 * f,
            1.0 - 0.01 * f,
            1.0 / (1.0 + f),
            if i % 2 == 0 {
                (f / 40.0).to_string()
            } else {
                String::new()
            },
            1000.0
        ));
    }
    std::fs::write(run.join("metrics.csv"), csv).unwrap();
    let out = run.join("report");
    let w = ahc_report::run_report::write(&run, &out).unwrap();
    let names: Vec<String> = w
        .charts
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "episode_return.png",
            "value_loss.png",
            "standing.png",
            "throughput.png"
        ]
    );
    for c in &w.charts {
        let (wd, ht, rgb) = decode(c);
        assert_eq!((wd, ht), (800, 450));
        let non_white = rgb.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(
            non_white > 2000,
            "{}: only {non_white} drawn pixels",
            c.display()
        );
        // Coloured line pixels (not grey axes/text): some channel differs from the others.
        let coloured = rgb
            .chunks(3)
            .filter(|p| p[0].abs_diff(p[1]) > 40 || p[1].abs_diff(p[2]) > 40)
            .count();
        assert!(
            coloured > 200,
            "{}: {coloured} coloured pixels",
            c.display()
        );
    }
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    // task return: first 10 = mean(0.0..0.9) = 0.45; last 10 = mean(3.0..3.9) = 3.45.
    assert!(
        md.contains("| `episode_return/task` | 0.4500 | 3.4500 |"),
        "{md}"
    );
    // stood share logged on even iterations: first 10 of them = (0..18 step 2)/40 mean = 0.225.
    assert!(md.contains("| `episode/stood_share` | 0.2250 |"), "{md}");
    assert!(md.contains("![value_loss.png](value_loss.png)"));
}

#[test]
fn the_recovered_chart_is_drawn_smoothed_and_summarized_as_logged() {
    // recovered.png takes the fallen starts' shares (all / prone / supine, not the clip
    // starts'), and its report.md rows are the logged columns' means, not the smoothed ones.
    let run = scratch("recovered");
    let mut csv = String::from(
        "iteration,episode/recovered_share,episode/supine_recovered_share,episode/clip_start_recovered_share\n",
    );
    for i in 0..100 {
        // recovered 1 on odd iterations; supine not logged (NaN) before 50.
        let supine = if i < 50 {
            "NaN".to_string()
        } else {
            "0.25".into()
        };
        csv.push_str(&format!("{i},{},{supine},0.5\n", i % 2));
    }
    std::fs::write(run.join("metrics.csv"), csv).unwrap();
    let out = run.join("report");
    let w = ahc_report::run_report::write(&run, &out).unwrap();
    assert!(
        w.charts.iter().any(|p| p.ends_with("recovered.png")),
        "{:?}",
        w.charts
    );
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    // Ten first / last logged values: 0, 1, 0, ... -> 0.5.
    assert!(
        md.contains("| `episode/recovered_share` | 0.5000 | 0.5000 |"),
        "{md}"
    );
    assert!(
        md.contains("| `episode/supine_recovered_share` | 0.2500 | 0.2500 |"),
        "{md}"
    );
    assert!(!md.contains("mean of"), "{md}");
    assert!(
        !md.contains("clip_start"),
        "no chart takes the clip starts: {md}"
    );
    let (wd, ht, _) = decode(&out.join("recovered.png"));
    assert_eq!((wd, ht), (800, 450));
}

#[test]
fn a_missing_log_names_the_file() {
    let run = scratch("missing");
    let e = ahc_report::run_report::write(&run, &run)
        .unwrap_err()
        .to_string();
    assert!(e.contains("metrics.csv"), "{e}");
}
