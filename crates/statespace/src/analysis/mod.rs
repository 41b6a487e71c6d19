//! Analysis of LTI models: poles and stability, transmission zeros,
//! controllability / observability / stabilisability / detectability,
//! staircase forms and minimal realisation, similarity transforms, DC gain.
//!
//! # What it solves
//! - [`poles`], [`is_stable`], [`stability_margin`]: the eigenvalues of A and
//!   the strict stability test of the model's domain (continuous: all
//!   Re λ < 0; discrete: all |λ| < 1).
//! - [`tzeros`]: the (invariant) zeros of the Rosenbrock system pencil.
//! - [`is_controllable`], [`is_observable`], [`is_stabilizable`],
//!   [`is_detectable`], [`ctrbf`], [`obsvf`], [`minreal`]: orthogonal
//!   staircase forms (see the `staircase` submodule docs).
//! - [`ss2ss`], [`dcgain`], [`ctrb`], [`obsv`].
//! - [`hsvd`], [`balreal`]: Hankel singular values and balanced
//!   realisation (square-root method on the Gramians of [`crate::gram`]).
//!
//! # Method
//! Eigenvalues by faer's Hessenberg/Francis QR; zeros by the Emami-Naeini –
//! Van Dooren reduction of the system pencil followed by QZ; staircases by
//! SVD rank decisions applied as Householder reflectors (SLICOT AB01ND).
//!
//! # Numerical aspects
//! Everything except [`ctrb`]/[`obsv`] (display only) and [`ss2ss`] (which
//! inverts the user's T) uses orthogonal transformations only. Rank decisions
//! use absolute tolerances scaled by n·ε and the data norm; each function
//! documents its default.
//!
//! # Errors
//! `NotSquare`, `DimensionMismatch`, `NonFinite` for malformed input;
//! `Singular` for [`dcgain`] with a pole at s = 0 (z = 1) and for [`ss2ss`]
//! with a singular T; `NoConvergence` if an eigenvalue iteration fails.
//!
//! # References
//! - A. Emami-Naeini, P. Van Dooren, "Computation of zeros of linear
//!   multivariable systems", Automatica 18(4), 415–430, 1982.
//! - P. Van Dooren, "The generalized eigenstructure problem in linear system
//!   theory", IEEE TAC 26(1), 111–129, 1981.
//! - SLICOT AB01ND (staircase), AB08ND (zeros), TB01PD (minimal realisation).

mod balance;
mod householder;
mod staircase;
mod zeros;

pub use balance::{balreal, hsvd, Balanced};
pub use staircase::{
    ctrbf, is_controllable, is_detectable, is_observable, is_stabilizable, minreal, minreal_info,
    obsvf, MinimalRealization, Staircase,
};

pub use zeros::{tzeros, tzeros_tol};

use crate::linalg::{eigenvalues, ensure_finite, ensure_square, singular_values, solve};
use crate::{Error, Result, StateSpace, TimeDomain};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// The poles of `sys`: the eigenvalues of A, in no particular order
/// (complex ones in conjugate pairs).
///
/// ```
/// use nalgebra::dmatrix;
/// let g = statespace::StateSpace::new(dmatrix![0.0, 1.0; -2.0, -3.0],
///     dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], dmatrix![0.0]).unwrap();
/// let mut p: Vec<f64> = statespace::poles(&g).unwrap().iter().map(|z| z.re).collect();
/// p.sort_by(f64::total_cmp);
/// assert!((p[0] + 2.0).abs() < 1e-12 && (p[1] + 1.0).abs() < 1e-12);
/// ```
pub fn poles(sys: &StateSpace) -> Result<Vec<Complex64>> {
    eigenvalues(sys.a())
}

/// The stability margin measure of the model's domain: the spectral
/// abscissa max Re λ (continuous; −∞ without states) or the spectral radius
/// max |λ| (discrete; 0 without states).
pub fn stability_margin(sys: &StateSpace) -> Result<f64> {
    let p = poles(sys)?;
    Ok(match sys.domain() {
        TimeDomain::Continuous => p.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
        TimeDomain::Discrete { .. } => p.iter().map(|z| z.norm()).fold(0.0, f64::max),
    })
}

/// Whether `sys` is asymptotically stable: all Re λ < 0 (continuous) or all
/// |λ| < 1 (discrete), strictly and without a margin. A model without states
/// is stable.
pub fn is_stable(sys: &StateSpace) -> Result<bool> {
    let m = stability_margin(sys)?;
    Ok(match sys.domain() {
        TimeDomain::Continuous => m < 0.0,
        TimeDomain::Discrete { .. } => m < 1.0,
    })
}

/// The controllability matrix `[B AB … A^{n−1}B]` (n × nm). For display and
/// teaching only: its rank is a poor numerical test, use
/// [`is_controllable`].
pub fn ctrb(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = ensure_square("A", a)?;
    if b.nrows() != n {
        return Err(Error::DimensionMismatch {
            what: "B (rows must equal the order of A)",
            expected: (n, b.ncols()),
            got: b.shape(),
        });
    }
    ensure_finite("A", a)?;
    ensure_finite("B", b)?;
    let m = b.ncols();
    let mut out = DMatrix::zeros(n, n * m);
    let mut blk = b.clone();
    for k in 0..n {
        out.columns_mut(k * m, m).copy_from(&blk);
        if k + 1 < n {
            blk = a * &blk;
        }
    }
    Ok(out)
}

