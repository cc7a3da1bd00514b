//! Errors that name the file and the field a user has to fix.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with one field of an input file.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// Dotted path of the field, e.g. `arm.upper_arm` or `obstacles[2].size`.
    pub field: String,
    /// What is wrong, and where possible what would be right.
    pub message: String,
}

impl FieldError {
    /// An error about `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.field, self.message)
        }
    }
}

/// An input file that cannot be used, with the reason on one line:
/// `scenes/x.toml: arm.upper_arm: must be > 0, got -0.3`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {error}", file.display())]
pub struct SceneError {
    /// The file as the user named it.
    pub file: PathBuf,
    /// The field at fault, and why.
    pub error: FieldError,
}

impl SceneError {
    /// An error in `file`.
    #[must_use]
    pub fn new(file: &Path, error: FieldError) -> Self {
        Self {
            file: file.to_path_buf(),
            error,
        }
    }
}
