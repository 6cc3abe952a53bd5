//! The generator's error type: every failure names the file, the item and the field, with the
//! line and column where the parser gives them.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a description file (1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl Location {
    /// The line and column of byte `offset` in `source`.
    pub fn from_offset(source: &str, offset: usize) -> Self {
        let before = &source[..offset.min(source.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Location { line, column }
    }
}

/// Why a description could not be turned into a model or code.
#[derive(Debug)]
pub struct Error {
    kind: Box<ErrorKind>,
}

#[derive(Debug)]
enum ErrorKind {
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    Syntax {
        path: PathBuf,
        location: Option<Location>,
        message: String,
    },
    Invalid {
        path: PathBuf,
        location: Option<Location>,
        item: String,
        field: String,
        message: String,
    },
}

impl Error {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Error {
            kind: Box::new(ErrorKind::Io {
                path: path.to_owned(),
                source,
            }),
        }
    }

    pub(crate) fn syntax(
        path: &Path,
        location: Option<Location>,
        message: impl Into<String>,
    ) -> Self {
        Error {
            kind: Box::new(ErrorKind::Syntax {
                path: path.to_owned(),
                location,
                message: message.into(),
            }),
        }
    }

    /// A description that parses but is wrong: `item` is e.g. "link `forearm`", `field` the key.
    pub(crate) fn invalid(
        path: &Path,
        location: Option<Location>,
        item: impl Into<String>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error {
            kind: Box::new(ErrorKind::Invalid {
                path: path.to_owned(),
                location,
                item: item.into(),
                field: field.into(),
                message: message.into(),
            }),
        }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match &*self.kind {
            ErrorKind::Io { path, .. }
            | ErrorKind::Syntax { path, .. }
            | ErrorKind::Invalid { path, .. } => path,
        }
    }

    /// The line and column, where known.
    pub fn location(&self) -> Option<Location> {
        match &*self.kind {
            ErrorKind::Io { .. } => None,
            ErrorKind::Syntax { location, .. } | ErrorKind::Invalid { location, .. } => *location,
        }
    }
}

fn write_place(
    f: &mut fmt::Formatter<'_>,
    path: &Path,
    location: &Option<Location>,
) -> fmt::Result {
    write!(f, "{}", path.display())?;
    if let Some(l) = location {
        write!(f, ":{}:{}", l.line, l.column)?;
    }
    Ok(())
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &*self.kind {
            ErrorKind::Io { path, source } => {
                write!(f, "{}: cannot read: {source}", path.display())
            }
            ErrorKind::Syntax {
                path,
                location,
                message,
            } => {
                write_place(f, path, location)?;
                write!(f, ": {message}")
            }
            ErrorKind::Invalid {
                path,
                location,
                item,
                field,
                message,
            } => {
                write_place(f, path, location)?;
                write!(f, ": {item}, field `{field}`: {message}")
            }
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &*self.kind {
            ErrorKind::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// A result with the generator's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
