//! `whipple animate`: the animated GIF decodes, with the frames, size, delays and loop the flags
//! ask for, and its frames differ (the bicycle moves); numbered SVG frames by the path's form, the
//! time stamps, the subsampling of short steps, a fall said on the last frame; bad input exits
//! with status 2 and a message, writing nothing; a second run replaces the files, as every
//! command's `--out` does.

use crate::support::{ok, root, whipple};
use std::path::Path;
use std::process::Output;

/// The seed's kick (4.6 m/s, lean rate 0.5 rad/s) with `extra` flags.
fn animate(extra: &[&str]) -> Output {
    whipple()
        .current_dir(root())
        .args([
            "animate",
            "bikes/benchmark.toml",
            "--speed",
            "4.6",
            "--initial",
            "lean-rate=0.5",
        ])
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A decoded frame: its RGBA pixels and its delay (cs).
type Decoded = (Vec<u8>, u16);

/// Each frame of the GIF at `path`; the size; whether it loops for ever.
fn decode(path: &Path) -> (Vec<Decoded>, (u16, u16), bool) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut d = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let size = (d.width(), d.height());
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height, f.left, f.top), (size.0, size.1, 0, 0));
        frames.push((f.buffer.to_vec(), f.delay));
    }
    let looping = d.repeat() == gif::Repeat::Infinite;
    (frames, size, looping)
}

