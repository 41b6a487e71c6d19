//! The state-space model type and its time domain.
//!
//! `StateSpace` holds (A, B, C, D) of
//! `ẋ = Ax + Bu, y = Cx + Du` (continuous) or
//! `x(k+1) = Ax(k) + Bu(k), y(k) = Cx(k) + Du(k)` (discrete, sampling time Ts),
//! and remembers which. The domain is a checked runtime field rather than a
//! type parameter: models are built from files and command lines, where the
//! domain is data, and every operation that combines two models checks that
//! the domains (and sampling times) agree, returning
//! [`Error::DomainMismatch`] otherwise.

use crate::linalg::ensure_finite;
use crate::{Error, Result};
use nalgebra::DMatrix;
use std::fmt;

/// Continuous time, or discrete time with a sampling period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeDomain {
    /// Continuous time (Laplace variable s).
    Continuous,
    /// Discrete time with sampling period `ts` seconds (variable z).
    Discrete {
        /// Sampling period in seconds, finite and positive.
        ts: f64,
    },
}

impl TimeDomain {
    /// The sampling time, `None` for continuous time.
    pub fn ts(&self) -> Option<f64> {
        match self {
            TimeDomain::Continuous => None,
            TimeDomain::Discrete { ts } => Some(*ts),
        }
    }

    /// Whether this is a discrete domain.
    pub fn is_discrete(&self) -> bool {
        matches!(self, TimeDomain::Discrete { .. })
    }

    /// Checks that `other` is the same domain (sampling times equal to a
    /// relative 1e-9), returning the common domain.
    pub fn common(&self, other: &TimeDomain) -> Result<TimeDomain> {
        match (self, other) {
            (TimeDomain::Continuous, TimeDomain::Continuous) => Ok(*self),
            (TimeDomain::Discrete { ts: a }, TimeDomain::Discrete { ts: b })
                if (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) =>
            {
                Ok(*self)
            }
            _ => Err(Error::DomainMismatch {
                left: *self,
                right: *other,
            }),
        }
    }
}

impl fmt::Display for TimeDomain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeDomain::Continuous => write!(f, "continuous"),
            TimeDomain::Discrete { ts } => write!(f, "discrete (Ts = {ts} s)"),
        }
    }
}

/// Optional names of the inputs, outputs and states of a model, for plots,
/// reports and files. Empty vectors mean "unnamed".
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SignalNames {
    /// One name per input, or empty.
    pub inputs: Vec<String>,
    /// One name per output, or empty.
    pub outputs: Vec<String>,
    /// One name per state, or empty.
    pub states: Vec<String>,
}

/// A linear time-invariant model in state-space form, continuous or discrete.
///
/// Built only through checked constructors: A square, B with A's rows, C with
/// A's columns, D of size outputs × inputs, all entries finite, and a
/// sampling time that is finite and positive.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    domain: TimeDomain,
    names: SignalNames,
}

impl StateSpace {
    /// A continuous-time model `ẋ = Ax + Bu, y = Cx + Du`.
    ///
    /// ```
    /// use nalgebra::dmatrix;
    /// let g = statespace::StateSpace::new(
    ///     dmatrix![-1.0], dmatrix![1.0], dmatrix![2.0], dmatrix![0.0]).unwrap();
    /// assert_eq!(g.nstates(), 1);
    /// assert!(g.ts().is_none());
    /// ```
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self> {
        Self::with_domain(a, b, c, d, TimeDomain::Continuous)
    }

    /// A discrete-time model with sampling time `ts` seconds.
    pub fn new_discrete(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        ts: f64,
    ) -> Result<Self> {
        Self::with_domain(a, b, c, d, TimeDomain::Discrete { ts })
    }

