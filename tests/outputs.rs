//! The one rule for outputs that exist, command by command: a file a command would write that
//! exists is refused before any work (exit 2, one line naming the flag or scene key, the path
//! and `--overwrite`; the file as it was, byte for byte), and with `--overwrite` it is replaced.
//! For a directory of outputs (a .vti series, PNG frames, manual pages, the work-precision files)
//! each file the command writes there is such an output.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::common::{fails, ok, scratch, small_recording};

/// What an output holds before the command runs.
const OLD: &[u8] = b"an older file\n";

/// `args` with `--overwrite` added.
fn overwriting<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut with = args.to_vec();
    with.push("--overwrite");
    with
}

/// Refused while `path` (given by `by`) holds [`OLD`], which it keeps; replaced with --overwrite.
fn refused_then_replaced(args: &[&str], by: &str, path: &Path) {
    std::fs::write(path, OLD).unwrap();
    let p = path.to_str().unwrap();
    fails(2, args, &[by, &format!("'{p}' exists"), "--overwrite"]);
    assert_eq!(std::fs::read(path).unwrap(), OLD, "{args:?} touched {p}");
    ok(&overwriting(args));
    let new = std::fs::read(path).unwrap();
    assert!(
        !new.is_empty() && new != OLD,
        "{args:?} --overwrite did not replace {p}"
    );
}

/// [`refused_then_replaced`] for each of the command's `outputs` in turn, the others absent.
fn each_refused_then_replaced(args: &[&str], outputs: &[(&str, &Path)]) {
    for (by, path) in outputs {
        for (_, other) in outputs {
            let _ = std::fs::remove_file(other);
        }
        refused_then_replaced(args, by, path);
    }
}

/// `name` in `dir`, as a string.
fn file(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().unwrap().to_string()
}

#[test]
fn figures_refuse_an_existing_csv_or_plot() {
    let dir = scratch("outputs-figures");
    let (csv, plot) = (file(&dir, "f.csv"), file(&dir, "f.svg"));
    let outputs = [("--out", Path::new(&csv)), ("--plot", Path::new(&plot))];
    let others: [&[&str]; 2] = [
        &["curve", "pullin-deadload", "--dead-load", "1", "--points", "20"],
        &["precursor", "--film", "constrained", "--stretch", "1,1", "--e", "0.9"],
    ];
    for figure in others.iter().chain(&crate::common::CSV_COMMANDS) {
        let mut args = figure.to_vec();
        args.extend(["--out", &csv, "--plot", &plot]);
        each_refused_then_replaced(&args, &outputs);
    }
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/fit-wlc-gent.csv");
    let fit = [
        "fit",
        "wlc-gent",
        "--data",
        data,
        "--closure",
        "equibiaxial",
        "--plot",
        &plot,
    ];
    refused_then_replaced(&fit, "--plot", Path::new(&plot));
}

/// `run`'s summary and recording, by flag or scene key: refused before a long run starts.
#[test]
fn a_run_refuses_an_existing_summary_or_recording_before_it_starts() {
    let dir = scratch("outputs-run");
    let (summary, mcap) = (file(&dir, "s.json"), file(&dir, "r.mcap"));
    let key = format!("output.summary=\"{summary}\"");
    let long = ["run", "--quiet", "--set", "grid.n=[16,16]", "--set", "time.t_end=1e4"];
    let started = Instant::now();
    for (extra, by, path) in [
        (["--summary", summary.as_str()], "--summary", &summary),
        (["--mcap", mcap.as_str()], "--mcap", &mcap),
        (["--set", key.as_str()], "output.summary", &summary),
    ] {
        let _ = std::fs::remove_file(&summary);
        let _ = std::fs::remove_file(&mcap);
        std::fs::write(path, OLD).unwrap();
        let args: Vec<&str> = long.iter().copied().chain(extra).collect();
        fails(2, &args, &[by, &format!("'{path}' exists"), "--overwrite"]);
        assert_eq!(std::fs::read(path).unwrap(), OLD);
    }
    assert!(started.elapsed().as_secs_f64() < 20.0, "a run started before the error");
    let short = ["run", "--quiet", "--set", "grid.n=[16,16]", "--set", "time.t_end=1"];
    let mut args = short.to_vec();
    args.extend(["--summary", &summary, "--mcap", &mcap]);
    each_refused_then_replaced(
        &args,
        &[("--summary", Path::new(&summary)), ("--mcap", Path::new(&mcap))],
    );
    let mut args = short.to_vec();
    args.extend(["--set", &key]);
    refused_then_replaced(&args, "output.summary", Path::new(&summary));
}

#[test]
fn commands_on_a_recording_refuse_an_existing_output() {
    let dir = scratch("outputs-recording");
    let rec = small_recording(&dir, 1.0);
    let r = rec.to_str().unwrap();
    let (json, gif, npz) = (file(&dir, "l.json"), file(&dir, "r.gif"), file(&dir, "r.npz"));
    refused_then_replaced(&["layout", r, "--out", &json], "--out", Path::new(&json));
    refused_then_replaced(&["render", r, "--out", &gif], "--out", Path::new(&gif));
    let npz_args = ["export", r, "--format", "npz", "--out", &npz];
    refused_then_replaced(&npz_args, "--out", Path::new(&npz));
    // in an output directory: a frame, a file of the .vti series, the .pvd
    let frames = dir.join("frames");
    std::fs::create_dir(&frames).unwrap();
    let pattern = file(&frames, "%03d.png");
    refused_then_replaced(&["render", r, "--out", &pattern], "--out", &frames.join("002.png"));
    let vti = dir.join("vti");
    let vti_args = ["export", r, "--format", "vti", "--out", vti.to_str().unwrap()];
    for name in ["good_00001.vti", "good.pvd"] {
        let _ = std::fs::remove_dir_all(&vti);
        std::fs::create_dir(&vti).unwrap();
        refused_then_replaced(&vti_args, "--out", &vti.join(name));
    }
}

#[test]
fn a_sweep_plot_refuses_an_existing_picture() {
    let dir = crate::sweep_plot::sweep_dir("outputs-sweep-plot");
    let out = file(&dir, "map.svg");
    let d = dir.to_str().unwrap();
    let args = [
        "sweep",
        "plot",
        d,
        "--x",
        "film.stretch[0]",
        "--y",
        "film.stretch[1]",
        "--out",
        &out,
    ];
    refused_then_replaced(&args, "--out", Path::new(&out));
}

/// The files a command writes into a directory: each one that exists is refused.
#[test]
fn directories_of_outputs_refuse_each_existing_file() {
    let dir = scratch("outputs-directories");
    let d = dir.to_str().unwrap();
    let bench = [
        "bench",
        "work-precision",
        "creasing-spots",
        "--set",
        "grid.n=[16,16]",
        "--set",
        "time.t_end=2",
        "--schemes",
        "euler",
        "--dt",
        "0.5",
        "--reference-dt",
        "0.25",
        "--no-check",
        "--quiet",
        "--out",
        d,
    ];
    let files: Vec<PathBuf> = ["csv", "png", "svg"]
        .map(|e| dir.join(format!("work-precision.{e}")))
        .into();
    let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--out", f.as_path())).collect();
    each_refused_then_replaced(&bench, &outputs);
    let pages = dir.join("man");
    std::fs::create_dir(&pages).unwrap();
    let manpage = ["manpage", "--out", pages.to_str().unwrap()];
    refused_then_replaced(&manpage, "--out", &pages.join("thinning-run.1"));
}
