//! The layering of `ARCHITECTURE.md`, checked against the source: no module imports one of a higher
//! layer, no import circles between the top-level modules, no library file over the size limit, and
//! nothing below `cli` prints.
//!
//! The layers are read from the `layers` block of `ARCHITECTURE.md`, so the document and this check
//! cannot disagree.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::support::root;

/// The most lines of non-test code a library file may have.
const MAX_LINES: usize = 600;

/// `(layer name, modules)` from the bottom, as `ARCHITECTURE.md` lists them.
fn layers() -> Vec<(String, Vec<String>)> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let start = text
        .find("```text layers")
        .expect("ARCHITECTURE.md has a ```text layers block");
    let body = &text[start..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let body = &body[..body.find("```").unwrap()];
    let mut out = Vec::new();
    for line in body.lines().filter(|l| !l.trim().is_empty()) {
        // `N  name  module module …  # comment`
        let line = line.split('#').next().unwrap();
        let mut words = line.split_whitespace();
        let _rank = words.next().unwrap();
        let name = words.next().unwrap().to_string();
        out.push((name, words.map(str::to_string).collect()));
    }
    out
}

/// Every `.rs` file under `dir` but the `tests.rs` test modules.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") && !p.ends_with("tests.rs") {
            // `tests.rs` files are `#[cfg(test)] mod tests;`: test code.
            out.push(p);
        }
    }
}

/// The module path of a file under `src/`: `src/a/b.rs` → `[a, b]`, `src/a/mod.rs` → `[a]`.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        parts.pop();
    }
    parts
}

/// The code of a file without comments and without its `#[cfg(test)]` modules.
fn code_lines(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(l) = lines.next() {
        let t = l.trim_start();
        if t.starts_with("#[cfg(test)]") {
            // Skip the item that follows: one line (`mod tests;`), or up to its closing brace at the
            // same indentation.
            let indent = l.len() - t.len();
            let closing = format!("{}}}", " ".repeat(indent));
            if lines.peek().is_some_and(|m| m.trim_end().ends_with(';')) {
                lines.next();
                continue;
            }
            for m in lines.by_ref() {
                if m == closing || m.trim_end() == closing {
                    break;
                }
            }
            continue;
        }
        if t.starts_with("//") || t.is_empty() {
            continue;
        }
        out.push(l);
    }
    out
}

/// The top-level modules a file refers to (`crate::x`, `super::…` leading out of its module, and the
/// `whipple::x` of the binary), other than its own.
fn references(module: &[String], code: &[&str], binary: bool) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let prefix = if binary { "whipple::" } else { "crate::" };
    // One line of code, so that a path or a `use` group split over lines reads as one.
    let joined = normalize(&code.join(" "));
    for l in [joined.as_str()] {
        let mut rest = l;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if name.is_empty() {
                // `use crate::{a, b::c}`: every name directly inside the braces.
                if let Some(group) = rest.strip_prefix('{') {
                    let mut depth = 0;
                    let mut word = String::new();
                    let mut at_start = true;
                    for c in group.chars() {
                        match c {
                            '{' => depth += 1,
                            '}' if depth == 0 => break,
                            '}' => depth -= 1,
                            ',' if depth == 0 => at_start = true,
                            c if (c.is_alphanumeric() || c == '_') && at_start && depth == 0 => {
                                word.push(c)
                            }
                            _ => {
                                if !word.is_empty() {
                                    out.insert(std::mem::take(&mut word));
                                    at_start = false;
                                }
                            }
                        }
                    }
                    if !word.is_empty() {
                        out.insert(word);
                    }
                }
            } else {
                out.insert(name);
            }
        }
        // `super::super::x` out of a nested module.
        let mut rest = l;
        while let Some(i) = rest.find("super::") {
            let mut depth = 0;
            let mut r = &rest[i..];
            while let Some(s) = r.strip_prefix("super::") {
                depth += 1;
                r = s;
            }
            rest = r;
            if depth >= module.len() {
                let name: String = r
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    if let Some(own) = module.first() {
        out.remove(own);
    }
    out
}

/// `code` with every run of whitespace made one space, and none after `::`, `{` or `,` or before `}`
/// or `,`: `crate::{\n    a,\n    b::c,\n}` becomes `crate::{a,b::c}`.
fn normalize(code: &str) -> String {
    let words: Vec<&str> = code.split_whitespace().collect();
    let mut out = String::with_capacity(code.len());
    for w in words {
        let glue = out.ends_with("::")
            || out.ends_with('{')
            || out.ends_with(',')
            || w.starts_with('}')
            || w.starts_with(',')
            || w.starts_with("::");
        if !out.is_empty() && !glue {
            out.push(' ');
        }
        out.push_str(w);
    }
    out
}

/// `module → modules it refers to`, for the library's top-level modules, with where each reference
/// stands (for messages).
fn graph(rank: &BTreeMap<String, usize>) -> BTreeMap<String, BTreeMap<String, String>> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let module = module_path(rel);
        let binary = rel.starts_with("cli") || rel == Path::new("main.rs");
        let top = if binary {
            "cli".to_string()
        } else {
            match module.first() {
                Some(m) => m.clone(),
                None => continue, // lib.rs
            }
        };
        let text = std::fs::read_to_string(&f).unwrap();
        let code = code_lines(&text);
        for r in references(&module, &code, binary) {
            if rank.contains_key(&r) {
                g.entry(top.clone())
                    .or_default()
                    .entry(r)
                    .or_insert_with(|| rel.display().to_string());
            }
        }
        g.entry(top).or_default();
    }
    g
}

