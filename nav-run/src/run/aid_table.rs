//! One `[[aid]]` table of a run configuration: its `kind`, its other keys (read later by
//! the aid's own settings type, [`nav_engine::registry::AidConfig`]), and where each key is in
//! the file, so that an error found when the aid is built still names file, line and
//! column.

use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;
use toml::Spanned;

/// A place in the configuration text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Position {
    /// Byte offset.
    pub offset: usize,
    /// 1-based line (0: not located).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

impl Position {
    fn at(offset: usize) -> Self {
        Self {
            offset,
            ..Self::default()
        }
    }

    fn locate(&mut self, text: &str) {
        (self.line, self.column) = line_column(text, self.offset);
    }
}

/// The 1-based line and column of the byte `offset` of `text`.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, column)
}

/// One `[[aid]]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct AidTable {
    /// `kind = "…"`: which aid (a registered [`AidConfig::KIND`](nav_engine::registry::AidConfig::KIND)).
    pub kind: String,
    /// Every other key.
    pub table: toml::Table,
    header: Position,
    kind_at: Position,
    /// Each key with the positions of the key and of its value.
    keys: Vec<(String, Position, Position)>,
}

impl AidTable {
    /// A table made in code (not located in a file).
    pub fn new(kind: impl Into<String>, table: toml::Table) -> Self {
        Self {
            kind: kind.into(),
            table,
            header: Position::default(),
            kind_at: Position::default(),
            keys: Vec::new(),
        }
    }

    /// Turns the byte offsets into lines and columns of `text`.
    pub(crate) fn locate(&mut self, text: &str) {
        self.header.locate(text);
        self.kind_at.locate(text);
        for (_, k, v) in &mut self.keys {
            k.locate(text);
            v.locate(text);
        }
    }

    /// The table's header.
    pub fn header(&self) -> Position {
        self.header
    }

    /// The value of `kind`.
    pub fn kind_position(&self) -> Position {
        self.kind_at
    }

    /// The key `key` (`value`: its value instead), or the header if there is no such key.
    pub fn position(&self, key: &str, value: bool) -> Position {
        self.keys
            .iter()
            .find(|(k, _, _)| k == key)
            .map_or(self.header, |(_, k, v)| if value { *v } else { *k })
    }
}

impl<'de> Deserialize<'de> for AidTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        type Raw = Spanned<BTreeMap<Spanned<String>, Spanned<toml::Value>>>;
        let raw = Raw::deserialize(d)?;
        let header = Position::at(raw.span().start);
        let mut kind = None;
        let mut table = toml::Table::new();
        let mut keys = Vec::new();
        for (k, v) in raw.into_inner() {
            let (k_at, v_at) = (Position::at(k.span().start), Position::at(v.span().start));
            let (k, v) = (k.into_inner(), v.into_inner());
            if k == "kind" {
                match v {
                    toml::Value::String(s) => kind = Some((s, v_at)),
                    _ => return Err(serde::de::Error::custom("`kind` must be a string")),
                }
                continue;
            }
            keys.push((k.clone(), k_at, v_at));
            table.insert(k, v);
        }
        let Some((kind, kind_at)) = kind else {
            return Err(serde::de::Error::custom(
                "an [[aid]] table needs `kind = \"…\"`, the name of a registered aid",
            ));
        };
        Ok(Self {
            kind,
            table,
            header,
            kind_at,
            keys,
        })
    }
}
