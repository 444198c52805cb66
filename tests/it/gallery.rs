//! Every picture of `results/gallery/` is made again, byte for byte, by what `results/gallery/README.md`
//! says makes it: a `whipple plot …` command, or a shipped study's run; and drawn as SVG, its text is
//! checked for collisions (`textboxes.rs`). The studies that
//! `tests/it/shipped.rs` runs for their findings check their pictures there
//! ([`check_study_pictures`]), so no study is run twice.

use crate::support::{ok, read, root, run_study, whipple};
use std::path::Path;

/// How a gallery picture is made.
#[derive(Debug, Clone, PartialEq)]
enum How {
    /// `whipple ARGS…` with `--out results/gallery/FILE`.
    Command(Vec<String>),
    /// A run of `studies/<study>.toml`, whose `<picture>` (under the results folder) it is.
    Study { study: String, picture: String },
}

/// The studies `tests/it/shipped.rs` runs; their pictures are checked there.
const RUN_BY_SHIPPED: [&str; 4] = [
    "two-mass-skate",
    "no-trail-no-gyro",
    "kick-recovery",
    "two-mass-skate-map",
];

/// The gallery README's rows: (file, how it is made).
fn rows() -> Vec<(String, How)> {
    let text = std::fs::read_to_string(root().join("results/gallery/README.md")).unwrap();
    let mut out = Vec::new();
    let mut last_study: Option<String> = None;
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(cells.len(), 2, "gallery README row `{line}`");
        let file = cells[0].trim_matches('`').to_string();
        let quoted: Vec<&str> = cells[1].split('`').skip(1).step_by(2).collect();
        let how = if let Some(cmd) = quoted[0].strip_prefix("$R ") {
            if let Some(study) = cmd.strip_prefix("run studies/") {
                let study = study
                    .strip_suffix(".toml")
                    .expect("a study file")
                    .to_string();
                let prefix = format!("results/{study}/");
                let picture = quoted[1].strip_prefix(&prefix).expect("the run's folder");
                last_study = Some(study.clone());
                How::Study {
                    study,
                    picture: picture.to_string(),
                }
            } else {
                How::Command(cmd.split_whitespace().map(str::to_string).collect())
            }
        } else {
            assert!(cells[1].starts_with("the same run"), "row `{line}`");
            How::Study {
                study: last_study.clone().expect("a run above"),
                picture: quoted[0].to_string(),
            }
        };
        out.push((file, how));
    }
    assert!(!out.is_empty());
    out
}

#[track_caller]
fn same(made: &Path, file: &str) {
    let want = read(&root().join("results/gallery").join(file));
    let got = read(made);
    assert!(
        got == want,
        "results/gallery/{file} is not what its README line makes ({} bytes made, {} in the gallery): \
         draw it again with that line",
        got.len(),
        want.len()
    );
}

/// Checks the gallery pictures of the study `name` against its run in `out`, and the text of every
/// SVG picture of the run for collisions.
pub fn check_study_pictures(name: &str, out: &Path) {
    let mut svgs: Vec<std::path::PathBuf> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    svgs.sort();
    assert!(!svgs.is_empty(), "{name} drew no SVG");
    for svg in svgs {
        crate::textboxes::check_svg(&format!("{name}/{}", svg.display()), &svg);
    }
    let mut any = false;
    for (file, how) in rows() {
        if let How::Study { study, picture } = how
            && study == name
        {
            same(&out.join(picture), &file);
            any = true;
        }
    }
    assert!(any, "the gallery has no picture of {name}");
}

#[test]
fn every_gallery_picture_is_listed_once() {
    let listed: Vec<String> = rows().into_iter().map(|r| r.0).collect();
    let mut files: Vec<String> = std::fs::read_dir(root().join("results/gallery"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md")
        .collect();
    files.sort();
    let mut sorted = listed.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), listed.len(), "a picture is listed twice");
    assert_eq!(sorted, files, "the gallery's files and its README's rows");
}

#[test]
fn the_command_pictures_are_made_again_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    for (file, how) in rows() {
        let How::Command(args) = how else { continue };
        let made = dir.path().join(&file);
        let gallery_out = format!("results/gallery/{file}");
        let args: Vec<String> = args
            .into_iter()
            .map(|a| {
                if a == gallery_out {
                    made.to_string_lossy().into_owned()
                } else {
                    a
                }
            })
            .collect();
        assert!(
            args.iter().any(|a| Path::new(a) == made),
            "`{file}`: its command does not write results/gallery/{file}"
        );
        ok(whipple().current_dir(root()).args(&args).output().unwrap());
        same(&made, &file);
        // The same picture as SVG, its text checked for collisions.
        let svg = made.with_extension("svg");
        let args: Vec<String> = args
            .into_iter()
            .map(|a| {
                if Path::new(&a) == made {
                    svg.to_string_lossy().into_owned()
                } else {
                    a
                }
            })
            .collect();
        ok(whipple().current_dir(root()).args(&args).output().unwrap());
        crate::textboxes::check_svg(&file, &svg);
    }
}

#[test]
fn the_study_pictures_are_made_again_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let mut studies: Vec<String> = rows()
        .into_iter()
        .filter_map(|(_, how)| match how {
            How::Study { study, .. } => Some(study),
            How::Command(_) => None,
        })
        .collect();
    studies.dedup();
    for study in studies {
        if RUN_BY_SHIPPED.contains(&study.as_str()) {
            continue;
        }
        let out = dir.path().join(&study);
        let file = root().join("studies").join(format!("{study}.toml"));
        run_study(&file, &out, &["--quiet"]);
        check_study_pictures(&study, &out);
    }
}
