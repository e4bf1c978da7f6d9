//! The one error type of the crate.
//!
//! Every fallible public function returns [`Result`]; every message names the argument,
//! what was expected and what came (`"{arg}: expected {expected}, got {got}"`). The checks
//! themselves live in [`crate::validate`]. The Python bindings map each variant onto one
//! class of `motioncore.errors` (each also a `ValueError`, `TypeError`, `MemoryError` or
//! `RuntimeError`), so that a Rust panic never has to stand in for a bad-input report.

/// Crate-wide result type.
pub type Result<T> = std::result::Result<T, Error>;

/// What went wrong, always naming the argument (or the model part) at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// An array or slice had the wrong length or shape.
    #[error("{arg}: expected {expected}, got {got}")]
    Shape {
        /// The argument (or model part) at fault.
        arg: String,
        /// The length or shape that was expected.
        expected: String,
        /// The length or shape that came.
        got: String,
    },
    /// A value was NaN or infinite.
    #[error("{arg}: expected finite values, got {got}")]
    NonFinite {
        /// The argument (or model part) at fault.
        arg: String,
        /// The offending value(s), or where they are.
        got: String,
    },
    /// A value was out of its admissible range or otherwise invalid.
    #[error("{arg}: {msg}")]
    Invalid {
        /// The argument (or model part) at fault.
        arg: String,
        /// What was expected and what came.
        msg: String,
    },
    /// The computation reached a singular configuration or matrix.
    #[error("singular: {0}")]
    Singular(String),
    /// A feature of an input (URDF tag, joint type, method name) that is not supported.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A value of the wrong type (a complex array, a string where a number belongs).
    #[error("{arg}: expected {expected}, got {got}")]
    Type {
        /// The argument (or model part) at fault.
        arg: String,
        /// The type that was expected.
        expected: String,
        /// The type that came.
        got: String,
    },
    /// A request too large to be met: a count or an output size beyond the address space
    /// or beyond what could be allocated. Reported before any work is done.
    #[error("{arg}: expected a size that fits in memory, got {got}")]
    TooLarge {
        /// The argument (or model part) at fault.
        arg: String,
        /// The size that was asked for.
        got: String,
    },
    /// A broken internal invariant (a caught panic): a bug of motioncore, not of the input.
    #[error("internal error, please report: {0}")]
    Internal(String),
    /// `error` at row `row` of a batch: the row context of every batched entry (the
    /// message: see [`Error::at_row`] and [`Error::at_batch_row`]).
    #[error("{}", row_text(*row, error, *named))]
    AtRow {
        /// The row of the batch (0-based).
        row: usize,
        /// What went wrong in that row.
        error: Box<Error>,
        /// How the message names the row.
        named: RowNamed,
    },
}

/// How the message of an [`Error::AtRow`] names its row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowNamed {
    /// `row k` (the rows of an argument: `"U: row 3: ..."`).
    Row,
    /// `row k of the batch` (the rigid-body batches, whose rows are configurations).
    OfTheBatch,
    /// `matrix k` (a batch of matrices, e.g. of null spaces).
    Matrix,
}

/// The message of `e` at row `row`: the row follows what came for an error that names
/// it (`"x: expected finite values, got nan in row 3"`), leads the message of an
/// [`Error::Invalid`] (`"U: row 3: delta must satisfy ..."`), and is appended in
/// parentheses to any other (`"singular: ... (row 3)"`).
///
/// With [`RowNamed::OfTheBatch`] the row is `row 3 of the batch` and leads the message of
/// an [`Error::Invalid`] or [`Error::Singular`] (`"singular: row 3 of the batch: ..."`).
fn row_text(row: usize, e: &Error, named: RowNamed) -> String {
    let (word, of) = match named {
        RowNamed::Row => ("row", ""),
        RowNamed::OfTheBatch => ("row", " of the batch"),
        RowNamed::Matrix => ("matrix", ""),
    };
    match e {
        Error::Invalid { arg, msg } => format!("{arg}: {word} {row}{of}: {msg}"),
        Error::Singular(msg) if named == RowNamed::OfTheBatch => {
            format!("singular: {word} {row}{of}: {msg}")
        }
        Error::Shape { .. }
        | Error::NonFinite { .. }
        | Error::Type { .. }
        | Error::TooLarge { .. } => {
            format!("{e} in {word} {row}{of}")
        }
        _ => format!("{e} ({word} {row}{of})"),
    }
}