#[test]
fn no_module_imports_a_higher_layer() {
    let layers = layers();
    let mut rank = BTreeMap::new();
    for (i, (_, modules)) in layers.iter().enumerate() {
        for m in modules {
            assert!(rank.insert(m.clone(), i).is_none(), "{m} is in two layers");
        }
    }
    let g = graph(&rank);
    // Every library module is placed in a layer.
    for m in g.keys() {
        assert!(
            rank.contains_key(m),
            "module `{m}` is in no layer of ARCHITECTURE.md"
        );
    }
    let mut upward = Vec::new();
    for (m, refs) in &g {
        for (r, file) in refs {
            if rank[r] > rank[m] {
                upward.push(format!(
                    "{file}: `{m}` ({}) imports `{r}` ({})",
                    layers[rank[m]].0, layers[rank[r]].0
                ));
            }
        }
    }
    assert!(upward.is_empty(), "upward imports:\n{}", upward.join("\n"));
}

#[test]
fn no_import_circles_between_modules() {
    let rank: BTreeMap<String, usize> = layers()
        .into_iter()
        .enumerate()
        .flat_map(|(i, (_, ms))| ms.into_iter().map(move |m| (m, i)))
        .collect();
    let g = graph(&rank);
    // Depth-first search for a back edge.
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeMap<String, String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = stack.iter().position(|s| s == m) {
            let mut cycle = stack[at..].to_vec();
            cycle.push(m.to_string());
            return Some(cycle);
        }
        if done.contains(m) {
            return None;
        }
        stack.push(m.to_string());
        for r in g.get(m).into_iter().flat_map(|refs| refs.keys()) {
            if let Some(c) = visit(r, g, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        if let Some(cycle) = visit(m, &g, &mut Vec::new(), &mut done) {
            panic!("import circle: {}", cycle.join(" → "));
        }
    }
}

#[test]
fn no_library_file_is_over_the_size_limit() {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut long = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let n = code_lines(&text).len();
        if n > MAX_LINES {
            long.push(format!("{}: {n} lines of code", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines of non-test code (comments and blank lines not counted):\n{}",
        long.join("\n")
    );
}

#[test]
fn nothing_below_cli_prints_or_reads_the_environment() {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let forbidden = [
        "println!",
        "eprintln!",
        "print!(",
        "eprint!(",
        "std::io::stdout",
        "std::io::stderr",
        "std::io::stdin",
        "io::stdout()",
        "io::stderr()",
        "io::stdin()",
        "std::env::var",
        "env::var(",
        "env::args",
    ];
    let mut found = Vec::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        if rel.starts_with("cli") || rel == Path::new("main.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for l in code_lines(&text) {
            for word in forbidden {
                if l.contains(word) {
                    found.push(format!("{}: {}", rel.display(), l.trim()));
                }
            }
        }
    }
    assert!(found.is_empty(), "the engine prints:\n{}", found.join("\n"));
}

#[test]
fn the_checker_sees_grouped_and_relative_imports() {
    let code = [
        "use crate::{bike::Bike, poly};",
        "let x = super::super::output::Status::Ok;",
        "use foo_crate::ignored;",
    ];
    let module = ["study".to_string(), "plot".to_string()];
    let refs = references(&module, &code, false);
    let want: BTreeSet<String> = ["bike", "poly", "output"].map(String::from).into();
    assert_eq!(refs, want);
    let code = [
        "#[cfg(test)]",
        "mod tests {",
        "    use crate::run;",
        "}",
        "fn f() {}",
    ];
    assert_eq!(code_lines(&code.join("\n")), vec!["fn f() {}"]);
}

/// A file's node in the graph of its folder: `mod` for `mod.rs`, the file's name for `x.rs`, the
/// folder's name for every file under a subfolder.
type Node = String;

/// `file → (file it refers to → the names that tie them)`, for the files (and subfolders) of one
/// folder.
type Siblings = BTreeMap<Node, BTreeMap<Node, BTreeSet<String>>>;

/// The names of the items a file defines at its top level (`fn`, `struct`, `enum`, `const`,
/// `static`, `type`, `trait`, `mod`, `union`, `macro_rules!`), from its code lines.
fn top_level_items(code: &[&str]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for l in code {
        if l.starts_with(|c: char| c.is_whitespace()) {
            continue;
        }
        let mut words: Vec<&str> = l
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '!'))
            .filter(|w| !w.is_empty())
            .collect();
        // `pub`, `pub(crate)`, `pub(super)`, `const fn`, `async fn`, `unsafe fn`…
        while words.first().is_some_and(|w| {
            [
                "pub", "crate", "super", "self", "in", "async", "unsafe", "extern",
            ]
            .contains(w)
        }) {
            words.remove(0);
        }
        if words.first() == Some(&"const") && words.get(1) == Some(&"fn") {
            words.remove(0);
        }
        let kinds = [
            "fn", "struct", "enum", "const", "static", "type", "trait", "mod", "union",
        ];
        match (words.first(), words.get(1)) {
            (Some(k), Some(name)) if kinds.contains(k) => {
                out.insert(name.trim_end_matches('!').to_string());
            }
            (Some(&"macro_rules!"), Some(name)) => {
                out.insert(name.to_string());
            }
            _ => {}
        }
    }
    out
}

