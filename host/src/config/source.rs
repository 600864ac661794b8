//! Where a config's text comes from, and TOML into a file's structure with
//! the file, line and key of every error.

use super::ConfigError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The configs shipped in `configs/`, by file name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("baxter.toml", include_str!("../../../configs/baxter.toml")),
    (
        "baxter-order.toml",
        include_str!("../../../configs/baxter-order.toml"),
    ),
    (
        "baxter-axes.toml",
        include_str!("../../../configs/baxter-axes.toml"),
    ),
    ("arm4.toml", include_str!("../../../configs/arm4.toml")),
    (
        "arm4-order.toml",
        include_str!("../../../configs/arm4-order.toml"),
    ),
    (
        "paper-order.toml",
        include_str!("../../../configs/paper-order.toml"),
    ),
    (
        "paper-axes.toml",
        include_str!("../../../configs/paper-axes.toml"),
    ),
];

/// The prefix that selects an embedded config instead of a file.
pub const EMBEDDED_PREFIX: &str = "embedded:";

/// Where a config's text came from.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Source {
    File(PathBuf),
    Embedded(&'static str),
    /// `embedded:NAME` with a name that is not shipped.
    UnknownEmbedded(String),
}

impl Source {
    pub(super) fn parse(spec: &str) -> Source {
        match spec.strip_prefix(EMBEDDED_PREFIX) {
            Some(name) => match EMBEDDED.iter().find(|(n, _)| *n == name) {
                Some((n, _)) => Source::Embedded(n),
                None => Source::UnknownEmbedded(name.to_string()),
            },
            None => Source::File(PathBuf::from(spec)),
        }
    }

    pub(super) fn name(&self) -> String {
        match self {
            Source::File(path) => path.display().to_string(),
            Source::Embedded(name) => format!("{EMBEDDED_PREFIX}{name}"),
            Source::UnknownEmbedded(name) => format!("{EMBEDDED_PREFIX}{name}"),
        }
    }

    fn read(&self) -> Result<String, ConfigError> {
        let error = |message: String| ConfigError {
            file: self.name(),
            line: None,
            key: String::new(),
            message,
        };
        match self {
            Source::File(path) => std::fs::read_to_string(path)
                .map_err(|e| error(format!("cannot read the file: {e}"))),
            Source::Embedded(name) => Ok(EMBEDDED
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, text)| text.to_string())
                .unwrap_or_default()),
            Source::UnknownEmbedded(_) => {
                let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
                Err(error(format!(
                    "no such embedded config; the shipped ones are {}",
                    names.join(", ")
                )))
            }
        }
    }

    /// A file named in this one, relative to it.
    pub(super) fn sibling(&self, name: &str) -> Source {
        match self {
            Source::File(path) => Source::File(path.parent().unwrap_or(Path::new(".")).join(name)),
            Source::Embedded(_) | Source::UnknownEmbedded(_) => {
                Source::parse(&format!("{EMBEDDED_PREFIX}{name}"))
            }
        }
    }
}

/// A parsed file: its structure, and its text for the line of a key.
#[derive(Debug)]
pub(super) struct Parsed<T> {
    pub(super) value: T,
    file: String,
    text: String,
}

impl<T> Parsed<T> {
    /// An error at `key` (dotted, `arm[0].module[2].next.xyz`) of this
    /// file, on the line of the key where the file has it.
    pub(super) fn error(&self, key: impl Into<String>, message: impl Into<String>) -> ConfigError {
        let key = key.into();
        ConfigError {
            file: self.file.clone(),
            line: line_of_key(&self.text, &key),
            key,
            message: message.into(),
        }
    }
}

pub(super) fn parse_toml<T: for<'de> Deserialize<'de>>(
    source: &Source,
) -> Result<Parsed<T>, ConfigError> {
    let text = source.read()?;
    let line_of = |offset: usize| line_of_offset(&text, offset);
    let deserializer = toml::de::Deserializer::parse(&text).map_err(|e| ConfigError {
        file: source.name(),
        line: e.span().and_then(|s| line_of(s.start)),
        key: String::new(),
        message: e.message().to_string(),
    })?;
    let value = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError {
            file: source.name(),
            line: inner.span().and_then(|s| line_of(s.start)),
            key: if key == "." { String::new() } else { key },
            message: inner.message().to_string(),
        }
    })?;
    Ok(Parsed {
        value,
        file: source.name(),
        text,
    })
}

fn line_of_offset(text: &str, offset: usize) -> Option<usize> {
    text.get(..offset).map(|t| t.matches('\n').count() + 1)
}

/// The line of the value at a dotted key (`arm[0].module[2].next.xyz`), or
/// of the deepest part of the key the text has.
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let document = DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut span = None;
    for segment in key.split('.').filter(|s| !s.is_empty()) {
        let mut parts = segment.split('[');
        let name = parts.next().unwrap_or_default();
        let Some((_, mut value)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name) else {
            break;
        };
        span = Some(value.span());
        for index in parts {
            let index: Option<usize> = index.trim_end_matches(']').parse().ok();
            match (value.get_ref(), index) {
                (DeValue::Array(items), Some(i)) => match items.get(i) {
                    Some(item) => value = item,
                    None => break,
                },
                _ => break,
            }
            span = Some(value.span());
        }
        match value.get_ref() {
            DeValue::Table(inner) => table = inner,
            _ => break,
        }
    }
    span.and_then(|s| line_of_offset(text, s.start))
}
