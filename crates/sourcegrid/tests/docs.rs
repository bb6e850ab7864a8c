//! The user's reference pages against the program: `docs/case-file.md` lists exactly the keys
//! each case-file table takes (the schema as the parser itself states it, from its message for
//! an unknown key), and `docs/cli.md` names every subcommand and flag the binary has.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{bin, root};

/// Each table of the case file, and a case text that puts an unknown key `zz` in it.
const TABLES: [(&str, &str); 12] = [
    ("case", "zz = 1\n[geometry]\n"),
    ("geometry", "[geometry]\nzz = 1\n"),
    ("geometry.primitive", "[geometry]\n[[geometry.primitive]]\nzz = 1\n"),
    ("geometry.farfield", "[geometry]\nfarfield = { zz = 1 }\n"),
    ("geometry.tag", "[geometry]\n[[geometry.tag]]\nzz = 1\n"),
    ("sizing", "[geometry]\n[sizing]\nzz = 1\n"),
    ("source", "[geometry]\n[[source]]\nzz = 1\n"),
    ("source.stretch", "[geometry]\n[[source]]\nstretch = { zz = 1 }\n"),
    ("source.nurbs", "[geometry]\n[[source]]\nnurbs = { zz = 1 }\n"),
    ("layers", "[geometry]\n[layers]\nzz = 1\n"),
    ("volume", "[geometry]\n[volume]\nzz = 1\n"),
    ("output", "[geometry]\n[output]\nzz = 1\n"),
];

/// The keys the parser accepts in each table: its refusal of `zz` lists them.
fn schema() -> BTreeMap<String, BTreeSet<String>> {
    let dir = testdata::Scratch::new("docs-schema");
    let mut keys = BTreeMap::new();
    for (table, text) in TABLES {
        let case = dir.join("probe.toml");
        std::fs::write(&case, text).unwrap();
        let out = bin().arg("inspect").arg(&case).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{table}: an unknown key must be refused");
        let err = String::from_utf8_lossy(&out.stderr);
        let line = err.lines().next().unwrap();
        let (_, expected) =
            line.split_once("unknown field `zz`, expected ").unwrap_or_else(|| panic!("{table}: {line}"));
        let set: BTreeSet<String> = expected.split('`').skip(1).step_by(2).map(str::to_string).collect();
        assert!(!set.is_empty(), "{table}: {line}");
        keys.insert(table.to_string(), set);
    }
    keys
}

/// The keys `docs/case-file.md` documents per table: each table's section begins with a heading
/// naming it as `` `[path]` `` or `` `[[path]]` ``, and each of its keys is a table row
/// beginning `` | `key` | ``.
fn documented() -> BTreeMap<String, BTreeSet<String>> {
    let page = std::fs::read_to_string(root().join("docs/case-file.md")).unwrap();
    let mut keys: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in page.lines() {
        if line.starts_with('#') {
            current = line.split('`').nth(1).map(|p| p.trim_matches(|c| c == '[' || c == ']').to_string());
            if let Some(p) = &current {
                assert!(keys.insert(p.clone(), BTreeSet::new()).is_none(), "docs/case-file.md: `{p}` twice");
            }
        } else if let (Some(p), Some(rest)) = (&current, line.strip_prefix("| `")) {
            let key = rest.split('`').next().unwrap();
            assert!(keys.get_mut(p).unwrap().insert(key.to_string()), "docs/case-file.md: `{p}.{key}` twice");
        }
    }
    keys.retain(|_, v| !v.is_empty());
    keys
}

#[test]
fn the_case_file_page_documents_every_key_and_no_other() {
    let (mut schema, page) = (schema(), documented());
    // Every top-level key is a table with its own section.
    for table in schema.remove("case").unwrap() {
        assert!(schema.contains_key(&table), "the top-level `{table}` has no probe here");
    }
    for (table, keys) in &schema {
        let doc = page.get(table).unwrap_or_else(|| panic!("docs/case-file.md has no section for `{table}`"));
        let missing: Vec<_> = keys.difference(doc).collect();
        let unknown: Vec<_> = doc.difference(keys).collect();
        assert!(missing.is_empty(), "docs/case-file.md, `{table}`: keys not documented: {missing:?}");
        assert!(unknown.is_empty(), "docs/case-file.md, `{table}`: keys the parser does not take: {unknown:?}");
    }
    let extra: Vec<_> = page.keys().filter(|t| !schema.contains_key(*t)).collect();
    assert!(extra.is_empty(), "docs/case-file.md documents tables that do not exist: {extra:?}");
}

/// The words of `--help` output in a section: the subcommands, or the flags.
fn help(args: &[&str]) -> String {
    let out = bin().args(args).arg("--help").output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_cli_page_names_every_subcommand_and_flag() {
    let page = std::fs::read_to_string(root().join("docs/cli.md")).unwrap();
    let top = help(&[]);
    let commands: Vec<&str> = top
        .split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 6, "{top}");
    for c in commands {
        assert!(page.contains(&format!("sourcegrid {c}")), "docs/cli.md does not show `sourcegrid {c}`");
        for flag in help(&[c]).split_whitespace().filter(|w| w.starts_with("--")) {
            let flag = flag.trim_end_matches(|ch: char| !ch.is_ascii_alphanumeric() && ch != '-');
            let flag = flag.split('=').next().unwrap();
            if flag != "--help" {
                assert!(page.contains(flag), "docs/cli.md does not name `{c} {flag}`");
            }
        }
    }
}
