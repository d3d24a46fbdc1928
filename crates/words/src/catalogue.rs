//! The Fluent catalogue: one `.ftl` resource per language, embedded, parsed once into a
//! thread-safe bundle, and the one place where a message is looked up and formatted.

use std::sync::OnceLock;

use fluent_bundle::concurrent::FluentBundle;
use fluent_bundle::{FluentArgs, FluentResource, FluentValue};
use unic_langid::LanguageIdentifier;

use crate::Language;

/// The embedded sources, in the order of [`Language::ALL`].
const SOURCES: [&str; 4] = [
    include_str!("../locales/en/hpl.ftl"),
    include_str!("../locales/fr/hpl.ftl"),
    include_str!("../locales/de/hpl.ftl"),
    include_str!("../locales/it/hpl.ftl"),
];

/// What can go wrong when a message is looked up and formatted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum WordsError {
    /// The language's catalogue has no such message (or no such attribute of it).
    #[error("the {language} catalogue has no message `{id}`")]
    Missing {
        /// The language asked for.
        language: Language,
        /// The message id, with `.attribute` when one was asked for.
        id: String,
    },
    /// Fluent reported errors while formatting (a missing variable, a broken reference); the
    /// text it made anyway shows them as `{$name}`.
    #[error("the {language} message `{id}`: {detail}")]
    Format {
        /// The language asked for.
        language: Language,
        /// The message id.
        id: String,
        /// Fluent's errors, joined.
        detail: String,
    },
    /// The embedded catalogue does not parse (a bug caught by the tests).
    #[error("the {language} catalogue does not parse: {detail}")]
    Parse {
        /// The language whose resource is broken.
        language: Language,
        /// The parser's errors, joined.
        detail: String,
    },
}

/// A value for a message's variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    /// A number: plural forms are chosen by it. Counts, steps, pages.
    Number(i64),
    /// Text, put in as it is (figures already formatted, place phrases, arrows).
    Text(String),
}

impl From<i64> for Arg {
    fn from(n: i64) -> Arg {
        Arg::Number(n)
    }
}

impl From<i32> for Arg {
    fn from(n: i32) -> Arg {
        Arg::Number(i64::from(n))
    }
}

impl From<usize> for Arg {
    fn from(n: usize) -> Arg {
        Arg::Number(i64::try_from(n).unwrap_or(i64::MAX))
    }
}

impl From<&str> for Arg {
    fn from(s: &str) -> Arg {
        Arg::Text(s.to_string())
    }
}

impl From<String> for Arg {
    fn from(s: String) -> Arg {
        Arg::Text(s)
    }
}

struct Catalogue {
    bundles: Vec<FluentBundle<FluentResource>>,
    parse_errors: Vec<WordsError>,
}

static CATALOGUE: OnceLock<Catalogue> = OnceLock::new();

fn catalogue() -> &'static Catalogue {
    CATALOGUE.get_or_init(|| {
        let mut parse_errors = Vec::new();
        let bundles = Language::ALL
            .into_iter()
            .map(|language| {
                let resource = match FluentResource::try_new(source(language).to_string()) {
                    Ok(r) => r,
                    // Keep what parsed, so that one broken entry does not silence the rest.
                    Err((r, errors)) => {
                        parse_errors.push(WordsError::Parse {
                            language,
                            detail: join(errors.iter().map(|e| e.to_string())),
                        });
                        r
                    }
                };
                let langid: LanguageIdentifier = language
                    .code()
                    .parse()
                    .expect("the four codes are valid language identifiers");
                let mut bundle = FluentBundle::new_concurrent(vec![langid]);
                // Children's and teachers' text goes to terminals and printed pages, not only
                // to bidirectional web pages: no U+2068/U+2069 round the placeables.
                bundle.set_use_isolating(false);
                if let Err(errors) = bundle.add_resource(resource) {
                    parse_errors.push(WordsError::Parse {
                        language,
                        detail: join(errors.iter().map(|e| e.to_string())),
                    });
                }
                bundle
            })
            .collect();
        Catalogue {
            bundles,
            parse_errors,
        }
    })
}

fn join(items: impl Iterator<Item = String>) -> String {
    items.collect::<Vec<_>>().join("; ")
}

fn bundle(language: Language) -> &'static FluentBundle<FluentResource> {
    let index = Language::ALL
        .iter()
        .position(|&l| l == language)
        .expect("every language is in ALL");
    &catalogue().bundles[index]
}

/// The catalogue's Fluent source for `language`, as embedded (`locales/<code>/hpl.ftl`).
pub fn source(language: Language) -> &'static str {
    let index = Language::ALL
        .iter()
        .position(|&l| l == language)
        .expect("every language is in ALL");
    SOURCES[index]
}

/// Errors met while the embedded catalogue was parsed; empty unless a `.ftl` file is broken
/// (the tests make sure it is not).
pub fn parse_errors() -> &'static [WordsError] {
    &catalogue().parse_errors
}

/// Whether `language`'s catalogue has the message `id`.
pub fn has_message(language: Language, id: &str) -> bool {
    bundle(language).has_message(id)
}

