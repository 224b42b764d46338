//! The error of the VTK writers: what was wrong with the data or which file could not be
//! written, with the place (level, patch, output step) it happened in.

use std::path::PathBuf;

/// Why a VTK file was not written.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// The data handed to a writer are inconsistent (layouts, centrings, names, sizes).
    #[error("{0}")]
    Invalid(String),
    /// A file could not be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The stream a writer encodes into failed.
    #[error("writing the stream: {0}")]
    Stream(#[from] std::io::Error),
    /// vtkio refused the model or failed to serialise it.
    #[error("vtkio: {0}")]
    Vtkio(String),
    /// One of the above, where it happened.
    #[error("{context}: {source}")]
    In {
        context: String,
        #[source]
        source: Box<VtkError>,
    },
}

/// The writers' result.
pub type Result<T> = std::result::Result<T, VtkError>;

/// Where an error happened, for results of the writers and of the calls they make.
pub trait Context<T> {
    /// The error wrapped in `context`.
    fn context(self, context: &str) -> Result<T>;
    /// The error wrapped in the context `f` makes (only on error).
    fn with_context(self, f: impl FnOnce() -> String) -> Result<T>;
}

impl<T, E: Into<VtkError>> Context<T> for std::result::Result<T, E> {
    fn context(self, context: &str) -> Result<T> {
        self.with_context(|| context.to_string())
    }
    fn with_context(self, f: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|e| VtkError::In {
            context: f(),
            source: Box::new(e.into()),
        })
    }
}

impl<T> Context<T> for Option<T> {
    fn context(self, context: &str) -> Result<T> {
        self.ok_or_else(|| VtkError::Invalid(context.to_string()))
    }
    fn with_context(self, f: impl FnOnce() -> String) -> Result<T> {
        self.ok_or_else(|| VtkError::Invalid(f()))
    }
}

impl From<vtkio::Error> for VtkError {
    fn from(e: vtkio::Error) -> Self {
        VtkError::Vtkio(e.to_string())
    }
}

impl From<vtkio::xml::Error> for VtkError {
    fn from(e: vtkio::xml::Error) -> Self {
        VtkError::Vtkio(e.to_string())
    }
}

impl From<std::num::TryFromIntError> for VtkError {
    fn from(e: std::num::TryFromIntError) -> Self {
        VtkError::Invalid(e.to_string())
    }
}

impl From<std::string::FromUtf8Error> for VtkError {
    fn from(e: std::string::FromUtf8Error) -> Self {
        VtkError::Invalid(e.to_string())
    }
}

/// `Err(VtkError::Invalid(format!(...)))` unless `cond`.
macro_rules! ensure {
    ($cond:expr) => {
        if !$cond {
            return Err($crate::io::vtk::VtkError::Invalid(format!(
                "check failed: {}",
                stringify!($cond)
            )));
        }
    };
    ($cond:expr, $($arg:tt)+) => {
        if !$cond {
            return Err($crate::io::vtk::VtkError::Invalid(format!($($arg)+)));
        }
    };
}

/// `return Err(VtkError::Invalid(format!(...)))`.
macro_rules! bail {
    ($($arg:tt)+) => {
        return Err($crate::io::vtk::VtkError::Invalid(format!($($arg)+)))
    };
}

pub(crate) use {bail, ensure};

/// A failed file write at `path`.
pub(crate) fn write_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> VtkError + '_ {
    move |source| VtkError::Write {
        path: path.to_path_buf(),
        source,
    }
}