/// The first path segment and the rest of a path written at `rest` (`a::b::C` → `a`, `Some(b)`), or
/// every element of a group (`{a, b::c}` → `a`, `b`).
fn path_heads(rest: &str) -> Vec<(String, Option<String>)> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let one = |s: &str| -> (String, Option<String>) {
        let head = ident(s);
        let next = s[head.len()..]
            .strip_prefix("::")
            .map(ident)
            .filter(|n| !n.is_empty());
        (head, next)
    };
    let Some(group) = rest.strip_prefix('{') else {
        let h = one(rest);
        return if h.0.is_empty() { vec![] } else { vec![h] };
    };
    // The elements directly inside the braces.
    let mut out = Vec::new();
    let mut depth = 0;
    let mut start = 0;
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                out.push(one(group[start..i].trim_start()));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(one(group[start..i].trim_start()));
                start = i + 1;
            }
            _ => {}
        }
    }
    out.retain(|(h, _)| !h.is_empty());
    out
}

/// Whether `text[..i]` ends inside a longer name or path (`xcrate::`, `a::super::`, `foo_log::`).
fn inside_a_name(text: &str, i: usize) -> bool {
    let before = &text[..i];
    before.ends_with("::")
        || before
            .chars()
            .last()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
}

/// `text` without the contents of its string literals (`"…"`, `r#"…"#`), so that words in
/// messages are no references.
fn without_strings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        // `'"'` and `'\"'` are characters, not strings.
        if text[i..].starts_with("'\"'") {
            i += 3;
            continue;
        }
        if text[i..].starts_with("'\\\"'") {
            i += 4;
            continue;
        }
        if b[i] == b'"' {
            let raw = out.ends_with("r#") || out.ends_with('r');
            let hashes = if out.ends_with("r#") { "\"#" } else { "\"" };
            let end = if raw && hashes == "\"#" {
                text[i + 1..].find(hashes).map(|j| i + 1 + j + 1)
            } else {
                let mut j = i + 1;
                while j < b.len() && b[j] != b'"' {
                    j += if b[j] == b'\\' && !raw { 2 } else { 1 };
                }
                Some(j)
            };
            out.push_str("\"\"");
            i = end.map_or(b.len(), |e| e + 1);
            continue;
        }
        let c = text[i..].chars().next().unwrap();
        out.push(c);
        i += c.len_utf8();
    }
    out
}

