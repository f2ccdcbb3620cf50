//! The tree shows the layers: no module of the library imports from a layer above its own
//! (the order of the crate docs). Reads the sources; a `crate::LAYER` path in code (not in
//! comments) of a lower layer fails, naming the file and the line.

use std::path::{Path, PathBuf};

/// Lowest first, as in `src/lib.rs`.
const LAYERS: [&str; 9] = [
    "model",
    "protocol",
    "engine",
    "diagnostics",
    "run",
    "scene",
    "study",
    "io",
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
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap();
                for (at, _) in code.match_indices("crate::") {
                    seen += 1;
                    let name: String = code[at + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if let Some(r) = LAYERS.iter().position(|l| *l == name) {
                        if r > rank {
                            upward.push(format!("{}:{}: {layer} uses {name}", f.display(), i + 1));
                        }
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
