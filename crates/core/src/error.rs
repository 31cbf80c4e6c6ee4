//! The one error type of the library. Every message names the field or argument and the
//! value that is wrong.

use std::path::PathBuf;

/// Everything that can go wrong in stewart-vib.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A value that breaks a rule of the model: `field` names it the way the platform file,
    /// the grid spec or the API spells it.
    #[error("{field}: {reason} (got {value})")]
    Invalid {
        /// Where the value came from, e.g. `payload.mass` or `grid axis x`.
        field: String,
        /// The offending value as the user wrote it.
        value: String,
        /// What rule it breaks.
        reason: String,
    },
    /// A platform file that is not valid TOML/JSON or does not have the expected fields.
    #[error("{format} error: {message}")]
    Syntax {
        /// `TOML` or `JSON`.
        format: &'static str,
        /// The parser's message, with its line and column.
        message: String,
    },
    /// A file that could not be read. The message carries the operating system's reason,
    /// so [`std::error::Error::source`] is `None`: a reporter that prints the chain of
    /// sources (`anyhow`'s `{:#}`) shows the reason once.
    #[error("could not read {}: {error}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// The operating system's reason.
        error: std::io::Error,
    },
    /// A numerical routine that did not converge (never expected on valid input).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// `Result` with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), value: value.to_string(), reason: reason.into() }
    }
}

/// Error unless `x` is finite.
pub(crate) fn finite(field: &str, x: f64) -> Result<f64> {
    if x.is_finite() { Ok(x) } else { Err(Error::invalid(field, x, "must be a finite number")) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reason of an unreadable file appears once in the whole chain of messages (it
    /// was printed twice: in the message and again as its source).
    #[test]
    fn io_error_reason_is_printed_once() {
        let e = crate::Platform::from_path("/nonexistent-dir/hexapod.toml").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e:?}");
        let mut chain = vec![e.to_string()];
        let mut cause = std::error::Error::source(&e);
        while let Some(c) = cause {
            chain.push(c.to_string());
            cause = c.source();
        }
        let all = chain.join(": ");
        let os = std::fs::read("/nonexistent-dir/hexapod.toml").unwrap_err().to_string();
        assert_eq!(all.matches(&os).count(), 1, "{all:?}");
        assert!(all.contains("/nonexistent-dir/hexapod.toml"), "{all:?}");
    }
}