/// The words (names) of `text`.
fn words(text: &str) -> BTreeSet<&str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .collect()
}

/// The top-level items of a `mod.rs`, each with its code (normalized, without strings), and the
/// names its `use` declarations bring in, with the path they come from (`use a::{B, c::D as E}` →
/// `B: a::B`, `E: a::c::D`).
fn mod_items(code: &[&str]) -> (BTreeMap<String, String>, BTreeMap<String, String>) {
    let mut items: BTreeMap<String, String> = BTreeMap::new();
    let mut imports = BTreeMap::new();
    let mut current = String::new();
    let mut lines = code.iter();
    while let Some(l) = lines.next() {
        let top = !l.starts_with(|c: char| c.is_whitespace());
        let t = l.trim_start();
        let decl = t
            .strip_prefix("pub(crate) ")
            .or_else(|| t.strip_prefix("pub(super) "))
            .or_else(|| t.strip_prefix("pub "))
            .unwrap_or(t);
        if top && decl.starts_with("use ") {
            let mut text = decl["use ".len()..].to_string();
            while !text.contains(';') {
                match lines.next() {
                    Some(m) => text.push_str(m),
                    None => break,
                }
            }
            let text = normalize(text.trim_end_matches(';'));
            used_names(&text, "", &mut imports);
            continue;
        }
        if top && (decl.starts_with("mod ") && decl.ends_with(';')) {
            continue;
        }
        if top {
            if let Some(name) = top_level_items(&[l]).into_iter().next() {
                current = name;
            } else if let Some(rest) = decl.strip_prefix("impl") {
                // `impl<'a> Trait for Type<'a> {`: the methods go with the type.
                let mut head = rest.split('{').next().unwrap_or("").trim_start();
                if head.starts_with('<') {
                    // Skip the generics: `<'a, T: X<Y>>`.
                    let mut depth = 0;
                    let end = head.char_indices().find(|&(_, c)| {
                        depth += match c {
                            '<' => 1,
                            '>' => -1,
                            _ => 0,
                        };
                        depth == 0
                    });
                    head = &head[end.map_or(head.len(), |(i, _)| i + 1)..];
                }
                let head = head.rsplit(" for ").next().unwrap_or(head).trim_start();
                let name: String = head
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                // Its own node: taking a type takes not its methods.
                current = format!("impl {name}");
            }
        }
        let body = items.entry(current.clone()).or_default();
        body.push(' ');
        body.push_str(l);
    }
    for body in items.values_mut() {
        *body = normalize(&without_strings(body));
    }
    (items, imports)
}

/// The local names a `use` tree brings in, each with its full path: `a::{B, c::D as E}` →
/// `B: a::B`, `E: a::c::D`.
fn used_names(tree: &str, prefix: &str, out: &mut BTreeMap<String, String>) {
    let tree = tree.trim();
    if let Some(i) = tree.find('{') {
        let base = format!("{prefix}{}", &tree[..i]);
        let inner = &tree[i + 1..tree.rfind('}').unwrap_or(tree.len())];
        let mut depth = 0;
        let mut start = 0;
        for (j, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    used_names(&inner[start..j], &base, out);
                    start = j + 1;
                }
                _ => {}
            }
        }
        used_names(&inner[start..], &base, out);
        return;
    }
    if tree.is_empty() || tree.ends_with('*') {
        return;
    }
    let (path, alias) = match tree.split_once(" as ") {
        Some((p, a)) => (p.trim(), a.trim()),
        None => (tree, tree.rsplit("::").next().unwrap_or(tree)),
    };
    let path = format!("{prefix}{path}");
    let alias = if alias == "self" {
        path.trim_end_matches("::self")
            .rsplit("::")
            .next()
            .unwrap_or("")
    } else {
        alias
    };
    if alias != "_" {
        out.insert(
            alias.to_string(),
            path.trim_end_matches("::self").to_string(),
        );
    }
}

