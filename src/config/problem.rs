//! Configuration errors and the problem collector used while validating.
//!
//! Owns [`ConfigError`] (what `Site::load` returns), [`Problem`] (one finding with its key path,
//! e.g. `model.soil.layers[2].poisson_ratio`) and the crate-internal `Checker` that accumulates
//! problems and warnings so that validation reports everything at once (style §4 rule 6). It
//! knows nothing about the schema itself.

use serde::Serialize;
use std::fmt;
use std::path::PathBuf;

/// One validation finding: a dotted key path and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct Problem {
    /// Key path inside the file, e.g. `sensors[0].criteria[1]` (empty for the file as a whole).
    pub path: String,
    /// Lowercase message without a trailing period.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

/// The sections of a site's physical model, as the `NoModel` error names them.
pub const MODEL_SECTIONS: &str = "[model.soil], [model.tunnel], [model.fe], [model.train], \
     [model.track], [model.irregularity], [[model.fst]] and [model.piles]";

/// Why a site configuration could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file (or `site.toml` inside the given directory) could not be read.
    #[error("cannot read site configuration {}: {source}", path.display())]
    Io {
        /// The file that was tried.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML (syntax); serde stops at the first such error.
    #[error("site configuration {} is not valid toml: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// The site has no `[model]`, and the command needs the physical model.
    #[error(
        "site {} has no [model]: this command needs the site's physical model \
         ({MODEL_SECTIONS}); a monitoring-only site runs replay, analyze and serve \
         (without [calibration])",
        path.display()
    )]
    NoModel {
        /// The site file.
        path: PathBuf,
    },
    /// The file parsed but has problems; all of them are listed.
    #[error("invalid site configuration {}: {} problem(s):\n{}", path.display(), problems.len(), render(problems))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found, in file order of discovery (unknown keys first).
        problems: Vec<Problem>,
    },
}

fn render(problems: &[Problem]) -> String {
    problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n")
}

/// Accumulates problems (errors) and warnings during validation.
#[derive(Debug, Default)]
pub(crate) struct Checker {
    pub problems: Vec<Problem>,
    pub warnings: Vec<Problem>,
}

impl Checker {
    pub fn err(&mut self, path: &str, message: impl Into<String>) {
        self.problems.push(Problem { path: path.to_string(), message: message.into() });
    }
    pub fn warn(&mut self, path: &str, message: impl Into<String>) {
        self.warnings.push(Problem { path: path.to_string(), message: message.into() });
    }
    /// `v` must be finite and > 0.
    pub fn positive(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.err(path, format!("{v} must be positive"));
        }
    }
    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.err(path, format!("{v} must be zero or positive"));
        }
    }
    /// `v` must lie in the open interval (lo, hi).
    pub fn open_range(&mut self, path: &str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && v > lo && v < hi) {
            self.err(path, format!("{v} is outside ({lo}, {hi})"));
        }
    }
    /// `v` must lie in [lo, hi).
    pub fn half_open_range(&mut self, path: &str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && v >= lo && v < hi) {
            self.err(path, format!("{v} is outside [{lo}, {hi})"));
        }
    }
    /// `v` must exceed `than` (NaN never does); `message` says what is wrong otherwise.
    pub fn greater(&mut self, path: &str, v: f64, than: f64, message: &str) {
        if v.partial_cmp(&than) != Some(std::cmp::Ordering::Greater) {
            self.err(path, format!("{v} {message}"));
        }
    }
    /// `v` must be one of `allowed`.
    pub fn one_of(&mut self, path: &str, v: &str, allowed: &[&str]) -> bool {
        let ok = allowed.contains(&v);
        if !ok {
            self.err(path, format!("unknown value {v:?}; expected one of {allowed:?}"));
        }
        ok
    }
    /// Warn when `given` differs from `implied` by more than `tol` (relative).
    pub fn consistent(&mut self, path: &str, given: f64, implied: f64, tol: f64, what: &str) {
        if implied.is_finite() && given.is_finite() && ((given - implied) / implied).abs() > tol {
            self.warn(
                path,
                format!(
                    "given {given} disagrees with {implied:.4} implied by {what} ({:+.1} %, \
                     tolerance {:.0} %)",
                    (given - implied) / implied * 100.0,
                    tol * 100.0
                ),
            );
        }
    }
}
