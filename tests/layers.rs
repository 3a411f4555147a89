//! The crate's layers (docs/architecture.md): every file under src/ names, by `crate::` paths,
//! only modules of its own layer or of the layers below it, outside its unit tests. With
//! ../shared/tools/module_cycles.py (no import cycles between files, run by CI) this keeps the
//! house layered: a benchmark plugs in from above, the core never reaches up.

use std::path::Path;

/// The top-level modules, lowest layer first; one layer's modules may name each other.
const LAYERS: &[&[&str]] = &[
    &["base"],
    &["geometry", "expr", "kernel", "linsolve"],
    &["case"],
    &["store"],
    &["setup"],
    &["physics", "structure"],
    &["boundary"],
    &["solver"],
    &["output"],
    &["observe"],
    &["run"],
    &["validation"],
    &["app"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// The top-level module of every `crate::name` path in `text`.
fn named_modules(text: &str) -> Vec<String> {
    text.match_indices("crate::")
        .map(|(i, _)| {
            text[i + "crate::".len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect()
        })
        .collect()
}

/// A file's text without its line comments and its `#[cfg(test)] mod tests` module.
fn code_of(text: &str) -> String {
    let code = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(text);
    code.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_file_names_a_layer_above_its_own() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut upward = Vec::new();
    for path in &all {
        let relative = path.strip_prefix(&src).unwrap();
        let top = relative.components().next().unwrap().as_os_str();
        let top = top.to_str().unwrap().trim_end_matches(".rs");
        if top == "lib" || top == "main" {
            continue;
        }
        let own = layer_of(top).unwrap_or_else(|| {
            panic!("src/{top}: a top-level module of no layer; add it to LAYERS and docs/architecture.md")
        });
        let text = std::fs::read_to_string(path).unwrap();
        for module in named_modules(&code_of(&text)) {
            if let Some(theirs) = layer_of(&module)
                && theirs > own
            {
                upward.push(format!("{} names crate::{module}", relative.display()));
            }
        }
    }
    upward.sort();
    upward.dedup();
    assert!(
        upward.is_empty(),
        "imports against the layers:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_check_sees_an_upward_path() {
    let text =
        "use crate::case::Case;\n// crate::app in a comment\nfn f() { crate::validation::run(); }";
    let named = named_modules(&code_of(text));
    assert_eq!(named, ["case", "validation"]);
    assert!(layer_of("validation") > layer_of("case"));
    let with_tests = "use crate::base::x;\n#[cfg(test)]\nmod tests {\n    use crate::app::y;\n}";
    assert_eq!(named_modules(&code_of(with_tests)), ["base"]);
}