/// The graph of the files of the folder with module path `folder`: `files` are `(module path of
/// the file, its code lines)` for every file under the folder. A node is a file of the folder
/// (`a.rs`), a subfolder with all its files (`sub/`), or one top-level item of the folder's
/// `mod.rs` (`mod.rs:Name`, its `impl` blocks included; `mod.rs` for code outside a named item):
/// a child may take an item of `mod.rs` that takes nothing from the child. An `impl` block is a node
/// of its own (`mod.rs:impl Name`): a file that takes a type needs not its methods.
///
/// An edge `a → b` for each path of `a` that leads to `b`'s module (`super::b::…`,
/// `crate::m::b::…`, `self::b::…` or `b::…` in `mod.rs`) or to an item defined at the top level of
/// `b` (`super::Name`, `crate::m::Name`, `use super::{Name, …}`; a name that `mod.rs` re-exports
/// from a child leads to the child). `mod x;` and `use x::…` declarations of `mod.rs` are no
/// edges, but a name they bring in that an item of `mod.rs` uses is one.
fn sibling_graph(folder: &[String], files: &[(Vec<String>, Vec<&str>)]) -> Siblings {
    let n = folder.len();
    let child_node = |m: &[String]| -> Node {
        let is_dir = files.iter().any(|(o, _)| o.len() > n + 1 && o[n] == m[n]);
        if is_dir {
            format!("{}/", m[n])
        } else {
            format!("{}.rs", m[n])
        }
    };
    // Child module name → node.
    let children: BTreeMap<String, Node> = files
        .iter()
        .filter(|(m, _)| m.len() > n)
        .map(|(m, _)| (m[n].clone(), child_node(m)))
        .collect();
    let (items, imports) = files
        .iter()
        .find(|(m, _)| m.len() == n)
        .map(|(_, code)| mod_items(code))
        .unwrap_or_default();
    let item_node = |name: &str| -> Node {
        if name.is_empty() {
            "mod.rs".to_string()
        } else {
            format!("mod.rs:{name}")
        }
    };
    let absolute = format!("crate::{}::", folder.join("::"));
    // Where a path at the folder's level (`head::next`) leads, with the name that ties it.
    let resolve = |head: &str, next: Option<&str>| -> Option<(Node, String)> {
        if let Some(c) = children.get(head) {
            return Some((c.clone(), next.unwrap_or(head).to_string()));
        }
        if let Some(path) = imports.get(head) {
            // A name `mod.rs` brings in from a child (`pub use a::B`, `use a::B`).
            let path = path.strip_prefix("self::").unwrap_or(path);
            let path = path.strip_prefix(&absolute).unwrap_or(path);
            let first = path.split("::").next().unwrap_or("");
            if let Some(c) = children.get(first) {
                return Some((c.clone(), head.to_string()));
            }
        }
        if !head.is_empty() && items.contains_key(head) {
            return Some((item_node(head), head.to_string()));
        }
        None
    };
    let mut g: Siblings = BTreeMap::new();
    let add = |g: &mut Siblings, from: &Node, to: Node, name: String| {
        if to != *from {
            g.entry(from.clone())
                .or_default()
                .entry(to)
                .or_default()
                .insert(name);
        }
    };
    // The items of `mod.rs`: the paths to children, the names brought in, the other items.
    for (name, body) in &items {
        let from = item_node(name);
        g.entry(from.clone()).or_default();
        let body = body.replace(&absolute, "").replace("self::", "");
        for (i, _) in body.match_indices("::") {
            let head: String = body[..i]
                .chars()
                .rev()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            let start = i - head.len();
            if head.is_empty() || inside_a_name(&body, start) || !children.contains_key(&head) {
                continue;
            }
            let next = path_heads(&body[i + 2..]).into_iter().next().map(|h| h.0);
            if let Some((to, tie)) = resolve(&head, next.as_deref()) {
                add(&mut g, &from, to, tie);
            }
        }
        for w in words(&body) {
            if w != name
                && (imports.contains_key(w) || items.contains_key(w))
                && let Some((to, tie)) = resolve(w, None)
            {
                add(&mut g, &from, to, tie);
            }
        }
    }
    // The files under the folder: `crate::m::…` and `super::…` paths that lead to the folder.
    for (m, code) in files.iter().filter(|(m, _)| m.len() > n) {
        let from = child_node(m);
        g.entry(from.clone()).or_default();
        let text = normalize(&without_strings(&code.join(" ")));
        let mut found = Vec::new();
        for (i, _) in text.match_indices(&absolute) {
            if !inside_a_name(&text, i) {
                found.extend(path_heads(&text[i + absolute.len()..]));
            }
        }
        let mut at = 0;
        while let Some(i) = text[at..].find("super::") {
            let i = at + i;
            let mut r = &text[i..];
            let mut depth = 0;
            while let Some(s) = r.strip_prefix("super::") {
                depth += 1;
                r = s;
            }
            at = text.len() - r.len();
            if !inside_a_name(&text, i) && depth <= m.len() && m.len() - depth == n {
                found.extend(path_heads(r));
            }
        }
        for (head, next) in found {
            if let Some((to, tie)) = resolve(&head, next.as_deref()) {
                add(&mut g, &from, to, tie);
            }
        }
    }
    g
}

