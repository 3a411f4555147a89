//! docs/case-format.md and the starter case of `sph new` name every key of the schema. The
//! keys are read from the schema itself: a probe with an unknown key makes serde list the
//! fields of the table it sits in, so a field added without documentation fails here.

use std::collections::BTreeSet;

use sph::case::Physics;

const PROBE: &str = "zzz_probe";
const SIDES: [&str; 6] = ["left", "right", "bottom", "top", "front", "back"];

/// The field names serde lists when `text` holds an unknown key, if it does.
fn listed_fields(text: &str) -> Option<Vec<String>> {
    let e = sph::Case::parse(text, "probe", &[])
        .unwrap_err()
        .to_string();
    let rest = &e[e.find(&format!("unknown field `{PROBE}`"))?..];
    let expected = &rest[rest.find("expected")?..];
    let first_line = expected.lines().next().unwrap_or("");
    Some(
        first_line
            .split('`')
            .skip(1)
            .step_by(2)
            .map(String::from)
            .collect(),
    )
}

/// `a = { b = { <probe> = 1 } }` for path [a, b]; `inner` wraps the innermost table.
fn probe_text(path: &[String], array: bool) -> String {
    let mut value = format!("{{ {PROBE} = 1 }}");
    if array {
        value = format!("[{value}]");
    }
    for (i, key) in path.iter().enumerate().rev() {
        value = if i == 0 {
            format!("{key} = {value}")
        } else {
            format!("{{ {key} = {value} }}")
        };
    }
    if path.is_empty() {
        format!("{PROBE} = 1")
    } else {
        value
    }
}

/// Every leaf key of the schema, dotted, boundary sides written `<side>`.
fn schema_keys() -> BTreeSet<String> {
    let mut keys = BTreeSet::new();
    let mut stack = vec![Vec::<String>::new()];
    while let Some(path) = stack.pop() {
        let fields = listed_fields(&probe_text(&path, false))
            .or_else(|| listed_fields(&probe_text(&path, true)));
        match fields {
            Some(fields) => {
                assert!(!fields.is_empty(), "no fields listed at {path:?}");
                for f in fields {
                    let mut p = path.clone();
                    p.push(f);
                    stack.push(p);
                }
            }
            None => {
                keys.insert(normalise(&path.join(".")));
            }
        }
    }
    keys
}

fn normalise(key: &str) -> String {
    let mut parts: Vec<&str> = key.split('.').collect();
    if parts.len() > 2 && parts[0] == "boundary" && SIDES.contains(&parts[1]) {
        parts[1] = "<side>";
    }
    parts.join(".")
}

/// The keys of a starter file, commented-out ones included.
fn starter_keys(text: &str) -> BTreeSet<String> {
    let mut keys = BTreeSet::new();
    let mut section = String::new();
    for line in text.lines() {
        let line = line.strip_prefix("# ").unwrap_or(line);
        if let Some(h) = line.strip_prefix('[') {
            section = h.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some((key, _)) = line.split_once(" = ")
            && !key.is_empty()
            && key
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            let dotted = if section.is_empty() {
                key.to_string()
            } else {
                format!("{section}.{key}")
            };
            keys.insert(normalise(&dotted));
        }
    }
    keys
}

#[test]
fn the_probe_finds_the_schema() {
    let keys = schema_keys();
    for k in [
        "name",
        "particles.dx",
        "boundary.<side>.type",
        "region.min",
        "analytic.corner_radius",
        "output.plots",
    ] {
        assert!(keys.contains(k), "{k} not found in {keys:?}");
    }
    assert!(keys.len() > 30, "{keys:?}");
}

#[test]
fn case_format_md_documents_every_key() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/case-format.md"))
        .unwrap();
    let missing: Vec<String> = schema_keys()
        .into_iter()
        .filter(|k| !docs.contains(&format!("`{k}`")))
        .collect();
    assert!(missing.is_empty(), "docs/case-format.md lacks {missing:?}");
    for side in SIDES {
        assert!(
            docs.contains(&format!("`{side}`")),
            "docs/case-format.md lacks the side {side}"
        );
    }
}

#[test]
fn the_starter_case_names_every_key() {
    let mut written = starter_keys(&sph::app::starter::starter_case("demo", Physics::Heat));
    written.extend(starter_keys(&sph::app::starter::starter_case(
        "demo",
        Physics::Fluid,
    )));
    let schema = schema_keys();
    let missing: Vec<&String> = schema.difference(&written).collect();
    assert!(missing.is_empty(), "the starter case lacks {missing:?}");
    let unknown: Vec<&String> = written.difference(&schema).collect();
    assert!(
        unknown.is_empty(),
        "the starter case has keys the schema lacks: {unknown:?}"
    );
}
