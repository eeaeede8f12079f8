//! The architecture, checked: the module table at the top of `src/lib.rs` says which module may
//! use which, and which may read or write files or open connections. This test reads every
//! module's source, collects the modules it names (`crate::x`, `super::` paths that climb out of
//! it) and the I/O it does, and fails on anything the table does not allow — so the table stays
//! true as the code changes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One row of the table: the modules it may use and the I/O it may do.
#[derive(Debug, Default)]
struct Row {
    may_use: BTreeSet<String>,
    files: bool,
    network: bool,
}

/// The rows of the table in `lib_rs`: lines `//! | `name` | what | may use | I/O |`.
fn table(lib_rs: &str) -> BTreeMap<String, Row> {
    let mut rows = BTreeMap::new();
    for line in lib_rs.lines() {
        let Some(rest) = line.trim().strip_prefix("//! | `") else {
            continue;
        };
        let cells: Vec<&str> = rest.split('|').map(str::trim).collect();
        let name = cells[0].trim_end_matches('`').to_string();
        let may_use = cells
            .get(2)
            .map(|c| {
                c.split(',')
                    .map(str::trim)
                    .filter(|m| !m.is_empty())
                    .map(String::from)
                    .collect()
            })
            .unwrap_or_default();
        let io = cells.get(3).copied().unwrap_or("");
        rows.insert(
            name,
            Row {
                may_use,
                files: io.contains("files"),
                network: io.contains("network"),
            },
        );
    }
    rows
}

/// Every `.rs` file below `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file: `src/link/upload.rs` → [link, upload], `src/plan/mod.rs` → [plan].
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The code of a file without its comments (a line's `//` to its end), so that a doc link to
/// another module is not an edge.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first identifier of each item of a `{ a, b::c, d::{e, f} }` group starting at `text`.
fn group_heads(text: &str) -> Vec<String> {
    let mut heads = Vec::new();
    let (mut depth, mut item_start) = (0usize, true);
    let mut ident = String::new();
    for ch in text.chars() {
        match ch {
            '{' => {
                depth += 1;
                item_start = depth == 1;
            }
            '}' => {
                if depth == 1 && !ident.is_empty() {
                    heads.push(std::mem::take(&mut ident));
                }
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            ',' if depth == 1 => {
                if !ident.is_empty() {
                    heads.push(std::mem::take(&mut ident));
                }
                item_start = true;
            }
            c if depth == 1 && item_start && (c.is_alphanumeric() || c == '_') => ident.push(c),
            c if depth == 1 && item_start && !ident.is_empty() && !c.is_whitespace() => {
                heads.push(std::mem::take(&mut ident));
                item_start = false;
            }
            _ => {}
        }
    }
    heads
}

/// How many inline `mod name { … }` blocks enclose byte `at` of `code` (a `super::` inside one
/// first climbs out of it).
fn inline_modules_around(code: &str, at: usize) -> usize {
    // One entry per open `{`: whether it opened an inline module.
    let mut open: Vec<bool> = Vec::new();
    let before = &code[..at];
    for (i, ch) in before.char_indices() {
        match ch {
            '{' => {
                let head = before[..i].trim_end();
                let name_start = head
                    .char_indices()
                    .rev()
                    .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
                    .map_or(0, |(k, c)| k + c.len_utf8());
                let keyword = head[..name_start].trim_end();
                let is_mod = name_start < head.len()
                    && keyword.strip_suffix("mod").is_some_and(|h| {
                        h.is_empty() || h.ends_with(|c: char| c.is_whitespace() || c == ')')
                    });
                open.push(is_mod);
            }
            '}' => {
                open.pop();
            }
            _ => {}
        }
    }
    open.iter().filter(|&&m| m).count()
}

/// The top-level modules that `code` of the module at `path` names.
fn named_modules(code: &str, path: &[String]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == '$') {
            continue; // `$crate::` in a macro, or a longer name ending in `crate`
        }
        let rest = &code[i + "crate::".len()..];
        if rest.starts_with('{') {
            out.extend(group_heads(rest));
        } else {
            out.insert(ident(rest));
        }
    }
    // `super::` climbing out of the top-level module lands on a sibling of it.
    for (i, _) in code.match_indices("super::") {
        if i > 0 && code[..i].ends_with("super::") {
            continue; // counted from the first `super::` of the chain
        }
        let mut rest = &code[i..];
        let mut up = 0;
        while let Some(r) = rest.strip_prefix("super::") {
            up += 1;
            rest = r;
        }
        if up >= path.len() + inline_modules_around(code, i) {
            if rest.starts_with('{') {
                out.extend(group_heads(rest));
            } else {
                out.insert(ident(rest));
            }
        }
    }
    out.retain(|m| !m.is_empty());
    out
}

