//! The import graph between the source files of the library and of the binary.
//!
//! Files: each file's module comes from the `mod NAME;` declarations followed from `lib.rs` (the
//! library) and `main.rs` (the binary), `NAME.rs` or `NAME/mod.rs` beside the declaring module;
//! a file's inline `mod NAME { .. }` blocks are modules inside that file. Unit tests (a module
//! under `#[cfg(test)]`, inline or in its own file) are not part of the graph: they are not
//! compiled into the crate, and a test may well reach its own file through a table that lists
//! it.
//!
//! Imports: every path in code (comments and literals dropped) that starts at `crate::`,
//! `super::` (`super::super::`), `self::`, a submodule or re-exported name of the module it is
//! in, or, in the binary, `thinning::` (the library's root): `use` trees with their groups, and
//! paths inline in code (`crate::a::b::f(..)`). A path names the deepest module file on it
//! (`crate::engine::flow::Flow` names `engine/flow.rs`); a name that a module file re-exports
//! (`pub use`) is followed to the file it comes from, so `crate::engine::Flow` names
//! `engine/flow.rs` too, and a child's `super::Y` names the file that defines `Y`.
//!
//! The module tree's own structure is no import: a module file's paths into its own subtree
//! (`mod x;`, a re-export `pub use x::Y`, a table or a dispatch `x::run(..)` of its submodules)
//! are how a module is made of its submodules, the parent above its children. The other way,
//! a child's `super::Y` of an item its parent defines, is an import, and so is every path
//! sideways (between files neither of which is the other's ancestor) and every `pub use` of
//! an item outside the file's own subtree. So a parent and its children are never a circle,
//! two siblings that import each other are, and so is a child that imports a file which
//! imports the child's parent. A file's paths to itself are dropped.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::ops::Range;

/// Which crate a file belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Crate {
    Lib,
    Bin,
}

/// A module: its crate and its path from the crate's root.
type Module = (Crate, Vec<String>);

/// One source file.
struct File {
    /// the path relative to `src/`
    name: String,
    /// its module
    module: Module,
    /// the text with comments and literals blanked (offsets kept)
    code: String,
    /// its inline modules: the span of each block and its name
    inline: Vec<(Range<usize>, String)>,
    /// the spans of its inline `#[cfg(test)]` modules
    tests: Vec<Range<usize>>,
    /// the whole file is a `#[cfg(test)]` module
    test: bool,
}

/// A path found in a file.
struct Found {
    /// the segments as written (`super`, `crate`, ...)
    path: Vec<String>,
    /// the name it brings in where it is a `use` (`as` applied), else the last segment
    name: String,
    /// where it starts
    at: usize,
    /// a `pub` (or `pub(..)`) `use`
    public: bool,
}

/// The files and the imports between them.
pub struct Graph {
    files: Vec<File>,
    /// the file of each module that has one
    modules: HashMap<Module, usize>,
    /// per file: each name it re-exports and the (rooted) path it comes from
    reexports: Vec<HashMap<String, Module>>,
    /// (importer, imported): the names that tie them
    pub edges: BTreeMap<(usize, usize), BTreeSet<String>>,
}

