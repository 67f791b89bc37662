//! One finding type for every format's checks (`verify`, `validate`).

use core::fmt;

/// How serious a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// Unusual, but the engine copes (an odd header word, a width above 16).
    Warning,
    /// The engine reads garbage, crashes or shows something else than intended.
    Error,
}

impl Severity {
    /// `error` or `warning`, as the CLI prints it.
    pub const fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One broken rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finding {
    /// Error or warning.
    pub severity: Severity,
    /// Short rule name, e.g. `bitmap-last-frame`.
    pub rule: &'static str,
    /// Byte offset of the field concerned.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

impl Finding {
    /// An error-level finding.
    pub fn error(rule: &'static str, offset: usize, message: impl Into<String>) -> Self {
        Finding {
            severity: Severity::Error,
            rule,
            offset,
            message: message.into(),
        }
    }

    /// A warning-level finding.
    pub fn warning(rule: &'static str, offset: usize, message: impl Into<String>) -> Self {
        Finding {
            severity: Severity::Warning,
            rule,
            offset,
            message: message.into(),
        }
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} [{}] at 0x{:X}: {}",
            self.severity, self.rule, self.offset, self.message
        )
    }
}
