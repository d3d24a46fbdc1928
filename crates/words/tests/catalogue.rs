//! The catalogue's shape: every message in all four languages, with the same variables and
//! references, and each language's spelling rules.

use std::collections::{BTreeMap, BTreeSet};

use fluent_syntax::ast::{Entry, Expression, InlineExpression, Pattern, PatternElement};
use fluent_syntax::parser;
use hpl_words::{Language, parse_errors, source};

/// For each message (and each `id.attribute`), the variables and references it uses.
type Shape = BTreeMap<String, BTreeSet<String>>;

fn inline(e: &InlineExpression<&str>, out: &mut BTreeSet<String>) {
    match e {
        InlineExpression::VariableReference { id } => {
            out.insert(format!("${}", id.name));
        }
        InlineExpression::MessageReference { id, attribute } => {
            let attr = attribute.as_ref().map(|a| format!(".{}", a.name));
            out.insert(format!("{}{}", id.name, attr.unwrap_or_default()));
        }
        InlineExpression::TermReference { id, arguments, .. } => {
            out.insert(format!("-{}", id.name));
            for a in arguments.iter().flat_map(|a| &a.positional) {
                inline(a, out);
            }
        }
        InlineExpression::FunctionReference { id, arguments } => {
            out.insert(format!("{}()", id.name));
            for a in &arguments.positional {
                inline(a, out);
            }
            for a in &arguments.named {
                inline(&a.value, out);
            }
        }
        InlineExpression::Placeable { expression } => expression_refs(expression, out),
        InlineExpression::StringLiteral { .. } | InlineExpression::NumberLiteral { .. } => {}
    }
}

fn expression_refs(e: &Expression<&str>, out: &mut BTreeSet<String>) {
    match e {
        Expression::Inline(i) => inline(i, out),
        Expression::Select { selector, variants } => {
            inline(selector, out);
            for v in variants {
                pattern(&v.value, out);
            }
        }
    }
}

fn pattern(p: &Pattern<&str>, out: &mut BTreeSet<String>) {
    for element in &p.elements {
        if let PatternElement::Placeable { expression } = element {
            expression_refs(expression, out);
        }
    }
}

fn shape(language: Language) -> Shape {
    let resource = match parser::parse(source(language)) {
        Ok(r) => r,
        Err((_, errors)) => panic!("{language}: {errors:?}"),
    };
    let mut shape = Shape::new();
    for entry in &resource.body {
        match entry {
            Entry::Message(m) => {
                let mut refs = BTreeSet::new();
                if let Some(value) = &m.value {
                    pattern(value, &mut refs);
                }
                let id = m.id.name.to_string();
                assert!(
                    shape.insert(id.clone(), refs).is_none(),
                    "{language}: `{id}` twice"
                );
                for a in &m.attributes {
                    let mut refs = BTreeSet::new();
                    pattern(&a.value, &mut refs);
                    shape.insert(format!("{id}.{}", a.id.name), refs);
                }
            }
            Entry::Term(t) => panic!("{language}: term `{}`: the catalogue uses none", t.id.name),
            Entry::Junk { content } => panic!("{language}: junk {content:?}"),
            Entry::Comment(_) | Entry::GroupComment(_) | Entry::ResourceComment(_) => {}
        }
    }
    shape
}

#[test]
fn every_message_exists_in_every_language_with_the_same_variables() {
    assert!(parse_errors().is_empty(), "{:?}", parse_errors());
    let english = shape(Language::En);
    assert!(english.len() > 100, "{}", english.len());
    for language in &Language::ALL[1..] {
        let other = shape(*language);
        let missing: Vec<&String> = english.keys().filter(|k| !other.contains_key(*k)).collect();
        let extra: Vec<&String> = other.keys().filter(|k| !english.contains_key(*k)).collect();
        assert!(missing.is_empty(), "{language} lacks {missing:?}");
        assert!(extra.is_empty(), "{language} has more: {extra:?}");
        for (id, refs) in &english {
            assert_eq!(&other[id], refs, "{language}: `{id}`");
        }
    }
}

#[test]
fn the_shape_sees_variables_inside_selectors() {
    let english = shape(Language::En);
    let refs = &english["unmet-too-many-arrows"];
    assert_eq!(
        refs.iter().map(String::as_str).collect::<Vec<_>>(),
        ["$allowed", "$used"]
    );
    assert!(english["place-cell.at"].contains("$cell"));
}

/// Each message's text without its ids, one line per message line.
fn texts(language: Language) -> Vec<&'static str> {
    source(language)
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect()
}

#[test]
fn french_puts_a_no_break_space_before_double_punctuation() {
    for line in texts(Language::Fr) {
        for mark in [" :", " ;", " !", " ?", " %", " »", "« "] {
            // An id's `=` is followed by a plain space; a colon after it would be text.
            assert!(!line.contains(mark), "plain space in `{mark}`: {line}");
        }
    }
}

#[test]
fn german_is_spelled_the_swiss_way() {
    for line in texts(Language::De) {
        assert!(!line.contains('ß'), "ß in: {line}");
    }
}

#[test]
fn no_plain_space_splits_a_figure_or_a_percent_sign() {
    for language in Language::ALL {
        for line in texts(language) {
            assert!(!line.contains(" %"), "{language}: {line}");
            let digits: Vec<char> = line.chars().collect();
            for w in digits.windows(5) {
                let split = w[0].is_ascii_digit()
                    && w[1] == ' '
                    && w[2..].iter().all(|c| c.is_ascii_digit());
                assert!(!split, "{language}: {line}");
            }
        }
    }
}
