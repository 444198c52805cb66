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