#[test]
fn the_gif_has_a_frame_per_sample_in_real_time_and_the_bicycle_moves() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kick.gif");
    let o = ok(animate(&[
        "--duration",
        "0.16",
        "--step",
        "0.04",
        "--size",
        "640x480",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        out.to_str().unwrap()
    );
    let (frames, size, looping) = decode(&out);
    assert_eq!(size, (640, 480));
    assert!(looping, "the GIF does not loop for ever");
    let delays: Vec<u16> = frames.iter().map(|f| f.1).collect();
    // 0, 0.04, …, 0.16 s: 4 cs each, the last held 1.5 s longer.
    assert_eq!(delays, [4, 4, 4, 4, 154]);
    for w in frames.windows(2) {
        let changed = w[0]
            .0
            .chunks(4)
            .zip(w[1].0.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            changed > 500,
            "consecutive frames differ in {changed} pixels only"
        );
    }
    // Not blank: the ground, the ink of the bicycle and the white band of the text.
    let first = &frames[0].0;
    let dark = first
        .chunks(4)
        .filter(|p| p[0] < 80 && p[1] < 80 && p[2] < 80)
        .count();
    assert!(dark > 1000, "{dark} dark pixels");
    // Written again, the GIF is replaced (as every --out), and nothing else is left beside it.
    ok(animate(&[
        "--duration",
        "0.04",
        "--step",
        "0.04",
        "--size",
        "640x480",
        "--playback",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (frames, _, _) = decode(&out);
    assert_eq!(frames.iter().map(|f| f.1).collect::<Vec<_>>(), [8, 158]);
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

/// The `t = …` stamp of an SVG frame.
fn stamp(svg: &str) -> String {
    let at = svg.find(">t = ").expect("no time stamp");
    svg[at + 1..].split('<').next().unwrap().to_string()
}

#[test]
fn svg_frames_are_numbered_beside_the_name_or_in_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.svg");
    let o = ok(animate(&[
        "--duration",
        "0.2",
        "--step",
        "0.04",
        "--out",
        out.to_str().unwrap(),
    ]));
    let listed: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(String::from)
        .collect();
    let names: Vec<String> = (1..=6)
        .map(|k| {
            dir.path()
                .join(format!("run-{k:04}.svg"))
                .display()
                .to_string()
        })
        .collect();
    assert_eq!(listed, names);
    let svgs: Vec<String> = names
        .iter()
        .map(|n| std::fs::read_to_string(n).unwrap())
        .collect();
    assert!(
        svgs.iter()
            .all(|s| s.starts_with("<svg") && s.trim_end().ends_with("</svg>"))
    );
    assert_eq!(stamp(&svgs[0]), "t = 0.00 s");
    assert_eq!(stamp(&svgs[5]), "t = 0.20 s");
    assert!(svgs[0].contains("Benchmark bicycle") && svgs[0].contains("nonlinear model"));
    assert_ne!(svgs[1], svgs[2]);
    assert!(
        !svgs
            .iter()
            .any(|s| s.contains("NaN") || s.contains("fell at"))
    );
    // A path ending in `/`: frame-0001.svg, … in that folder, made.
    let folder = dir.path().join("frames");
    let o = ok(animate(&[
        "--duration",
        "0.1",
        "--step",
        "0.005",
        "--out",
        &format!("{}/", folder.display()),
    ]));
    // Samples 5 ms apart are shown every 20 ms (2 cs): 0, 0.02, …, 0.1 s.
    let listed = String::from_utf8_lossy(&o.stdout).lines().count();
    assert_eq!(listed, 6);
    let last = std::fs::read_to_string(folder.join("frame-0006.svg")).unwrap();
    assert_eq!(stamp(&last), "t = 0.10 s");
    let second = std::fs::read_to_string(folder.join("frame-0002.svg")).unwrap();
    assert_eq!(stamp(&second), "t = 0.02 s");
}

#[test]
fn a_fall_is_said_on_the_last_frame() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fall.svg");
    let o = ok(whipple()
        .current_dir(root())
        .args([
            "animate",
            "bikes/benchmark.toml",
            "--speed",
            "2",
            "--initial",
            "lean-rate=1.5",
            "--duration",
            "5",
            "--step",
            "0.04",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap());
    assert!(
        stderr(&o).contains("note: the bicycle fell at t = "),
        "{}",
        stderr(&o)
    );
    let files: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(String::from)
        .collect();
    assert!(
        files.len() > 3 && files.len() < 126,
        "{} frames",
        files.len()
    );
    let last = std::fs::read_to_string(files.last().unwrap()).unwrap();
    assert!(
        last.contains("fell at t = "),
        "the last frame does not say the fall"
    );
    let before = std::fs::read_to_string(&files[files.len() - 2]).unwrap();
    assert!(!before.contains("fell at"));
}

#[test]
fn bad_input_is_refused_with_status_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let path = |name: &str| d.join(name).display().to_string();
    let short = ["--duration", "0.04", "--step", "0.04"];
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--out".into(), path("run.mp4")],
            "unsupported animation file",
        ),
        (vec!["--out".into(), path("run")], "must end in .gif"),
        (vec![], "--out"),
        (
            vec![
                "--out".into(),
                path("a.gif"),
                "--playback".into(),
                "0".into(),
            ],
            "playback",
        ),
        (
            vec![
                "--out".into(),
                path("a.gif"),
                "--playback".into(),
                "fast".into(),
            ],
            "not a number",
        ),
        (
            vec![
                "--out".into(),
                path("a.gif"),
                "--size".into(),
                "100x80".into(),
            ],
            "too small",
        ),
        (
            vec![
                "--out".into(),
                path("a.gif"),
                "--steer-angle".into(),
                "step:0.1".into(),
            ],
            "case A",
        ),
        (
            vec![
                "--out".into(),
                d.join("no/such/dir/a.gif").display().to_string(),
            ],
            "no/such/dir/a.gif",
        ),
    ];
    for (args, word) in cases {
        let mut all: Vec<String> = short.iter().map(|s| s.to_string()).collect();
        all.extend(args.iter().cloned());
        let all: Vec<&str> = all.iter().map(String::as_str).collect();
        let o = animate(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(word), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
    // Too many frames is refused before the run is computed.
    let o = animate(&[
        "--duration",
        "1000",
        "--step",
        "0.04",
        "--out",
        &path("long.gif"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("at most 3000"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(d).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}
