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
}

impl Source {
    pub(super) fn parse(spec: &str) -> Source {
        match spec.strip_prefix(EMBEDDED_PREFIX) {
            Some(name) => match EMBEDDED.iter().find(|(n, _)| *n == name) {
                Some((n, _)) => Source::Embedded(n),
                None => Source::File(PathBuf::from(spec)),
            },
            None => Source::File(PathBuf::from(spec)),
        }
    }

    pub(super) fn name(&self) -> String {
        match self {
            Source::File(path) => path.display().to_string(),
            Source::Embedded(name) => format!("{EMBEDDED_PREFIX}{name}"),
        }
    }

    fn read(&self) -> Result<String, ConfigError> {
        match self {
            Source::File(path) => std::fs::read_to_string(path).map_err(|e| ConfigError {
                file: self.name(),
                line: None,
                key: String::new(),
                message: format!("cannot read the file: {e}"),
            }),
            Source::Embedded(name) => Ok(EMBEDDED
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, text)| text.to_string())
                .unwrap_or_default()),
        }
    }

    /// A file named in this one, relative to it.
    pub(super) fn sibling(&self, name: &str) -> Source {
        match self {
            Source::File(path) => Source::File(path.parent().unwrap_or(Path::new(".")).join(name)),
            Source::Embedded(_) => Source::parse(&format!("{EMBEDDED_PREFIX}{name}")),
        }
    }
}

pub(super) fn parse_toml<T: for<'de> Deserialize<'de>>(source: &Source) -> Result<T, ConfigError> {
    let text = source.read()?;
    let line_of = |offset: usize| text.get(..offset).map(|t| t.matches('\n').count() + 1);
    let deserializer = toml::de::Deserializer::parse(&text).map_err(|e| ConfigError {
        file: source.name(),
        line: e.span().and_then(|s| line_of(s.start)),
        key: String::new(),
        message: e.message().to_string(),
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError {
            file: source.name(),
            line: inner.span().and_then(|s| line_of(s.start)),
            key: if key == "." { String::new() } else { key },
            message: inner.message().to_string(),
        }
    })
}
