//! Tidy tests in the manner of rust-analyzer's `xtask/src/tidy.rs`: rules about the source that
//! a review would have to notice, checked by reading the source.
//!
//! **The twin shares no modelling code with the FE model.** `harness/src/twin/` may name, of
//! `covalid_model`, only the plain parameter types and the error type, and may call none of
//! the methods those types carry (the series rule, the shear modulus, the section properties:
//! derivations, not data); of the harness, only the generic numerics (`signal`,
//! `correlation`) and its own modules. Everything else it derives itself, so that a slip in
//! the FE model's code cannot move both models together. See ARCHITECTURE.md, "Two
//! implementations of one specification".

use std::path::{Path, PathBuf};

/// What `twin/` may name of `covalid_model` (paths after `covalid_model::`).
const MODEL_ALLOWED: &[&str] = &[
    "A3Params",
    "BeamTheory",
    "Geometry",
    "LumpedMasses",
    "Material",
    "MeshParams",
    "ModelError",
    "PlatformParams",
    "RJointParams",
    "SJointParams",
    "SectionDims",
];

/// The harness modules `twin/` may use (first segment after `crate::`).
const HARNESS_ALLOWED: &[&str] = &["twin", "signal", "correlation"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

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

/// The source with comments and string literals blanked (newlines kept, so line numbers
/// stay right): prose may mention anything.
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(if b[i] == b'\n' { b'\n' } else { b' ' });
                    i += 1;
                }
            }
        } else if b[i] == b'"' {
            out.push(b' ');
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    out.push(b' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(if b[i] == b'\n' { b'\n' } else { b' ' });
                    i += 1;
                }
            }
            out.push(b' ');
            i += 1;
        } else if b[i] == b'\'' && i + 2 < b.len() && b[i + 2] == b'\'' {
            // A char literal such as '{' (a lifetime has no closing quote there).
            out.extend_from_slice(b"   ");
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    Path,
    Open,
    Close,
    Comma,
    Star,
    Other,
}

fn tokens(text: &str) -> Vec<(Token, usize)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_alphanumeric() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Token::Ident(chars[start..i].iter().collect()), start));
            continue;
        }
        let t = match c {
            ':' if chars.get(i + 1) == Some(&':') => {
                i += 1;
                Token::Path
            }
            '{' => Token::Open,
            '}' => Token::Close,
            ',' => Token::Comma,
            '*' => Token::Star,
            c if c.is_whitespace() => {
                i += 1;
                continue;
            }
            _ => Token::Other,
        };
        out.push((t, i));
        i += 1;
    }
    out
}

/// The paths a use-tree or path names from token `k` on (just after a `::`): `a::b`, `{a, b::c}`,
/// `a::{b, c}`; `*` as the path "*". Returns the paths and the token after the tree.
fn use_tree(toks: &[(Token, usize)], mut k: usize, prefix: &str, out: &mut Vec<String>) -> usize {
    match toks.get(k).map(|t| &t.0) {
        Some(Token::Open) => {
            k += 1;
            loop {
                match toks.get(k).map(|t| &t.0) {
                    Some(Token::Close) => return k + 1,
                    Some(Token::Comma) => k += 1,
                    None => return k,
                    _ => k = use_tree(toks, k, prefix, out),
                }
            }
        }
        Some(Token::Star) => {
            out.push(format!("{prefix}*"));
            k + 1
        }
        Some(Token::Ident(name)) => {
            let path = format!("{prefix}{name}");
            if toks.get(k + 1).map(|t| &t.0) == Some(&Token::Path) {
                use_tree(toks, k + 2, &format!("{path}::"), out)
            } else {
                out.push(path);
                // `as alias` is not a path.
                if matches!(toks.get(k + 1).map(|t| &t.0), Some(Token::Ident(a)) if a == "as") {
                    k + 3
                } else {
                    k + 1
                }
            }
        }
        _ => k + 1,
    }
}

/// The names of the methods of the model's parameter types: `pub fn` inside `impl` blocks of
/// `params.rs` and `section.rs`.
fn model_parameter_methods() -> Vec<String> {
    let mut names = Vec::new();
    for file in ["model/src/params.rs", "model/src/section.rs"] {
        let text = code_only(&std::fs::read_to_string(root().join(file)).unwrap());
        let mut in_impl = 0usize;
        let mut depth = 0usize;
        let toks = tokens(&text);
        for (k, (t, _)) in toks.iter().enumerate() {
            match t {
                Token::Ident(w) if w == "impl" && in_impl == 0 => in_impl = depth + 1,
                Token::Open => depth += 1,
                Token::Close => {
                    depth -= 1;
                    if depth + 1 == in_impl {
                        in_impl = 0;
                    }
                }
                Token::Ident(w) if w == "fn" && in_impl > 0 && depth == in_impl => {
                    if let Some((Token::Ident(name), _)) = toks.get(k + 1) {
                        names.push(name.clone());
                    }
                }
                _ => {}
            }
        }
    }
    names.sort();
    names.dedup();
    names
}