    /// A model in the given time domain (the checked constructor behind
    /// [`StateSpace::new`] and [`StateSpace::new_discrete`]).
    pub fn with_domain(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        domain: TimeDomain,
    ) -> Result<Self> {
        if let TimeDomain::Discrete { ts } = domain {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(Error::InvalidSamplingTime(ts));
            }
        }
        let n = a.nrows();
        if a.ncols() != n {
            return Err(Error::NotSquare {
                what: "A",
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
        if b.nrows() != n {
            return Err(Error::DimensionMismatch {
                what: "B (rows must equal the order of A)",
                expected: (n, b.ncols()),
                got: b.shape(),
            });
        }
        if c.ncols() != n {
            return Err(Error::DimensionMismatch {
                what: "C (columns must equal the order of A)",
                expected: (c.nrows(), n),
                got: c.shape(),
            });
        }
        if d.shape() != (c.nrows(), b.ncols()) {
            return Err(Error::DimensionMismatch {
                what: "D (outputs x inputs)",
                expected: (c.nrows(), b.ncols()),
                got: d.shape(),
            });
        }
        ensure_finite("A", &a)?;
        ensure_finite("B", &b)?;
        ensure_finite("C", &c)?;
        ensure_finite("D", &d)?;
        Ok(Self {
            a,
            b,
            c,
            d,
            domain,
            names: SignalNames::default(),
        })
    }

    /// A static gain `y = D u` (no states) in the given domain.
    pub fn gain(d: DMatrix<f64>, domain: TimeDomain) -> Result<Self> {
        let (p, m) = d.shape();
        Self::with_domain(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(p, 0),
            d,
            domain,
        )
    }

    /// Attaches signal names; each non-empty list must have one name per
    /// signal.
    pub fn with_names(mut self, names: SignalNames) -> Result<Self> {
        let check = |what: &'static str, v: &Vec<String>, k: usize| {
            if v.is_empty() || v.len() == k {
                Ok(())
            } else {
                Err(Error::DimensionMismatch {
                    what,
                    expected: (k, 1),
                    got: (v.len(), 1),
                })
            }
        };
        check("input names", &names.inputs, self.ninputs())?;
        check("output names", &names.outputs, self.noutputs())?;
        check("state names", &names.states, self.nstates())?;
        self.names = names;
        Ok(self)
    }

    /// State matrix A (n×n).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix B (n×m).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix C (p×n).
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix D (p×m).
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// The time domain.
    pub fn domain(&self) -> TimeDomain {
        self.domain
    }
    /// The sampling time in seconds, `None` for continuous time.
    pub fn ts(&self) -> Option<f64> {
        self.domain.ts()
    }
    /// Whether the model is discrete-time.
    pub fn is_discrete(&self) -> bool {
        self.domain.is_discrete()
    }
    /// Signal names (possibly empty).
    pub fn names(&self) -> &SignalNames {
        &self.names
    }
    /// Number of states n.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// (A, B, C, D) by value.
    pub fn into_parts(self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.a, self.b, self.c, self.d)
    }
    /// Errors unless the model is continuous.
    pub fn require_continuous(&self, operation: &'static str) -> Result<()> {
        if self.is_discrete() {
            Err(Error::WrongDomain {
                operation,
                expected: "continuous",
            })
        } else {
            Ok(())
        }
    }
    /// Errors unless the model is discrete; returns Ts.
    pub fn require_discrete(&self, operation: &'static str) -> Result<f64> {
        self.ts().ok_or(Error::WrongDomain {
            operation,
            expected: "discrete",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn constructor_checks() {
        let e = StateSpace::new(
            dmatrix![1.0, 2.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
        );
        assert!(matches!(e, Err(Error::NotSquare { .. })));
        let e = StateSpace::new(
            dmatrix![1.0],
            dmatrix![1.0; 2.0],
            dmatrix![1.0],
            dmatrix![0.0],
        );
        assert!(matches!(e, Err(Error::DimensionMismatch { .. })));
        let e = StateSpace::new(
            dmatrix![f64::NAN],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
        );
        assert!(matches!(e, Err(Error::NonFinite { what: "A" })));
        let e = StateSpace::new_discrete(
            dmatrix![0.5],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            -1.0,
        );
        assert!(matches!(e, Err(Error::InvalidSamplingTime(_))));
    }

    #[test]
    fn domains() {
        let c = TimeDomain::Continuous;
        let d = TimeDomain::Discrete { ts: 0.1 };
        assert!(c.common(&d).is_err());
        assert!(d.common(&TimeDomain::Discrete { ts: 0.2 }).is_err());
        assert_eq!(d.common(&d).unwrap(), d);
    }
}
