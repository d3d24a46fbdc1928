//! The four languages HPL speaks, and how a tag or a locale names one.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A language of the catalogue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Language {
    /// English, the language of the code and the fallback for a missing message.
    En,
    /// French.
    Fr,
    /// German (Swiss spelling: no ß).
    De,
    /// Italian.
    It,
}

/// A tag that names none of the four languages.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown language `{0}`: HPL speaks en (English), fr (Français), de (Deutsch) and it (Italiano)"
)]
pub struct UnknownLanguage(pub String);

impl Language {
    /// All four, English first.
    pub const ALL: [Language; 4] = [Language::En, Language::Fr, Language::De, Language::It];

    /// The two-letter code (ISO 639-1), e.g. `fr`.
    pub fn code(self) -> &'static str {
        match self {
            Language::En => "en",
            Language::Fr => "fr",
            Language::De => "de",
            Language::It => "it",
        }
    }

    /// The language's name in itself, for a language menu: "Français".
    pub fn own_name(self) -> &'static str {
        match self {
            Language::En => "English",
            Language::Fr => "Français",
            Language::De => "Deutsch",
            Language::It => "Italiano",
        }
    }

    /// The language of a POSIX locale in the environment, looked up with `get` in the order
    /// `LC_ALL`, `LC_MESSAGES`, `LANG` (the first one set and not empty decides, as in
    /// gettext); `None` when that one is `C`, `POSIX` or a language HPL does not speak.
    /// [`Language::from_env`] passes [`std::env::var`].
    pub fn from_env_with(get: impl Fn(&str) -> Option<String>) -> Option<Language> {
        ["LC_ALL", "LC_MESSAGES", "LANG"]
            .iter()
            .filter_map(|name| get(name))
            .find(|value| !value.is_empty())
            .and_then(|value| value.parse().ok())
    }

    /// The language of this process's locale, as [`Language::from_env_with`].
    pub fn from_env() -> Option<Language> {
        Language::from_env_with(|name| std::env::var(name).ok())
    }

    /// The first language of an HTTP `Accept-Language` header that HPL speaks, by quality
    /// (`q`), the header's order breaking ties; `None` when it names none of the four.
    pub fn from_accept_language(header: &str) -> Option<Language> {
        let mut ranked: Vec<(f64, usize, Language)> = header
            .split(',')
            .enumerate()
            .filter_map(|(i, item)| {
                let mut parts = item.split(';');
                let language = parts.next()?.trim().parse().ok()?;
                let q = parts
                    .filter_map(|p| p.trim().strip_prefix("q="))
                    .find_map(|q| q.trim().parse::<f64>().ok())
                    .unwrap_or(1.0);
                (q > 0.0).then_some((q, i, language))
            })
            .collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        ranked.first().map(|r| r.2)
    }
}

impl fmt::Display for Language {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

impl FromStr for Language {
    type Err = UnknownLanguage;

    /// A tag by its first two letters: `fr`, `FR`, `fr-CH`, `de_CH.UTF-8`, `it@euro`. The
    /// two letters must stand alone (end of tag or a separator after them), so `frisian` is no
    /// French.
    fn from_str(s: &str) -> Result<Language, UnknownLanguage> {
        let tag = s.trim();
        let unknown = || UnknownLanguage(tag.to_string());
        let mut chars = tag.chars();
        let code: String = chars
            .by_ref()
            .take(2)
            .collect::<String>()
            .to_ascii_lowercase();
        if chars.next().is_some_and(|c| c.is_alphanumeric()) {
            return Err(unknown());
        }
        Language::ALL
            .into_iter()
            .find(|l| l.code() == code)
            .ok_or_else(unknown)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_are_read_by_their_first_two_letters() {
        for (tag, language) in [
            ("en", Language::En),
            ("fr", Language::Fr),
            ("de", Language::De),
            ("it", Language::It),
            ("en-GB", Language::En),
            ("fr_CH.UTF-8", Language::Fr),
            ("DE-ch", Language::De),
            (" it@euro ", Language::It),
        ] {
            assert_eq!(tag.parse::<Language>(), Ok(language), "{tag}");
        }
        for tag in ["", "e", "es", "rm-CH", "frisian", "english", "C", "POSIX"] {
            let err = tag.parse::<Language>().unwrap_err();
            let message = err.to_string();
            for code in ["en", "fr", "de", "it"] {
                assert!(message.contains(code), "{message}");
            }
            assert!(message.contains(&format!("`{}`", tag.trim())), "{message}");
        }
    }

    #[test]
    fn codes_round_trip_and_names_are_in_the_language_itself() {
        for language in Language::ALL {
            assert_eq!(language.code().parse::<Language>(), Ok(language));
            assert_eq!(language.to_string(), language.code());
        }
        assert_eq!(Language::Fr.own_name(), "Français");
        assert_eq!(Language::De.own_name(), "Deutsch");
        assert_eq!(Language::It.own_name(), "Italiano");
    }

    #[test]
    fn the_locale_follows_gettexts_order() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            Language::from_env_with(env(&[("LANG", "de_CH.UTF-8")])),
            Some(Language::De)
        );
        assert_eq!(
            Language::from_env_with(env(&[("LANG", "de_CH.UTF-8"), ("LC_ALL", "it_CH")])),
            Some(Language::It)
        );
        assert_eq!(
            Language::from_env_with(env(&[("LC_ALL", ""), ("LC_MESSAGES", "fr_CH")])),
            Some(Language::Fr)
        );
        assert_eq!(
            Language::from_env_with(env(&[("LC_ALL", "C"), ("LANG", "fr_CH")])),
            None
        );
        assert_eq!(Language::from_env_with(env(&[])), None);
    }

    #[test]
    fn accept_language_takes_the_best_spoken_one() {
        assert_eq!(
            Language::from_accept_language("rm-CH, de-CH;q=0.9, en;q=0.8"),
            Some(Language::De)
        );
        assert_eq!(
            Language::from_accept_language("en;q=0.5, it;q=0.7"),
            Some(Language::It)
        );
        assert_eq!(
            Language::from_accept_language("fr-CH, de"),
            Some(Language::Fr)
        );
        assert_eq!(Language::from_accept_language("fr;q=0, es"), None);
        assert_eq!(Language::from_accept_language(""), None);
    }
}