/// Every violation in one file's text, as "line N: what".
fn violations(text: &str, methods: &[String]) -> Vec<String> {
    let code = code_only(text);
    let line_of = |offset: usize| code[..offset].matches('\n').count() + 1;
    let toks = tokens(&code);
    // Byte offsets of tokens: `tokens` counts chars; the source is ASCII in code positions
    // once comments and strings are blanked, so chars and bytes agree.
    let mut out = Vec::new();
    for (k, (t, at)) in toks.iter().enumerate() {
        let Token::Ident(name) = t else { continue };
        let after_path = toks.get(k + 1).map(|t| &t.0) == Some(&Token::Path);
        if name == "covalid_model" {
            if !after_path {
                out.push(format!(
                    "line {}: `covalid_model` named as a whole (name the items)",
                    line_of(*at)
                ));
                continue;
            }
            let mut paths = Vec::new();
            use_tree(&toks, k + 2, "", &mut paths);
            for p in paths {
                if !MODEL_ALLOWED.contains(&p.as_str()) {
                    out.push(format!(
                        "line {}: covalid_model::{p} is not a parameter type or the error",
                        line_of(*at)
                    ));
                }
            }
        } else if name == "crate" && after_path {
            let mut paths = Vec::new();
            use_tree(&toks, k + 2, "", &mut paths);
            for p in paths {
                let first = p.split("::").next().unwrap_or("");
                if !HARNESS_ALLOWED.contains(&first) {
                    out.push(format!(
                        "line {}: crate::{p} is not generic numerics or the twin's own",
                        line_of(*at)
                    ));
                }
            }
        } else if methods.contains(name) {
            // `.series_n_per_m(` or `SJointParams::series_n_per_m(`: a model derivation.
            let prev_dot =
                k > 0 && toks[k - 1].0 == Token::Other && code.as_bytes()[toks[k - 1].1] == b'.';
            let prev_type = k > 1
                && toks[k - 1].0 == Token::Path
                && matches!(&toks[k - 2].0, Token::Ident(ty) if MODEL_ALLOWED.contains(&ty.as_str()));
            let is_call = code[at + name.len()..].trim_start().starts_with('(');
            if (prev_dot || prev_type) && is_call {
                out.push(format!(
                    "line {}: calls `{name}`, a method of the model's parameter types",
                    line_of(*at)
                ));
            }
        }
    }
    out
}

#[test]
fn the_twin_names_only_the_models_parameter_types_and_errors() {
    let methods = model_parameter_methods();
    // The rule has teeth only if it knows the derivations the parameter types carry.
    for expected in ["series_n_per_m", "shear_modulus_pa", "properties"] {
        assert!(
            methods.iter().any(|m| m == expected),
            "{expected} not found among {methods:?}"
        );
    }
    let mut files = Vec::new();
    rust_files(&root().join("harness/src/twin"), &mut files);
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    let mut problems = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for v in violations(&text, &methods) {
            problems.push(format!("{}: {v}", file.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "the twin must not use the FE model's code (ARCHITECTURE.md, \"Two implementations of \
         one specification\"):\n{}",
        problems.join("\n")
    );
}

/// The checker itself fails on what it must refuse, and passes what is allowed.
#[test]
fn the_checker_refuses_modelling_imports_and_calls() {
    let methods = model_parameter_methods();
    let bad = [
        "use covalid_model::assembly::limb_mesh;",
        "use covalid_model::{A3Params, inverse_position};",
        "use covalid_model::{A3Params, kinematics::{Pose, inverse_position}};",
        "use covalid_model::modal::*;",
        "fn f() { let g = covalid_model::joints::platform_point_map(&r); }",
        "fn f(p: &SJointParams) { let k = p.series_n_per_m(); }",
        "fn f(m: &Material) { let g = m.shear_modulus_pa(); }",
        "fn f(s: &SectionDims) { let p = s.properties(); }",
        "use crate::compare::CommonCoordinates;",
        "use crate::{signal::spectrum, validation::validate_pose};",
        "use covalid_model as model;",
    ];
    for source in bad {
        assert!(
            !violations(source, &methods).is_empty(),
            "not refused: {source}"
        );
    }
    let good = [
        "use covalid_model::{A3Params, BeamTheory, ModelError};",
        "// covalid_model::assembly::limb_mesh in a comment\nuse crate::signal::peaks;",
        "fn f(m: &Material) { let g = shear_modulus_pa(m); let e = m.youngs_modulus_pa; }",
        "let s = \"covalid_model::modal\";",
        "use super::{linear::TwinModes, lumped};",
    ];
    for source in good {
        let v = violations(source, &methods);
        assert!(v.is_empty(), "refused: {source}: {v:?}");
    }
}