fn fluent_args(args: &[(&str, Arg)]) -> FluentArgs<'static> {
    let mut out = FluentArgs::new();
    for (name, value) in args {
        let value: FluentValue<'static> = match value {
            Arg::Number(n) => FluentValue::from(*n),
            Arg::Text(s) => FluentValue::from(s.clone()),
        };
        out.set(name.to_string(), value);
    }
    out
}

/// Formats `id` (or its attribute `attr`) in `language`, strictly.
pub(crate) fn try_format(
    language: Language,
    id: &str,
    attr: Option<&str>,
    args: &[(&str, Arg)],
) -> Result<String, WordsError> {
    let full_id = || match attr {
        Some(a) => format!("{id}.{a}"),
        None => id.to_string(),
    };
    let missing = || WordsError::Missing {
        language,
        id: full_id(),
    };
    let bundle = bundle(language);
    let message = bundle.get_message(id).ok_or_else(missing)?;
    let pattern = match attr {
        Some(a) => message.get_attribute(a).ok_or_else(missing)?.value(),
        None => message.value().ok_or_else(missing)?,
    };
    let fluent_args = fluent_args(args);
    let mut errors = Vec::new();
    let text = bundle.format_pattern(pattern, Some(&fluent_args), &mut errors);
    if errors.is_empty() {
        Ok(text.into_owned())
    } else {
        Err(WordsError::Format {
            language,
            id: full_id(),
            detail: join(errors.iter().map(|e| e.to_string())),
        })
    }
}

/// Formats `id` in `language`; a message missing there comes in English, one missing in
/// English too as its id, and Fluent's text is kept when it reports errors. Every problem is
/// pushed to `errors`, which the public functions drop and the tests read.
pub(crate) fn words(
    language: Language,
    id: &str,
    attr: Option<&str>,
    args: &[(&str, Arg)],
    errors: &mut Vec<WordsError>,
) -> String {
    match try_format(language, id, attr, args) {
        Ok(text) => text,
        Err(e @ WordsError::Missing { .. }) => {
            errors.push(e);
            if language == Language::En {
                return id.to_string();
            }
            words(Language::En, id, attr, args, errors)
        }
        Err(e) => {
            errors.push(e);
            // Fluent's own rendering, with the problem shown in place.
            let bundle = bundle(language);
            let pattern = bundle.get_message(id).and_then(|m| match attr {
                Some(a) => m.get_attribute(a).map(|a| a.value()),
                None => m.value(),
            });
            match pattern {
                Some(p) => bundle
                    .format_pattern(p, Some(&fluent_args(args)), &mut Vec::new())
                    .into_owned(),
                None => id.to_string(),
            }
        }
    }
}

/// The message `id` in `language`, formatted with `args`, strictly: an error when the
/// message is missing or Fluent reports one (a variable not given).
///
/// # Errors
/// [`WordsError::Missing`] or [`WordsError::Format`].
pub fn try_message(
    language: Language,
    id: &str,
    args: &[(&str, Arg)],
) -> Result<String, WordsError> {
    try_format(language, id, None, args)
}

/// The message `id` in `language`, formatted with `args`. Never fails: a message missing in
/// `language` comes in English, one missing in English too comes as its id. For the ids, see
/// the crate's documentation.
pub fn message(language: Language, id: &str, args: &[(&str, Arg)]) -> String {
    words(language, id, None, args, &mut Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_resource_parses_and_loads() {
        assert_eq!(parse_errors(), &[] as &[WordsError]);
        for language in Language::ALL {
            assert!(has_message(language, "headline-well-done"), "{language}");
        }
    }

    #[test]
    fn placeables_are_not_isolated_and_plurals_follow_the_language() {
        let one = [("allowed", Arg::from(1usize)), ("used", Arg::from(2usize))];
        let many = [("allowed", Arg::from(3usize)), ("used", Arg::from(5usize))];
        assert_eq!(
            try_message(Language::En, "unmet-too-many-arrows", &many).unwrap(),
            "Use at most 3 arrows: you used 5."
        );
        assert_eq!(
            try_message(Language::En, "unmet-too-many-arrows", &one).unwrap(),
            "Use at most 1 arrow: you used 2."
        );
        assert_eq!(
            try_message(Language::De, "unmet-too-many-arrows", &one).unwrap(),
            "Verwende höchstens 1 Pfeil: Du hast 2 gebraucht."
        );
        assert_eq!(
            try_message(Language::It, "unmet-too-many-arrows", &many).unwrap(),
            "Usa al massimo 3 frecce: ne hai usate 5."
        );
    }

    #[test]
    fn a_missing_message_falls_back_to_english_then_to_its_id() {
        let mut errors = Vec::new();
        assert_eq!(
            words(Language::Fr, "no-such-id", None, &[], &mut errors),
            "no-such-id"
        );
        assert_eq!(errors.len(), 2, "{errors:?}");
        assert!(matches!(
            try_message(Language::De, "no-such-id", &[]),
            Err(WordsError::Missing { .. })
        ));
    }

    #[test]
    fn a_missing_variable_is_an_error_and_shows_in_place() {
        let err = try_message(Language::En, "run-left-map", &[]).unwrap_err();
        assert!(matches!(err, WordsError::Format { .. }), "{err}");
        let mut errors = Vec::new();
        let text = words(Language::En, "run-left-map", None, &[], &mut errors);
        assert!(text.contains("{$step}"), "{text}");
        assert_eq!(errors.len(), 1);
    }
}