/// The observability matrix `[C; CA; …; CA^{n−1}]` (np × n). For display
/// only: use [`is_observable`] to test observability.
pub fn obsv(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = ensure_square("A", a)?;
    if c.ncols() != n {
        return Err(Error::DimensionMismatch {
            what: "C (columns must equal the order of A)",
            expected: (c.nrows(), n),
            got: c.shape(),
        });
    }
    Ok(ctrb(&a.transpose(), &c.transpose())?.transpose())
}

/// Similarity transform with the new state x̄ = T x (MATLAB `ss2ss`):
/// (T A T⁻¹, T B, C T⁻¹, D). Errors with `Singular` when T is singular to
/// working precision.
pub fn ss2ss(sys: &StateSpace, t: &DMatrix<f64>) -> Result<StateSpace> {
    let n = sys.nstates();
    if t.shape() != (n, n) {
        return Err(Error::DimensionMismatch {
            what: "T (must be n x n)",
            expected: (n, n),
            got: t.shape(),
        });
    }
    ensure_finite("T", t)?;
    // T⁻¹ applied from the right: X T⁻¹ = (T⁻ᵀ Xᵀ)ᵀ.
    let tt = t.transpose();
    let at = solve(&tt, &(t * sys.a()).transpose()).map_err(singular_t)?;
    let ct = solve(&tt, &sys.c().transpose()).map_err(singular_t)?;
    let names = crate::SignalNames {
        inputs: sys.names().inputs.clone(),
        outputs: sys.names().outputs.clone(),
        states: Vec::new(),
    };
    StateSpace::with_domain(
        at.transpose(),
        t * sys.b(),
        ct.transpose(),
        sys.d().clone(),
        sys.domain(),
    )?
    .with_names(names)
}

fn singular_t(e: Error) -> Error {
    match e {
        Error::Singular { rcond, .. } => Error::Singular {
            what: "similarity transformation T",
            rcond,
        },
        other => other,
    }
}

/// Steady-state (DC) gain: `D − C A⁻¹ B` (continuous) or
/// `D + C (I − A)⁻¹ B` (discrete). Errors with `Singular` when there is a
/// pole at s = 0 (resp. z = 1): the reciprocal condition number σ_min/σ_max
/// of A (resp. I − A) is below 10·n·ε.
///
/// ```
/// use nalgebra::dmatrix;
/// let g = statespace::StateSpace::new(dmatrix![-2.0], dmatrix![1.0],
///     dmatrix![4.0], dmatrix![1.0]).unwrap();
/// assert!((statespace::dcgain(&g).unwrap()[(0, 0)] - 3.0).abs() < 1e-14);
/// ```
pub fn dcgain(sys: &StateSpace) -> Result<DMatrix<f64>> {
    let n = sys.nstates();
    if n == 0 {
        return Ok(sys.d().clone());
    }
    let (m, what, sign) = match sys.domain() {
        TimeDomain::Continuous => (sys.a().clone(), "A (pole at s = 0)", -1.0),
        TimeDomain::Discrete { .. } => (
            DMatrix::identity(n, n) - sys.a(),
            "I - A (pole at z = 1)",
            1.0,
        ),
    };
    let s = singular_values(&m)?;
    let smax = s.first().copied().unwrap_or(0.0);
    let smin = s.last().copied().unwrap_or(0.0);
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    if !(rcond > 10.0 * n as f64 * f64::EPSILON) {
        return Err(Error::Singular { what, rcond });
    }
    let x = solve(&m, sys.b()).map_err(|e| match e {
        Error::Singular { rcond, .. } => Error::Singular { what, rcond },
        other => other,
    })?;
    Ok(sys.d() + sys.c() * x * sign)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn stability_tests() {
        let g =
            StateSpace::new(dmatrix![0.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        assert!(!is_stable(&g).unwrap());
        let g = StateSpace::new_discrete(
            dmatrix![0.5, 1.0; 0.0, -0.9],
            dmatrix![1.0; 0.0],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
            0.1,
        )
        .unwrap();
        assert!(is_stable(&g).unwrap());
        assert!((stability_margin(&g).unwrap() - 0.9).abs() < 1e-14);
        let s = StateSpace::gain(dmatrix![2.0], TimeDomain::Continuous).unwrap();
        assert!(is_stable(&s).unwrap());
    }

    #[test]
    fn ctrb_obsv_shapes() {
        let a = dmatrix![0.0, 1.0; -2.0, -3.0];
        let c = ctrb(&a, &dmatrix![0.0; 1.0]).unwrap();
        assert_eq!(c, dmatrix![0.0, 1.0; 1.0, -3.0]);
        let o = obsv(&a, &dmatrix![1.0, 0.0]).unwrap();
        assert_eq!(o, dmatrix![1.0, 0.0; 0.0, 1.0]);
    }
}
