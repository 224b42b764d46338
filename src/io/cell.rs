//! One cell of a `history.csv` row (and of the time series' `/history` datasets): the value
//! and how it is written.

/// One cell of a `history.csv` row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A real number, written `{:e}`.
    Real(f64),
    /// A count.
    Count(u64),
    /// Seconds, written with three decimals.
    Seconds(f64),
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Real(v) => write!(f, "{v:e}"),
            Cell::Count(n) => write!(f, "{n}"),
            Cell::Seconds(s) => write!(f, "{s:.3}"),
        }
    }
}
