//! The library errors as the Python exceptions of `burstcoast.errors`, with the same one-line
//! messages the command line prints.

use pyo3::prelude::*;
use pyo3::types::PyType;

/// The exception classes of `burstcoast.errors`.
#[derive(Clone, Copy)]
pub enum Kind {
    /// An option, value or request outside what is allowed.
    Invalid,
    /// A case file (or dictionary) that is unreadable or invalid.
    Case,
    /// An input the call reads (a database, a run's files) that is not what it should be.
    Data,
    /// The solver failed during the run.
    Solver,
    /// A file or folder could not be read or written.
    Output,
    /// A run stopped because its cancel event was set.
    Cancelled,
}

impl Kind {
    /// The class name in `burstcoast.errors`.
    fn class(self) -> &'static str {
        match self {
            Kind::Invalid => "InvalidInput",
            Kind::Case => "CaseError",
            Kind::Data => "DataError",
            Kind::Solver => "SolverError",
            Kind::Output => "OutputError",
            Kind::Cancelled => "Cancelled",
        }
    }

    /// The exception of this kind with `message`.
    pub fn raise(self, message: String) -> PyErr {
        Python::attach(|py| {
            let class = py
                .import("burstcoast.errors")
                .and_then(|m| m.getattr(self.class()))
                .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
            match class {
                Ok(class) => PyErr::from_type(class, message),
                Err(_) => pyo3::exceptions::PyRuntimeError::new_err(message),
            }
        })
    }
}

/// A report, gait or database error as its exception.
pub fn report_error(e: reports::ReportError) -> PyErr {
    use reports::ReportError as E;
    let kind = match &e {
        E::Refused(_) => Kind::Invalid,
        E::Data(_) | E::Database(_) => Kind::Data,
        E::Render(_) | E::Io { .. } => Kind::Output,
    };
    kind.raise(e.to_string())
}

/// A run error as its exception.
pub fn run_error(e: runs::RunError) -> PyErr {
    use runs::RunError as E;
    let kind = match &e {
        E::Case(_) => Kind::Case,
        E::Refused(_) | E::Invalid { .. } => Kind::Invalid,
        E::Data(_) => Kind::Data,
        E::Flow(_) | E::Swimmer(_) | E::Failed { .. } => Kind::Solver,
        E::Render(_) | E::Io { .. } => Kind::Output,
    };
    kind.raise(e.to_string())
}
