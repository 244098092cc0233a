//! Aids by name: the `[[aid]]` tables of a run configuration and the registry that turns
//! each into a sensor.
//!
//! An aid a configuration can name is a settings type ([`AidConfig`]: its `serde` table,
//! its `kind`, and how it becomes a [`Sensor`](crate::engine::Sensor)); a [`Registry`] maps
//! `kind` to it. Registering one is one line, `registry.register::<MyAidConfig>()`; the
//! built-in aids are registered by `nav_run::sensors::registry`.
//!
//! ```toml
//! [[aid]]
//! kind = "barometer"
//! file = "baro.txt"
//! sigma = 0.5
//! bias = { sigma = 5.0, correlation_time = 600.0 }
//! ```

use crate::engine::{AnySize, EngineError};
use crate::io::IoError;
use crate::io::aid_text::ColumnReader;
use ins_models::error_model::StochasticModel;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The default χ² gate probability of an aid's updates.
pub fn default_gate() -> Option<f64> {
    Some(0.9999)
}

/// A configured gate probability: `0` (or none) disables the gate.
pub fn gate_probability(p: Option<f64>) -> Option<f64> {
    p.filter(|&p| p > 0.0)
}

/// The χ² gate of a configured probability ([`gate_probability`]; none: no gate).
pub fn gate(p: Option<f64>) -> estimation_core::filter::Gate<f64> {
    use estimation_core::filter::Gate;
    gate_probability(p).map_or(Gate::None, Gate::Probability)
}

/// An appended error state's stochastic model in a configuration: its standard deviation
/// (the initial one, and the steady-state one of a Gauss–Markov process) and, if given, its
/// correlation time (absent: a random constant).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ErrorStateConfig {
    /// Standard deviation (units of the state).
    #[serde(deserialize_with = "crate::checked::non_negative")]
    pub sigma: f64,
    /// Correlation time \[s\] (absent: random constant).
    #[serde(deserialize_with = "crate::checked::positive_option")]
    #[serde(default)]
    pub correlation_time: Option<f64>,
}

impl ErrorStateConfig {
    /// The model, its values multiplied by `scale` (a unit change).
    pub fn model(&self, scale: f64) -> StochasticModel {
        match self.correlation_time {
            Some(tau) => StochasticModel::GaussMarkov {
                sigma: self.sigma * scale,
                correlation_time: tau,
            },
            None => StochasticModel::RandomConstant,
        }
    }
}

/// What an aid's settings are turned into a sensor with: the directory relative paths are
/// resolved against.
#[derive(Debug, Clone)]
pub struct AidContext {
    base: PathBuf,
}

impl AidContext {
    /// Paths relative to `base` (the configuration file's directory).
    pub fn new(base: impl Into<PathBuf>) -> Self {
        Self { base: base.into() }
    }

    /// `path` resolved against the configuration's directory.
    pub fn path(&self, path: &Path) -> PathBuf {
        if path.is_relative() {
            self.base.join(path)
        } else {
            path.to_path_buf()
        }
    }

    /// Opens a whitespace-separated readings file of `C` named columns, time first and
    /// strictly increasing (the format of [`crate::io::aid_text`]).
    pub fn columns<const C: usize>(
        &self,
        file: &Path,
        names: [&'static str; C],
    ) -> Result<ColumnReader<C>, IoError> {
        ColumnReader::open(self.path(file), names, true)
    }
}

/// A sensor of the run, whatever its engine's size.
pub type BoxedSensor = Box<dyn AnySize + 'static>;

/// An aid a configuration names by `kind`: the type of its `[[aid]]` table (every key but
/// `kind`; reject unknown keys with `#[serde(deny_unknown_fields)]`).
pub trait AidConfig: DeserializeOwned {
    /// The `kind = "…"` that names it.
    const KIND: &'static str;

    /// One line on what it measures (listed with the known kinds).
    const ABOUT: &'static str;

