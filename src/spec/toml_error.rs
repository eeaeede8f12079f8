//! TOML errors as a user reads them: the place, and the dotted key where a value is wrong.

use std::path::Path;

use super::SpecError;

/// A TOML or serde error as a [`SpecError`] naming the key (`hazard[1].a`) and place.
pub(super) fn to_spec_error(path: &Path, text: &str, e: toml::de::Error) -> SpecError {
    let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
    let mut message = e
        .message()
        .trim()
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number");
    if message.starts_with("data did not match any variant of untagged enum RawPoint") {
        message = "a point must be [east, north] in map units or { lat = .., lon = .. }".into();
    }
    // A value of the wrong kind has a key to name; a syntax error has only its place.
    let about_a_value = [
        "unknown field",
        "invalid type",
        "invalid value",
        "missing field",
        "a point",
        "invalid length",
        "unknown variant",
        "duplicate",
    ]
    .iter()
    .any(|p| message.starts_with(p));
    let key = match (line, e.span()) {
        (0, _) | (_, None) => String::new(),
        (_, Some(_)) if !about_a_value => format!("line {line}, column {col}"),
        (_, Some(span)) => match key_at(text, span.start) {
            Some(k) => format!("{k} (line {line}, column {col})"),
            None => format!("line {line}, column {col}"),
        },
    };
    SpecError {
        file: path.to_path_buf(),
        key,
        message,
    }
}

/// The dotted key at a byte offset: the table header above it (`hazard[2]` for the third
/// `[[hazard]]`) and the bare key written there, when it is one.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let before = &text[..offset.min(text.len())];
    // A missing field points at its table's header: count that header in.
    let rest = &text[offset.min(text.len())..];
    let headers = if rest.starts_with('[') {
        &text[..offset + rest.find('\n').unwrap_or(rest.len())]
    } else {
        before
    };
    let mut table = String::new();
    let mut arrays: std::collections::HashMap<String, usize> = Default::default();
    for l in headers.lines() {
        let t = l.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = arrays.entry(name.clone()).or_insert(0);
            table = format!("{name}[{n}]");
            *n += 1;
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let here: String = match before[line_start..].split_once('=') {
        // The error is in a value: the key is the one this line assigns.
        Some((k, _)) if k.trim().chars().all(bare) => k.trim().to_string(),
        _ if rest.trim_start_matches(bare).trim_start().starts_with('=') => {
            rest.chars().take_while(|&c| bare(c)).collect()
        }
        _ => String::new(),
    };
    match (table.is_empty(), here.is_empty()) {
        (true, true) => None,
        (true, false) => Some(here),
        (false, true) => Some(table),
        (false, false) => Some(format!("{table}.{here}")),
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
