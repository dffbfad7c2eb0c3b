//! The loader's errors: each names the file it came from.

use crate::Error;
use std::path::Path;

/// The error for this file.
pub(super) struct Fail<'a>(pub(super) &'a Path);

impl Fail<'_> {
    pub(super) fn err(&self, reason: impl Into<String>) -> Error {
        Error::Load {
            path: self.0.to_owned(),
            reason: reason.into(),
        }
    }
}
