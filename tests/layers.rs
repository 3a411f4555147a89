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

/// src/ and every .rs file under it.
fn src_files() -> (std::path::PathBuf, Vec<std::path::PathBuf>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    (src, all)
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
    let (src, all) = src_files();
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

/// The longest function of `code` (a file's text without its tests and comments): its name
/// and its lines, from its `fn` line to the line that closes its body, by counting braces
/// (string literals with unbalanced braces would mislead it; the crate has none in a body).
fn longest_function(code: &str) -> Option<(String, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut longest: Option<(String, usize)> = None;
    for (start, line) in lines.iter().enumerate() {
        let Some(rest) = line.trim_start().split("fn ").nth(1) else {
            continue;
        };
        let head = line.trim_start();
        let is_item = head.starts_with("fn ")
            || head.starts_with("pub ")
            || head.starts_with("const fn")
            || head.starts_with("async fn");
        if !is_item {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let (mut depth, mut opened) = (0i64, false);
        for (end, body) in lines.iter().enumerate().skip(start) {
            if end == start && !body.contains('{') && body.trim_end().ends_with(';') {
                break; // a declaration without a body (a trait's)
            }
            depth += body.matches('{').count() as i64 - body.matches('}').count() as i64;
            opened |= body.contains('{');
            if opened && depth <= 0 {
                let length = end - start + 1;
                if longest.as_ref().is_none_or(|(_, l)| length > *l) {
                    longest = Some((name.clone(), length));
                }
                break;
            }
        }
    }
    longest
}

/// Small rooms: no file of src/ over 1000 lines outside its tests, no function over 200.
#[test]
fn files_and_functions_stay_small() {
    let (src, all) = src_files();
    let mut large = Vec::new();
    for path in &all {
        let text = std::fs::read_to_string(path).unwrap();
        let outside_tests = text.split("#[cfg(test)]").next().unwrap_or(&text);
        let relative = path.strip_prefix(&src).unwrap().display();
        let lines = outside_tests.lines().count();
        if lines > 1000 {
            large.push(format!("src/{relative}: {lines} lines outside its tests"));
        }
        if let Some((name, length)) = longest_function(&code_of(&text))
            && length > 200
        {
            large.push(format!("src/{relative}: fn {name} has {length} lines"));
        }
    }
    assert!(large.is_empty(), "split these:\n{}", large.join("\n"));
}

#[test]
fn the_size_check_measures_a_function() {
    let code = "fn a() {\n    let x = 1;\n}\npub fn b(x: u8) -> u8 {\n    if x > 0 {\n        x\n    } else {\n        0\n    }\n}\n";
    assert_eq!(longest_function(code), Some(("b".to_string(), 7)));
}