impl Error {
    /// This error at row `row` of a batch (an error that already names its row keeps it).
    /// The message names the row where the error's own message names what came:
    /// `"x: expected finite values, got nan in row 3"`, `"U: row 3: {msg}"` for an
    /// [`Error::Invalid`], `"singular: {msg} (row 3)"` otherwise.
    pub fn at_row(self, row: usize) -> Self {
        self.at(row, RowNamed::Row)
    }

    /// [`Error::at_row`] with the row named `row k of the batch`, leading the message of
    /// an [`Error::Invalid`] or [`Error::Singular`]: `"q: row 3 of the batch: {msg}"`,
    /// `"singular: row 3 of the batch: {msg}"` (the rigid-body batches).
    pub fn at_batch_row(self, row: usize) -> Self {
        self.at(row, RowNamed::OfTheBatch)
    }

    /// [`Error::at_row`] with the row named `matrix k` (a batch of matrices).
    pub fn at_matrix(self, k: usize) -> Self {
        self.at(k, RowNamed::Matrix)
    }

    fn at(self, row: usize, named: RowNamed) -> Self {
        match self {
            e @ Error::AtRow { .. } => e,
            e => Error::AtRow {
                row,
                error: Box::new(e),
                named,
            },
        }
    }

    /// The row of the batch the error is at, if it names one.
    pub fn row(&self) -> Option<usize> {
        match self {
            Error::AtRow { row, .. } => Some(*row),
            _ => None,
        }
    }

    /// The error without its row context.
    pub fn root(&self) -> &Error {
        match self {
            Error::AtRow { error, .. } => error.root(),
            e => e,
        }
    }

    /// The argument the error names, if it names one.
    pub fn arg(&self) -> Option<&str> {
        match self {
            Error::Shape { arg, .. }
            | Error::NonFinite { arg, .. }
            | Error::Invalid { arg, .. }
            | Error::Type { arg, .. }
            | Error::TooLarge { arg, .. } => Some(arg),
            Error::AtRow { error, .. } => error.arg(),
            _ => None,
        }
    }

    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(arg: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Invalid {
            arg: arg.into(),
            msg: msg.into(),
        }
    }

    /// Shorthand for [`Error::Shape`].
    pub fn shape(
        arg: impl Into<String>,
        expected: impl Into<String>,
        got: impl Into<String>,
    ) -> Self {
        Error::Shape {
            arg: arg.into(),
            expected: expected.into(),
            got: got.into(),
        }
    }
}

/// Check that `v` has length `n`.
pub fn check_len(arg: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::shape(
            arg,
            format!("length {n}"),
            format!("length {}", v.len()),
        ));
    }
    Ok(())
}

/// Check that every value of `v` is finite; the error names the first bad index.
pub fn check_finite(arg: &str, v: &[f64]) -> Result<()> {
    // fast path first; the slow one names the index
    if all_finite(v) {
        return Ok(());
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::NonFinite {
            arg: arg.to_string(),
            got: format!("{x} at flat index {i}"),
        });
    }
    Ok(())
}

/// Whether every value is finite: branch-free within chunks of 256 (so it vectorizes),
/// with an early exit between chunks.
#[inline]
pub fn all_finite(v: &[f64]) -> bool {
    v.chunks(256)
        .all(|c| !c.iter().fold(false, |bad, x| bad | !x.is_finite()))
}

/// Check that a scalar parameter is finite and strictly positive.
pub fn check_positive(arg: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(
            arg,
            format!("expected a finite value > 0, got {v}"),
        ));
    }
    Ok(())
}

/// Check that a scalar parameter is finite.
pub fn check_finite_scalar(arg: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::NonFinite {
            arg: arg.to_string(),
            got: format!("{v}"),
        });
    }
    Ok(())
}
