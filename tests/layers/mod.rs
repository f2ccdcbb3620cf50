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

mod imports;

/// The sources under `src/` as (path relative to `src/`, text).
fn all_sources() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files
        .iter()
        .map(|f| {
            let name = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            (name, std::fs::read_to_string(f).unwrap())
        })
        .collect()
}

/// No circle of imports between the files of `src/`, library and binary (how the imports are
/// read is [`imports`]'s: a path names the deepest module file on it, a re-export is followed to
/// its source, and a module file's paths into its own subtree are the tree's structure, not
/// imports). Fails listing every cycle, `a.rs -> b.rs -> a.rs`, with the names each file takes
/// from the next.
#[test]
fn no_import_circle_between_files() {
    let (graph, unreached) = imports::Graph::new(&all_sources());
    assert!(
        unreached.is_empty(),
        "files no `mod` declaration reaches: {unreached:?}"
    );
    assert!(
        graph.edges.len() > 100,
        "only {} imports between files found: is the scan reading the sources?",
        graph.edges.len()
    );
    let cycles = graph.cycles(100);
    let described: Vec<String> = cycles.iter().map(|c| format!("  {}", graph.describe(c))).collect();
    assert!(
        cycles.is_empty(),
        "import circles between files of src/:\n{}",
        described.join("\n")
    );
}

/// The resolver on a small tree: groups, `self` in a group, `as`, `super::super::`, `self::`
/// into an inline module, a re-export followed to its source, a parent's paths into its own
/// subtree (no import), a child's `super::Y` of its parent, inline paths, `thinning::` in the
/// binary, both module-file styles, comments, strings and unit tests ignored; and the cycles it
/// finds.
#[test]
fn the_resolver_names_files_and_their_cycles() {
    let files = [
        ("lib.rs", "pub mod a;\npub mod b;\nmod c;"),
        (
            "a/mod.rs",
            "mod x;\npub mod y;\npub use x::X;\npub struct P;\nfn f() { y::deep::g() }",
        ),
        (
            "a/x.rs",
            "use super::P;\npub struct X(crate::c::Q);\n// use crate::b::Comment;\nconst S: &str = \"crate::b::S\";\n\
             #[cfg(test)]\nmod tests {\n    use crate::b::B;\n}",
        ),
        ("a/y.rs", "pub mod deep;"),
        (
            "a/y/deep.rs",
            "use super::super::{self as a, X};\nuse self::inner::Z;\nmod inner { pub struct Z; }\npub fn g() {}",
        ),
        (
            "b.rs",
            "use crate::{a::X, c::{self, Q}};\npub struct B;\nfn h() -> crate::a::P { todo!() }",
        ),
        ("c.rs", "pub use crate::a::x::X as Again;\npub struct Q(crate::b::B);"),
        ("main.rs", "mod cli;\nfn main() { cli::run() }"),
        ("cli.rs", "use thinning::a::X;\npub fn run() { thinning::b::B; }"),
    ];
    let sources: Vec<(String, String)> = files.iter().map(|(n, t)| (n.to_string(), t.to_string())).collect();
    let (graph, unreached) = imports::Graph::new(&sources);
    assert!(unreached.is_empty(), "{unreached:?}");
    let edges: Vec<String> = graph
        .edges
        .iter()
        .map(|((a, b), names)| {
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            format!("{} -> {}: {}", graph.name(*a), graph.name(*b), names.join(","))
        })
        .collect();
    let expected = [
        "a/x.rs -> a/mod.rs: P",
        "a/x.rs -> c.rs: Q",
        "a/y/deep.rs -> a/mod.rs: a",
        "a/y/deep.rs -> a/x.rs: X",
        "b.rs -> a/mod.rs: P",
        "b.rs -> a/x.rs: X",
        "b.rs -> c.rs: Q,c",
        "c.rs -> a/x.rs: X",
        "c.rs -> b.rs: B",
        "cli.rs -> a/x.rs: X",
        "cli.rs -> b.rs: B",
    ];
    assert_eq!(edges, expected);
    let cycles: Vec<String> = graph.cycles(10).iter().map(|c| graph.describe(c)).collect();
    assert_eq!(
        cycles,
        [
            "a/x.rs -> c.rs -> a/x.rs\n    a/x.rs uses Q of c.rs\n    c.rs uses X of a/x.rs",
            "a/x.rs -> c.rs -> b.rs -> a/x.rs\n    a/x.rs uses Q of c.rs\n    c.rs uses B of b.rs\n    b.rs uses X of a/x.rs",
            "b.rs -> c.rs -> b.rs\n    b.rs uses Q, c of c.rs\n    c.rs uses B of b.rs",
        ]
    );
}