/// The strongly connected components of more than one node (the circles), each with its edges.
fn circles(g: &Siblings) -> Vec<Vec<(Node, Node, BTreeSet<String>)>> {
    // Tarjan's algorithm.
    struct T<'a> {
        g: &'a Siblings,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<&'a str>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let i = t.index.len();
        t.index.insert(v, i);
        t.low.insert(v, i);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flat_map(|e| e.keys()) {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut c = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                c.push(w);
                if w == v {
                    break;
                }
            }
            t.out.push(c);
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    let mut out = Vec::new();
    // Only circles between files: the items of `mod.rs` may refer to each other.
    let file = |v: &str| v.split(':').next().unwrap_or(v).to_string();
    for c in t
        .out
        .into_iter()
        .filter(|c| c.iter().map(|v| file(v)).collect::<BTreeSet<_>>().len() > 1)
    {
        let set: BTreeSet<&str> = c.into_iter().collect();
        let mut edges = Vec::new();
        for a in &set {
            for (b, names) in &g[*a] {
                if set.contains(b.as_str()) {
                    edges.push((a.to_string(), b.clone(), names.clone()));
                }
            }
        }
        out.push(edges);
    }
    out
}

/// Every folder of `src/` with its files: `(folder, module path, [(module path, code)])`.
/// A folder of `src/`, its module path, and every file under it with its module path and text.
type Folder = (PathBuf, Vec<String>, Vec<(Vec<String>, String)>);

fn folders() -> Vec<Folder> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut dirs: BTreeSet<PathBuf> = BTreeSet::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let mut d = rel.parent();
        while let Some(p) = d.filter(|p| !p.as_os_str().is_empty()) {
            dirs.insert(p.to_path_buf());
            d = p.parent();
        }
    }
    let mut out = Vec::new();
    for d in dirs {
        let module = module_path(&d.join("mod.rs"));
        let mut under = Vec::new();
        for f in &files {
            let rel = f.strip_prefix(&src).unwrap();
            if rel.starts_with(&d) {
                under.push((module_path(rel), std::fs::read_to_string(f).unwrap()));
            }
        }
        out.push((d, module, under));
    }
    out
}

