//! Finding where a key sits in a TOML file, for error messages about values that parsed but are
//! not acceptable (a negative spacing, min above max).

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
pub enum Seg {
    /// `[table]` or `key`.
    Key(&'static str),
    /// `[[array]]` element or array item.
    Index(usize),
}

/// A key path written the way users read it: `source[2].spacing` (indices 1-based).
pub fn display(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{}]", i + 1)),
        }
    }
    s
}

/// Byte span of the value at `path` in `text` (or of the deepest part of the path that exists).
pub fn span_of(text: &str, path: &[Seg]) -> Option<Range<usize>> {
    let root = DeTable::parse(text).ok()?;
    let mut span = root.span();
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&DeValue> = None;
    for seg in path {
        match seg {
            Seg::Key(k) => {
                let t = match (table, value) {
                    (Some(t), None) => t,
                    (_, Some(DeValue::Table(t))) => t,
                    _ => return Some(span),
                };
                let Some((key, v)) = t.iter().find(|(key, _)| key.get_ref().as_ref() == *k) else { return Some(span) };
                span = if matches!(v.get_ref(), DeValue::Table(_)) { key.span() } else { v.span() };
                value = Some(v.get_ref());
                table = None;
            }
            Seg::Index(i) => {
                let Some(DeValue::Array(items)) = value else { return Some(span) };
                let Some(item) = items.get(*i) else { return Some(span) };
                span = item.span();
                value = Some(item.get_ref());
            }
        }
    }
    Some(span)
}