    /// The sensor of these settings, its readings opened through `context`.
    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError>;
}

/// Why an `[[aid]]` table did not become a sensor.
#[derive(Debug, thiserror::Error)]
pub enum AidError {
    /// No aid of this kind is registered.
    #[error("unknown aid kind `{kind}`; known kinds: {}", known.join(", "))]
    UnknownKind {
        /// The kind asked for.
        kind: String,
        /// The registered kinds.
        known: Vec<&'static str>,
    },
    /// The table does not fit the aid's settings type (the message names the key).
    #[error("[[aid]] kind = \"{kind}\": {}", error.message())]
    Settings {
        /// The aid's kind.
        kind: &'static str,
        /// The parser's error.
        error: toml::de::Error,
    },
    /// The settings are invalid, or a readings file cannot be opened.
    #[error("[[aid]] kind = \"{kind}\"")]
    Sensor {
        /// The aid's kind.
        kind: &'static str,
        /// What failed.
        #[source]
        source: EngineError,
    },
}

impl AidError {
    /// The key the error is about, if it names one (`unknown field `x``, `… in `x``).
    pub fn key(&self) -> Option<String> {
        let AidError::Settings { error, .. } = self else {
            return None;
        };
        let text = error.to_string();
        let quoted = |s: &str| s.split('`').nth(1).map(str::to_owned);
        if let Some(rest) = text.strip_prefix("unknown field ") {
            return quoted(rest);
        }
        text.rsplit_once("\nin ")
            .and_then(|(_, path)| quoted(path))
            .map(|k| k.split('.').next().unwrap_or_default().to_owned())
    }
}

type Build = fn(toml::Table, &AidContext) -> Result<BoxedSensor, AidError>;
type Check = fn(toml::Table) -> Result<(), AidError>;

fn settings<T: AidConfig>(table: toml::Table) -> Result<T, AidError> {
    T::deserialize(toml::Value::Table(table)).map_err(|error| AidError::Settings {
        kind: T::KIND,
        error,
    })
}

fn build<T: AidConfig>(table: toml::Table, context: &AidContext) -> Result<BoxedSensor, AidError> {
    settings::<T>(table)?
        .sensor(context)
        .map_err(|source| AidError::Sensor {
            kind: T::KIND,
            source,
        })
}

fn check<T: AidConfig>(table: toml::Table) -> Result<(), AidError> {
    settings::<T>(table).map(|_| ())
}

/// One registered aid.
#[derive(Debug, Clone, Copy)]
struct Kind {
    name: &'static str,
    about: &'static str,
    build: Build,
    check: Check,
}

/// The aids a configuration may name, by kind.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    kinds: Vec<Kind>,
}

impl Registry {
    /// No aid.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers `T` under [`AidConfig::KIND`] (replacing an aid of the same kind).
    pub fn register<T: AidConfig>(&mut self) -> &mut Self {
        self.kinds.retain(|k| k.name != T::KIND);
        self.kinds.push(Kind {
            name: T::KIND,
            about: T::ABOUT,
            build: build::<T>,
            check: check::<T>,
        });
        self
    }

    /// The registered kinds, each with its line of description.
    pub fn kinds(&self) -> impl Iterator<Item = (&'static str, &'static str)> + '_ {
        self.kinds.iter().map(|k| (k.name, k.about))
    }

    fn find(&self, kind: &str) -> Result<&Kind, AidError> {
        self.kinds
            .iter()
            .find(|k| k.name == kind)
            .ok_or_else(|| AidError::UnknownKind {
                kind: kind.to_owned(),
                known: self.kinds.iter().map(|k| k.name).collect(),
            })
    }

    /// The sensor of one `[[aid]]` table (without its `kind` key).
    pub fn build(
        &self,
        kind: &str,
        table: toml::Table,
        context: &AidContext,
    ) -> Result<BoxedSensor, AidError> {
        (self.find(kind)?.build)(table, context)
    }

    /// Whether one `[[aid]]` table names a registered kind and fits its settings type
    /// (nothing is opened).
    pub fn check(&self, kind: &str, table: toml::Table) -> Result<(), AidError> {
        (self.find(kind)?.check)(table)
    }
}