/// Is `b` a byte of an identifier?
fn ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// `text` with comments, strings and character literals blanked by spaces (newlines kept), so
/// that offsets into it are offsets into `text`.
pub fn strip(text: &str) -> String {
    let s = text.as_bytes();
    let mut out = s.to_vec();
    let mut i = 0;
    let blank = |out: &mut Vec<u8>, r: Range<usize>| {
        for b in &mut out[r] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    };
    while i < s.len() {
        let end = literal_end(s, i);
        if end > i {
            blank(&mut out, i..end);
            i = end;
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).expect("only ASCII bytes are replaced, by spaces")
}

/// The end of the comment or literal that starts at `i`, or `i` if none does.
fn literal_end(s: &[u8], i: usize) -> usize {
    let at = |k: usize| s.get(k).copied().unwrap_or(0);
    match (at(i), at(i + 1)) {
        (b'/', b'/') => s[i..].iter().position(|&b| b == b'\n').map_or(s.len(), |k| i + k),
        (b'/', b'*') => block_comment_end(s, i),
        (b'"', _) => quoted_end(s, i + 1, b'"'),
        (b'\'', b'\\') => quoted_end(s, i + 1, b'\''),
        (b'\'', _) => {
            // a character literal, or a lifetime (no closing quote after one character)
            let width = std::str::from_utf8(&s[i + 1..])
                .ok()
                .and_then(|t| t.chars().next())
                .map_or(1, char::len_utf8);
            if at(i + 1 + width) == b'\'' {
                i + 2 + width
            } else {
                i
            }
        }
        (b'r', b'"' | b'#')
            if i == 0 || !ident_byte(at(i - 1)) || (at(i - 1) == b'b' && !ident_byte(at(i.wrapping_sub(2)))) =>
        {
            raw_end(s, i + 1)
        }
        _ => i,
    }
}

/// The end of a (nested) block comment starting at `i`.
fn block_comment_end(s: &[u8], i: usize) -> usize {
    let (mut depth, mut k) = (0usize, i);
    while k + 1 < s.len() {
        match (s[k], s[k + 1]) {
            (b'/', b'*') => (depth, k) = (depth + 1, k + 2),
            (b'*', b'/') => {
                (depth, k) = (depth - 1, k + 2);
                if depth == 0 {
                    return k;
                }
            }
            _ => k += 1,
        }
    }
    s.len()
}

/// The end of a literal whose body starts at `k` and closes with `close` (backslash escapes).
fn quoted_end(s: &[u8], mut k: usize, close: u8) -> usize {
    while k < s.len() {
        match s[k] {
            b'\\' => k += 2,
            b if b == close => return k + 1,
            _ => k += 1,
        }
    }
    s.len()
}

/// The end of a raw string whose hashes (or opening quote) start at `k`; `k - 1` if this is no
/// raw string (an identifier `r`).
fn raw_end(s: &[u8], k: usize) -> usize {
    let hashes = s[k..].iter().take_while(|&&b| b == b'#').count();
    if s.get(k + hashes) != Some(&b'"') {
        return k - 1;
    }
    let close: Vec<u8> = std::iter::once(b'"').chain(std::iter::repeat_n(b'#', hashes)).collect();
    let body = k + hashes + 1;
    s[body..]
        .windows(close.len())
        .position(|w| w == close.as_slice())
        .map_or(s.len(), |p| body + p + close.len())
}

/// The identifier at `i` (empty if none).
fn ident(s: &[u8], i: usize) -> &str {
    let n = s[i..].iter().take_while(|&&b| ident_byte(b)).count();
    std::str::from_utf8(&s[i..i + n]).expect("ASCII")
}

fn skip_space(s: &[u8], mut i: usize) -> usize {
    while i < s.len() && s[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// Parse the use tree (or plain path) at `i` below `prefix`: `a::b::{c, d::{self, e as f}}`
/// gives `a::b::c` (name c), `a::b::d` (name d: `self` is the group's prefix) and `a::b::d::e`
/// (name f); `*` is kept as a segment. A `::<` (turbofish) ends the path. Returns the end.
fn tree(s: &[u8], i: usize, prefix: &[String], out: &mut Vec<(Vec<String>, String)>) -> usize {
    let mut i = skip_space(s, i);
    if s.get(i) == Some(&b'{') {
        i += 1;
        loop {
            i = skip_space(s, i);
            match s.get(i) {
                None => return i,
                Some(b'}') => return i + 1,
                Some(b',') => i += 1,
                Some(_) => i = tree(s, i, prefix, out),
            }
        }
    }
    let segment = if s.get(i) == Some(&b'*') { "*" } else { ident(s, i) };
    if segment.is_empty() {
        return i + 1;
    }
    i += segment.len();
    let mut path = prefix.to_vec();
    if segment != "self" || prefix.is_empty() {
        path.push(segment.to_string());
    }
    let j = skip_space(s, i);
    if s[j..].starts_with(b"::") && s.get(skip_space(s, j + 2)) != Some(&b'<') {
        return tree(s, j + 2, &path, out);
    }
    let mut name = path.last().cloned().unwrap_or_default();
    if ident(s, j) == "as" {
        let k = skip_space(s, j + 2);
        name = ident(s, k).to_string();
        i = k + name.len();
    }
    out.push((path, name));
    i
}

/// The paths in `code` that may name a module: every `use` tree, and every path inline that
/// starts at an identifier followed by `::` (not itself after `::` or `.`).
fn paths(code: &str) -> Vec<Found> {
    let s = code.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let word = ident(s, i);
        let starts = !word.is_empty() && (i == 0 || !ident_byte(s[i - 1]));
        if !starts {
            i += word.len().max(1);
            continue;
        }
        let before = code[..i].trim_end();
        let continued = before.ends_with("::") || before.ends_with('.');
        let after = skip_space(s, i + word.len());
        let (start, public) = if word == "use" {
            (
                after,
                before.ends_with("pub") || (before.ends_with(')') && public_paren(before)),
            )
        } else if !continued && s[after..].starts_with(b"::") {
            (i, false)
        } else {
            i += word.len();
            continue;
        };
        let mut trees = Vec::new();
        let end = tree(s, start, &[], &mut trees);
        found.extend(trees.into_iter().map(|(path, name)| Found {
            path,
            name,
            at: start,
            public,
        }));
        i = end.max(i + word.len());
    }
    found
}

/// Does `before` (ending in `)`) end in a visibility `pub(..)`?
fn public_paren(before: &str) -> bool {
    before
        .rfind('(')
        .is_some_and(|k| before[..k].trim_end().ends_with("pub"))
}

/// The modules `code` declares: those in files (`mod NAME;` outside inline modules), whether
/// each is under `#[cfg(test)]`; and the spans of its inline modules, of which those under
/// `#[cfg(test)]` also apart.
type Declarations = (Vec<(String, bool)>, Vec<(Range<usize>, String)>, Vec<Range<usize>>);

fn declarations(code: &str) -> Declarations {
    let s = code.as_bytes();
    let (mut files, mut inline, mut tests) = (Vec::new(), Vec::new(), Vec::new());
    for (at, _) in code.match_indices("mod") {
        if (at > 0 && ident_byte(s[at - 1])) || s.get(at + 3).is_none_or(|&b| ident_byte(b)) {
            continue;
        }
        let k = skip_space(s, at + 3);
        let name = ident(s, k).to_string();
        let next = skip_space(s, k + name.len());
        let test = code[..at]
            .trim_end()
            .trim_end_matches("pub")
            .trim_end()
            .ends_with("#[cfg(test)]");
        match s.get(next) {
            Some(b';') if !name.is_empty() && !inside(&inline, at) => files.push((name, test)),
            Some(b'{') if !name.is_empty() => {
                let span = next..block_end(s, next);
                if test {
                    tests.push(span.clone());
                }
                inline.push((span, name));
            }
            _ => {}
        }
    }
    (files, inline, tests)
}

/// The end of the `{ .. }` block opened at `i`.
fn block_end(s: &[u8], i: usize) -> usize {
    let mut depth = 0usize;
    for (k, &b) in s.iter().enumerate().skip(i) {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    s.len()
}

fn inside(inline: &[(Range<usize>, String)], at: usize) -> bool {
    inline.iter().any(|(r, _)| r.contains(&at))
}

impl Graph {
    /// The graph of `sources`, (path relative to `src/`, text): the files reached from `lib.rs`
    /// and `main.rs`, and the names of those not reached.
    pub fn new(sources: &[(String, String)]) -> (Self, Vec<String>) {
        let texts: HashMap<&str, &str> = sources.iter().map(|(n, t)| (n.as_str(), t.as_str())).collect();
        let mut graph = Graph {
            files: Vec::new(),
            modules: HashMap::new(),
            reexports: Vec::new(),
            edges: BTreeMap::new(),
        };
        for (root, krate) in [("lib.rs", Crate::Lib), ("main.rs", Crate::Bin)] {
            if texts.contains_key(root) {
                graph.add(&texts, root, (krate, Vec::new()), false);
            }
        }
        let reached: BTreeSet<&str> = graph.files.iter().map(|f| f.name.as_str()).collect();
        let unreached = texts
            .keys()
            .filter(|n| !reached.contains(*n))
            .map(|n| n.to_string())
            .collect();
        graph.collect_reexports();
        graph.collect_edges();
        (graph, unreached)
    }

    /// Add the file `name` as `module` (a `test` module or not), then its submodules' files.
    fn add(&mut self, texts: &HashMap<&str, &str>, name: &str, module: Module, test: bool) {
        let code = strip(texts[name]);
        let (children, inline, tests) = declarations(&code);
        let dir = match name.rsplit_once('/') {
            _ if name == "lib.rs" || name == "main.rs" => String::new(),
            Some((dir, "mod.rs")) => format!("{dir}/"),
            _ => format!("{}/", name.trim_end_matches(".rs")),
        };
        self.modules.insert(module.clone(), self.files.len());
        self.files.push(File {
            name: name.to_string(),
            module: module.clone(),
            code,
            inline,
            tests,
            test,
        });
        for (child, child_test) in children {
            let (flat, nested) = (format!("{dir}{child}.rs"), format!("{dir}{child}/mod.rs"));
            let Some(file) = [flat, nested].into_iter().find(|f| texts.contains_key(f.as_str())) else {
                continue;
            };
            let mut path = module.1.clone();
            path.push(child);
            self.add(texts, &file, (module.0, path), test || child_test);
        }
    }

    /// The module at offset `at` of file `f`: its own, and the inline modules around `at`.
    fn module_at(&self, f: usize, at: usize) -> Module {
        let file = &self.files[f];
        let mut module = file.module.clone();
        let mut around: Vec<&(Range<usize>, String)> = file.inline.iter().filter(|(r, _)| r.contains(&at)).collect();
        around.sort_by_key(|(r, _)| r.start);
        module.1.extend(around.into_iter().map(|(_, n)| n.clone()));
        module
    }

    /// `path` from the crate's root, as written at offset `at` of file `f`; `None` for a path
    /// that does not start in this crate (another crate, a type's associated item).
    fn rooted(&self, f: usize, at: usize, path: &[String]) -> Option<Module> {
        let (krate, mut here) = self.module_at(f, at);
        let first = path[0].as_str();
        let rest = |k: usize| path[k..].to_vec();
        Some(match first {
            "crate" => (krate, rest(1)),
            "thinning" if krate == Crate::Bin => (Crate::Lib, rest(1)),
            "self" => (krate, [here, rest(1)].concat()),
            "super" => {
                let supers = path.iter().take_while(|s| *s == "super").count();
                here.truncate(here.len().checked_sub(supers)?);
                (krate, [here, rest(supers)].concat())
            }
            _ => {
                let local = self.is_local(f, (krate, here.clone()), first);
                return local.then(|| (krate, [here, path.to_vec()].concat()));
            }
        })
    }

    /// Is `name` a submodule of `module` (in file `f`), or a name file `f` re-exports?
    fn is_local(&self, f: usize, module: Module, name: &str) -> bool {
        let mut child = module.clone();
        child.1.push(name.to_string());
        let inline_child = self.files[f].inline.iter().any(|(_, n)| n == name) && module == self.files[f].module;
        self.modules.contains_key(&child) || inline_child || self.reexports.get(f).is_some_and(|r| r.contains_key(name))
    }

    /// Each file's re-exported names and where they come from. The names are gathered first, so
    /// that one re-export may start at another (`pub use colormap::Colormap` after
    /// `pub use crate::io::colormap`).
    fn collect_reexports(&mut self) {
        let public: Vec<Vec<Found>> = (0..self.files.len())
            .map(|f| {
                let file = &self.files[f];
                paths(&file.code)
                    .into_iter()
                    .filter(|p| p.public && !inside(&file.inline, p.at))
                    .collect()
            })
            .collect();
        self.reexports = public
            .iter()
            .map(|found| {
                found
                    .iter()
                    .map(|p| (p.name.clone(), (Crate::Lib, Vec::new())))
                    .collect()
            })
            .collect();
        for (f, found) in public.iter().enumerate() {
            let rooted: HashMap<String, Module> = found
                .iter()
                .filter_map(|p| Some((p.name.clone(), self.rooted(f, p.at, &p.path)?)))
                .collect();
            self.reexports[f] = rooted;
        }
    }

    /// The file a rooted path names and the name it reaches there: the deepest module file on
    /// it, through the re-exports of each module file it passes.
    fn resolve(&self, (krate, path): &Module, hops: usize) -> (usize, String) {
        let k = (0..=path.len())
            .rev()
            .find(|&k| self.modules.contains_key(&(*krate, path[..k].to_vec())))
            .expect("a crate's root is a module file");
        let file = self.modules[&(*krate, path[..k].to_vec())];
        if let (Some(name), true) = (path.get(k), hops < 16) {
            if let Some((to_crate, to_path)) = self.reexports[file].get(name) {
                let through = [to_path.as_slice(), &path[k + 1..]].concat();
                return self.resolve(&(*to_crate, through), hops + 1);
            }
        }
        let name = path
            .get(k)
            .or(path.last())
            .cloned()
            .unwrap_or_else(|| "crate".to_string());
        (file, name)
    }

    /// Is file `to` in the subtree of file `from`'s module (below it)?
    fn below(&self, from: usize, to: usize) -> bool {
        let (a, b) = (&self.files[from].module, &self.files[to].module);
        a.0 == b.0 && b.1.len() > a.1.len() && b.1.starts_with(&a.1)
    }

    /// Every import between two files, with the names that tie them.
    fn collect_edges(&mut self) {
        let mut edges: BTreeMap<(usize, usize), BTreeSet<String>> = BTreeMap::new();
        for f in 0..self.files.len() {
            let file = &self.files[f];
            if file.test {
                continue;
            }
            let code: Vec<Found> = paths(&file.code)
                .into_iter()
                .filter(|p| !file.tests.iter().any(|t| t.contains(&p.at)))
                .collect();
            for p in code {
                let Some(rooted) = self.rooted(f, p.at, &p.path) else {
                    continue;
                };
                let (to, name) = self.resolve(&rooted, 0);
                if to != f && !self.below(f, to) {
                    edges.entry((f, to)).or_default().insert(name);
                }
            }
        }
        self.edges = edges;
    }

    /// The name of file `f`, relative to `src/`.
    pub fn name(&self, f: usize) -> &str {
        &self.files[f].name
    }

    /// Every elementary cycle (at most `limit`), each as its files from its lowest index on, the
    /// first not repeated.
    pub fn cycles(&self, limit: usize) -> Vec<Vec<usize>> {
        let mut next: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for &(a, b) in self.edges.keys() {
            next.entry(a).or_default().push(b);
        }
        let mut cycles = Vec::new();
        for start in 0..self.files.len() {
            let mut path = vec![start];
            walk(&next, start, &mut path, &mut cycles, limit);
        }
        cycles
    }

    /// A cycle as `a.rs -> b.rs -> a.rs`, then one line per import with its names.
    pub fn describe(&self, cycle: &[usize]) -> String {
        let mut files: Vec<&str> = cycle.iter().map(|&f| self.name(f)).collect();
        files.push(self.name(cycle[0]));
        let mut text = files.join(" -> ");
        for (k, &a) in cycle.iter().enumerate() {
            let b = cycle[(k + 1) % cycle.len()];
            let names: Vec<&str> = self.edges[&(a, b)].iter().map(String::as_str).collect();
            text.push_str(&format!(
                "\n    {} uses {} of {}",
                self.name(a),
                names.join(", "),
                self.name(b)
            ));
        }
        text
    }
}

/// Extend `path` (from `start`) through nodes above `start`, recording each return to `start`.
fn walk(
    next: &BTreeMap<usize, Vec<usize>>,
    start: usize,
    path: &mut Vec<usize>,
    cycles: &mut Vec<Vec<usize>>,
    limit: usize,
) {
    let last = *path.last().expect("the path holds its start");
    for &to in next.get(&last).map_or(&[][..], Vec::as_slice) {
        if cycles.len() >= limit {
            return;
        }
        if to == start {
            cycles.push(path.clone());
        } else if to > start && !path.contains(&to) {
            path.push(to);
            walk(next, start, path, cycles, limit);
            path.pop();
        }
    }
}