const FILE_IO: [&str; 5] = [
    "std::fs",
    "fs::",
    "File::open",
    "File::create",
    "OpenOptions",
];
const NETWORK_IO: [&str; 6] = [
    "std::net",
    "tokio::net",
    "mavlink::connect",
    "UdpSocket",
    "TcpStream",
    "TcpListener",
];

/// Everything in the library under `src` that its `lib.rs` table does not allow.
fn violations(src: &Path) -> Vec<String> {
    let lib_rs = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let rows = table(&lib_rs);
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut found = Vec::new();
    for file in files {
        let path = module_path(src, &file);
        let top = &path[0];
        if top == "lib" || top == "main" {
            continue;
        }
        let shown = file.strip_prefix(src).unwrap().display().to_string();
        let Some(row) = rows.get(top) else {
            found.push(format!(
                "{shown}: module `{top}` has no row in the table of src/lib.rs"
            ));
            continue;
        };
        let code = code(&std::fs::read_to_string(&file).unwrap());
        for m in named_modules(&code, &path) {
            if &m != top && !row.may_use.contains(&m) {
                found.push(format!(
                    "{shown}: `{top}` uses `{m}`, which its row in src/lib.rs does not allow"
                ));
            }
        }
        for (allowed, kind, marks) in [
            (row.files, "file", &FILE_IO[..]),
            (row.network, "network", &NETWORK_IO[..]),
        ] {
            if let Some(mark) = marks
                .iter()
                .find(|m| code.contains(*m))
                .filter(|_| !allowed)
            {
                found.push(format!(
                    "{shown}: `{top}` does {kind} I/O (`{mark}`), which its row in src/lib.rs does not allow"
                ));
            }
        }
    }
    found
}

#[test]
fn the_modules_use_only_what_the_table_in_lib_rs_allows() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = violations(&src);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn every_module_has_a_row_and_every_row_a_module() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib_rs = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let rows: BTreeSet<String> = table(&lib_rs).into_keys().collect();
    let declared: BTreeSet<String> = lib_rs
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').to_string())
        .collect();
    assert_eq!(rows, declared, "the table of src/lib.rs and its `pub mod`s");
    // Every named edge is a module too (a typo in the table would allow nothing).
    for row in table(&lib_rs).values() {
        for m in &row.may_use {
            assert!(
                declared.contains(m),
                "the table names `{m}`, no such module"
            );
        }
    }
}

/// The checker itself: a tree with a back-edge, a climbing `super::`, a grouped import and file
/// I/O where none is allowed is refused on each count, and a doc comment is no edge.
#[test]
fn the_check_finds_a_planted_back_edge() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::write(
        src.join("lib.rs"),
        "//! | `low`  | below | | |\n//! | `high` | above | low | files |\npub mod low;\npub mod high;\n",
    )
    .unwrap();
    std::fs::create_dir(src.join("low")).unwrap();
    std::fs::write(
        src.join("low/mod.rs"),
        "//! See [`crate::high::Thing`].\nmod inner;\n",
    )
    .unwrap();
    std::fs::write(
        src.join("high.rs"),
        "use crate::low::X;\nfn f() { std::fs::read(\"a\"); }\npub mod blocking {\n    use super::f;\n}\n",
    )
    .unwrap();
    assert!(violations(src).is_empty(), "{:?}", violations(src));

    std::fs::write(
        src.join("low/inner.rs"),
        "use super::super::high::Y;\nuse crate::{high, low::Z};\nfn g() { let _ = std::fs::read(\"b\"); }\n",
    )
    .unwrap();
    let found = violations(src);
    assert_eq!(found.len(), 2, "{found:#?}");
    assert!(found[0].contains("`low` uses `high`"), "{found:#?}");
    assert!(found[1].contains("`low` does file I/O"), "{found:#?}");
}