#[test]
fn no_import_circles_between_sibling_files() {
    let mut found = Vec::new();
    for (dir, module, files) in folders() {
        let coded: Vec<(Vec<String>, Vec<&str>)> = files
            .iter()
            .map(|(m, text)| (m.clone(), code_lines(text)))
            .collect();
        let g = sibling_graph(&module, &coded);
        for c in circles(&g) {
            let mut s = format!("src/{}:", dir.display());
            for (a, b, names) in c {
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                s.push_str(&format!("\n    {a} → {b} ({})", names.join(", ")));
            }
            found.push(s);
        }
    }
    assert!(
        found.is_empty(),
        "import circles between the files of a folder (`mod.rs:Name` is an item of its mod.rs; each edge \
         with the names that tie it):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_sibling_checker_finds_a_planted_circle() {
    let folder = ["run".to_string()];
    let m = |f: &str| vec!["run".to_string(), f.to_string()];
    let files = vec![
        (
            vec!["run".to_string()],
            vec![
                "mod a;",
                "mod b;",
                "mod c;",
                "pub use a::{Alpha, alpha};",
                "use c::Gamma;",
                "pub struct Top;",
                "pub fn dispatch() {",
                "    b::run(\"a::Alpha, Gamma\");",
                "}",
                "pub struct Holder(Gamma);",
            ],
        ),
        // `a` takes `Beta` from `b` in a group split over lines …
        (
            m("a"),
            vec![
                "use super::{",
                "    b::Beta,",
                "    Top,",
                "};",
                "pub struct Alpha;",
            ],
        ),
        // … and `b` takes `Alpha` back through the re-export of `mod.rs`.
        (m("b"), vec!["pub struct Beta(crate::run::Alpha);"]),
        // `c` takes `Holder` of `mod.rs`, which holds `c`'s `Gamma`: a circle through `mod.rs`.
        (m("c"), vec!["fn f() -> super::Holder { todo!() }"]),
    ];
    let g = sibling_graph(&folder, &files);
    let mut c = circles(&g);
    assert_eq!(c.len(), 2, "{g:?}");
    c.sort();
    let nodes = |c: &[(Node, Node, BTreeSet<String>)]| -> BTreeSet<String> {
        c.iter().map(|(a, _, _)| a.clone()).collect()
    };
    assert_eq!(nodes(&c[0]), ["a.rs", "b.rs"].map(String::from).into());
    assert!(
        c[0].iter()
            .any(|(a, b, n)| a == "b.rs" && b == "a.rs" && n.contains("Alpha"))
    );
    assert_eq!(
        nodes(&c[1]),
        ["c.rs", "mod.rs:Holder"].map(String::from).into()
    );
    // `dispatch` calls into `b`, and `a` takes `Top`: no circle, and the string is no reference.
    assert!(g["a.rs"].contains_key("mod.rs:Top"));
    assert_eq!(
        g["mod.rs:dispatch"].keys().collect::<Vec<_>>(),
        vec!["b.rs"]
    );
    // `mod.rs` re-exports `Alpha` but none of its items uses it: no edge to `a`.
    assert!(
        g.iter()
            .all(|(from, to)| !from.starts_with("mod.rs") || !to.contains_key("a.rs"))
    );
}

/// The library's files outside `src/cli` (and `main.rs`), each with its code (no test code).
fn library_code() -> Vec<(PathBuf, String)> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().to_path_buf();
        if rel.starts_with("cli") || rel == Path::new("main.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let code = normalize(&without_strings(&code_lines(&text).join("\n")));
        out.push((rel, code));
    }
    out
}

/// The `Result<…>` types written in `code` whose error type is `String`.
fn string_errors(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("Result<") {
        if code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let args = &code[i + "Result<".len()..];
        let (mut depth, mut last) = (0, 0);
        let mut end = args.len();
        for (j, c) in args.char_indices() {
            match c {
                '<' | '(' | '[' => depth += 1,
                '>' if depth == 0 => {
                    end = j;
                    break;
                }
                '>' | ')' | ']' => depth -= 1,
                ',' if depth == 0 => last = j + 1,
                _ => {}
            }
        }
        if last > 0 && args[last..end].trim() == "String" {
            out.push(format!("Result<{}>", &args[..end]));
        }
    }
    out
}

#[test]
fn no_string_errors_in_the_library() {
    // clap's value parsers in `src/cli` need `Result<_, String>`; the library's errors are typed.
    let mut found = Vec::new();
    for (rel, code) in library_code() {
        for r in string_errors(&code) {
            found.push(format!("src/{}: {r}", rel.display()));
        }
    }
    assert!(
        found.is_empty(),
        "the library's errors are typed (thiserror), not String:\n{}",
        found.join("\n")
    );
    assert_eq!(
        string_errors(
            "fn f(x: Vec<u8>) -> Result<Vec<(u8, f64)>, String> { Ok(io::Result<String>) }"
        ),
        vec!["Result<Vec<(u8, f64)>, String>"]
    );
}

#[test]
fn only_the_bounded_reader_reads_whole_files() {
    // `src/doc` reads a text file up to a bound (`doc::files`); a `read_to_string` elsewhere reads
    // whatever size a file has.
    let mut found = Vec::new();
    for (rel, code) in library_code() {
        if rel.starts_with("doc") {
            continue;
        }
        if code.contains("read_to_string") {
            found.push(format!("src/{}", rel.display()));
        }
    }
    assert!(
        found.is_empty(),
        "files read whole outside src/doc (read them through doc::files, or the manifest through \
         output::manifest::read):\n{}",
        found.join("\n")
    );
}

#[test]
fn every_picture_is_drawn_on_the_canvas() {
    // plotters' own backends round every vertex to a pixel and draw PNG lines without coverage:
    // no file of the library opens one, so PNG, SVG and PDF all come from `plot::canvas`.
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    let mut found = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in code_lines(&text).iter().enumerate() {
            if ["SVGBackend", "BitMapBackend"]
                .iter()
                .any(|b| line.contains(b))
            {
                found.push(format!("{}: code line {}: {line}", f.display(), i + 1));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}
