//! The tree shows the layers: no module of the library imports from a layer above its own
//! (the order of the crate docs). Reads the sources; a `crate::LAYER` path (or a
//! `crate::{LAYER::...}` group) in code, not in comments, of a lower layer fails, naming the file
//! and the line.

use std::path::{Path, PathBuf};

/// Lowest first, as in `src/lib.rs`.
const LAYERS: [&str; 12] = [
    "number",
    "model",
    "paper",
    "io",
    "protocol",
    "engine",
    "diagnostics",
    "run",
    "scene",
    "study",
    "report",
    "record",
];

fn sources(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        for entry in std::fs::read_dir(path).unwrap() {
            sources(&entry.unwrap().path(), out);
        }
    } else if path.is_file() && path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

/// The top-level modules a `crate::` path names, with the offset of each: `crate::run::X` names
/// `run`; `crate::{engine::Grid, run::{Problem, Summary}}` names `engine` and `run`.
fn crate_paths(code: &str) -> Vec<(usize, String)> {
    let ident = |at: usize| -> String {
        code[at..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut names = Vec::new();
    for (at, _) in code.match_indices("crate::") {
        let start = at + "crate::".len();
        if !code[start..].starts_with('{') {
            names.push((at, ident(start)));
            continue;
        }
        // the first identifier of every element of the group, at its top level
        let (mut depth, mut element_start) = (0usize, true);
        for (k, c) in code[start..].char_indices() {
            match c {
                '{' => {
                    depth += 1;
                    element_start = depth == 1;
                }
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                ',' if depth == 1 => element_start = true,
                c if element_start && (c.is_ascii_alphanumeric() || c == '_') => {
                    names.push((start + k, ident(start + k)));
                    element_start = false;
                }
                _ => {}
            }
        }
    }
    names
}

#[test]
fn grouped_paths_are_read_too() {
    let code = "use crate::{engine::Grid, run::{Problem, Summary}};\nuse crate::model::Film;";
    let names: Vec<String> = crate_paths(code).into_iter().map(|(_, n)| n).collect();
    assert_eq!(names, ["engine", "run", "model"]);
}

#[test]
fn no_layer_imports_from_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut upward = Vec::new();
    let mut seen = 0;
    for (rank, layer) in LAYERS.iter().enumerate() {
        let mut files = Vec::new();
        sources(&src.join(layer), &mut files);
        sources(&src.join(format!("{layer}.rs")), &mut files);
        assert!(!files.is_empty(), "layer {layer} has no sources");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            // comments dropped, lines kept: a group may span lines
            let code: String = text
                .lines()
                .map(|l| l.split("//").next().unwrap())
                .collect::<Vec<_>>()
                .join("\n");
            for (at, name) in crate_paths(&code) {
                seen += 1;
                if let Some(r) = LAYERS.iter().position(|l| *l == name) {
                    if r > rank {
                        let line = code[..at].matches('\n').count() + 1;
                        upward.push(format!("{}:{line}: {layer} uses {name}", f.display()));
                    }
                }
            }
        }
    }
    assert!(
        seen > 30,
        "only {seen} crate paths found: is the scan reading the sources?"
    );
    assert!(upward.is_empty(), "imports from a higher layer:\n{}", upward.join("\n"));
}
