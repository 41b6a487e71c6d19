//! The bridge between the public nalgebra types and faer's decompositions.
//!
//! Both libraries store dense matrices column-major, so a `DMatrix<f64>` is
//! viewed as a faer `MatRef` without copying. Every heavy decomposition of the
//! workspace (SVD, eigenvalues, QR, LU, symmetric EVD) goes through this module,
//! so that there is one place where faer's API is used and one place to tune.
//! nalgebra's own SVD/eigen are not used for ill-conditioned work.

use crate::{Error, Result};
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, MatRef, Side};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// A zero-copy faer view of a nalgebra matrix.
pub fn view(a: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols())
}

/// Copies a faer matrix into a nalgebra matrix.
pub fn to_nalgebra(m: MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Copies a nalgebra matrix into an owned faer matrix.
pub fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// Checks that every entry is finite.
pub fn ensure_finite(what: &'static str, a: &DMatrix<f64>) -> Result<()> {
    if a.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

/// Checks that a matrix is square and returns its order.
pub fn ensure_square(what: &'static str, a: &DMatrix<f64>) -> Result<usize> {
    if a.nrows() == a.ncols() {
        Ok(a.nrows())
    } else {
        Err(Error::NotSquare {
            what,
            rows: a.nrows(),
            cols: a.ncols(),
        })
    }
}

/// Full singular value decomposition `A = U·diag(s)·Vᵀ` (U is m×m, V is n×n),
/// singular values in non-increasing order.
pub struct Svd {
    /// Left singular vectors, m×m.
    pub u: DMatrix<f64>,
    /// Singular values, min(m, n) of them, non-increasing.
    pub s: DVector<f64>,
    /// Right singular vectors, n×n (not transposed).
    pub v: DMatrix<f64>,
}

/// Full SVD of `a` on faer.
pub fn svd(a: &DMatrix<f64>) -> Result<Svd> {
    ensure_finite("matrix to decompose (SVD)", a)?;
    let d = view(a).svd().map_err(|_| Error::NoConvergence {
        what: "SVD",
        iterations: 0,
    })?;
    let s = d.S().column_vector();
    Ok(Svd {
        u: to_nalgebra(d.U()),
        s: DVector::from_fn(s.nrows(), |i, _| s[i]),
        v: to_nalgebra(d.V()),
    })
}

/// Thin SVD of `a` (U is m×k, V is n×k with k = min(m, n)).
pub fn thin_svd(a: &DMatrix<f64>) -> Result<Svd> {
    ensure_finite("matrix to decompose (SVD)", a)?;
    let d = view(a).thin_svd().map_err(|_| Error::NoConvergence {
        what: "SVD",
        iterations: 0,
    })?;
    let s = d.S().column_vector();
    Ok(Svd {
        u: to_nalgebra(d.U()),
        s: DVector::from_fn(s.nrows(), |i, _| s[i]),
        v: to_nalgebra(d.V()),
    })
}

/// Singular values of `a`, non-increasing.
pub fn singular_values(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    ensure_finite("matrix (singular values)", a)?;
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(Vec::new());
    }
    view(a).singular_values().map_err(|_| Error::NoConvergence {
        what: "singular values",
        iterations: 0,
    })
}

/// Parallelism for a dense decomposition of order `n`: sequential below
/// 1000. Measured on 2 cores: the eigenvalues of a 400×400 Hamiltonian took
/// 81 ms sequentially and 162 ms with faer's rayon default, because the
/// thread hand-offs of the blocked QR sweeps cost more than they save at
/// these sizes; control problems rarely exceed a few hundred states.
pub fn parallelism(n: usize) -> faer::Par {
    if n < 1000 {
        faer::Par::Seq
    } else {
        faer::get_global_parallelism()
    }
}

/// Eigenvalues of a square real matrix (Hessenberg + Francis QR in faer).
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    ensure_square("matrix (eigenvalues)", a)?;
    ensure_finite("matrix (eigenvalues)", a)?;
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let n = a.nrows();
    let par = parallelism(n);
    let mut re = faer::diag::Diag::<f64>::zeros(n);
    let mut im = faer::diag::Diag::<f64>::zeros(n);
    let scratch = faer::linalg::evd::evd_scratch::<f64>(
        n,
        faer::linalg::evd::ComputeEigenvectors::No,
        faer::linalg::evd::ComputeEigenvectors::No,
        par,
        Default::default(),
    );
    let mut mem = faer::dyn_stack::MemBuffer::new(scratch);
    faer::linalg::evd::evd_real(
        view(a),
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        par,
        faer::dyn_stack::MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| Error::NoConvergence {
        what: "eigenvalues",
        iterations: 0,
    })?;
    let (re, im) = (re.column_vector(), im.column_vector());
    Ok((0..n).map(|i| Complex64::new(re[i], im[i])).collect())
}

/// Eigen-decomposition of a symmetric matrix (the lower triangle is read):
/// eigenvalues non-decreasing and orthonormal eigenvectors as columns.
pub fn sym_eigen(a: &DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>)> {
    let n = ensure_square("symmetric matrix (eigen)", a)?;
    ensure_finite("symmetric matrix (eigen)", a)?;
    if n == 0 {
        return Ok((DVector::zeros(0), DMatrix::zeros(0, 0)));
    }
    let e = view(a)
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::NoConvergence {
            what: "symmetric eigendecomposition",
            iterations: 0,
        })?;
    let s = e.S().column_vector();
    Ok((DVector::from_fn(n, |i, _| s[i]), to_nalgebra(e.U())))
}

/// Solves `A X = B` by LU with partial pivoting; errors when A is singular to
/// working precision (reciprocal pivot ratio below n·ε).
pub fn solve(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = ensure_square("coefficient matrix", a)?;
    if b.nrows() != n {
        return Err(Error::DimensionMismatch {
            what: "right-hand side of A X = B",
            expected: (n, b.ncols()),
            got: (b.nrows(), b.ncols()),
        });
    }
    if n == 0 {
        return Ok(b.clone());
    }
    let lu = view(a).partial_piv_lu();
    let rc = lu_rcond(lu.U());
    if !(rc > n as f64 * f64::EPSILON) {
        return Err(Error::Singular {
            what: "coefficient matrix",
            rcond: rc,
        });
    }
    let mut x = to_faer(b);
    lu.solve_in_place(x.as_mut());
    Ok(to_nalgebra(x.as_ref()))
}

/// Inverse by LU with partial pivoting, with the same singularity check as
/// [`solve`].
pub fn inverse(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = ensure_square("matrix to invert", a)?;
    if n == 0 {
        return Ok(a.clone());
    }
    let lu = view(a).partial_piv_lu();
    let rc = lu_rcond(lu.U());
    if !(rc > n as f64 * f64::EPSILON) {
        return Err(Error::Singular {
            what: "matrix to invert",
            rcond: rc,
        });
    }
    Ok(to_nalgebra(lu.inverse().as_ref()))
}

/// Cheap reciprocal-condition indicator from the U factor of an LU
/// factorisation: min|u_ii| / max|u_ii| (0 when singular or non-finite).
pub fn lu_rcond(u: MatRef<'_, f64>) -> f64 {
    let n = u.nrows().min(u.ncols());
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for i in 0..n {
        let d = u[(i, i)].abs();
        lo = lo.min(d);
        hi = hi.max(d);
    }
    if hi == 0.0 || !hi.is_finite() || !lo.is_finite() {
        0.0
    } else {
        lo / hi
    }
}

/// Householder QR `A = Q R`: returns (Q m×m, R m×n).
pub fn qr(a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let d = view(a).qr();
    let r = d.R();
    // faer returns R with min(m, n) rows; pad to the full m×n factor.
    let mut full = DMatrix::zeros(a.nrows(), a.ncols());
    for j in 0..a.ncols() {
        for i in 0..r.nrows().min(j + 1) {
            full[(i, j)] = r[(i, j)];
        }
    }
    (to_nalgebra(d.compute_Q().as_ref()), full)
}

/// Thin Householder QR `A = Q R` for m ≥ n: (Q m×n, R n×n). For m < n the
/// full factors are returned.
pub fn thin_qr(a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let d = view(a).qr();
    (
        to_nalgebra(d.compute_thin_Q().as_ref()),
        to_nalgebra(d.thin_R()),
    )
}

/// Numerical rank: number of singular values above `tol`, or above
/// max(m, n)·ε·σ₁ when `tol` is `None`.
pub fn rank(a: &DMatrix<f64>, tol: Option<f64>) -> Result<usize> {
    let s = singular_values(a)?;
    let t = rank_tolerance(a, &s, tol);
    Ok(s.iter().filter(|&&x| x > t).count())
}

fn rank_tolerance(a: &DMatrix<f64>, s: &[f64], tol: Option<f64>) -> f64 {
    tol.unwrap_or_else(|| {
        a.nrows().max(a.ncols()) as f64 * f64::EPSILON * s.first().copied().unwrap_or(0.0)
    })
}

/// Orthonormal basis of the null space of `a` (columns), from the SVD, with
/// the same tolerance convention as [`rank`].
pub fn null_space(a: &DMatrix<f64>, tol: Option<f64>) -> Result<DMatrix<f64>> {
    let n = a.ncols();
    if a.nrows() == 0 {
        return Ok(DMatrix::identity(n, n));
    }
    let d = svd(a)?;
    let s: Vec<f64> = d.s.iter().copied().collect();
    let t = rank_tolerance(a, &s, tol);
    let r = s.iter().filter(|&&x| x > t).count();
    Ok(d.v.columns(r, n - r).into_owned())
}

/// Orthonormal basis of the range (column space) of `a`.
pub fn orth(a: &DMatrix<f64>, tol: Option<f64>) -> Result<DMatrix<f64>> {
    if a.ncols() == 0 || a.nrows() == 0 {
        return Ok(DMatrix::zeros(a.nrows(), 0));
    }
    let d = svd(a)?;
    let s: Vec<f64> = d.s.iter().copied().collect();
    let t = rank_tolerance(a, &s, tol);
    let r = s.iter().filter(|&&x| x > t).count();
    Ok(d.u.columns(0, r).into_owned())
}

/// Moore–Penrose pseudo-inverse by SVD with the [`rank`] tolerance.
pub fn pinv(a: &DMatrix<f64>, tol: Option<f64>) -> Result<DMatrix<f64>> {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return Ok(DMatrix::zeros(n, m));
    }
    let d = thin_svd(a)?;
    let s: Vec<f64> = d.s.iter().copied().collect();
    let t = rank_tolerance(a, &s, tol);
    let mut out = DMatrix::zeros(n, m);
    for (k, &sk) in s.iter().enumerate() {
        if sk > t {
            out += (d.v.column(k) / sk) * d.u.column(k).transpose();
        }
    }
    Ok(out)
}

/// Least-squares solution of `A X ≈ B` (minimum norm when rank deficient),
/// through the SVD so that it does not square the condition number.
pub fn lstsq(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    if b.nrows() != a.nrows() {
        return Err(Error::DimensionMismatch {
            what: "right-hand side of least squares",
            expected: (a.nrows(), b.ncols()),
            got: b.shape(),
        });
    }
    ensure_finite("least-squares right-hand side", b)?;
    Ok(pinv(a, None)? * b)
}

/// Symmetric part `(A + Aᵀ)/2`.
pub fn symmetrize(a: &DMatrix<f64>) -> DMatrix<f64> {
    (a + a.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svd_reconstructs() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let d = svd(&a).unwrap();
        let mut s = DMatrix::zeros(3, 2);
        s[(0, 0)] = d.s[0];
        s[(1, 1)] = d.s[1];
        let r = &d.u * s * d.v.transpose();
        assert!((r - &a).norm() < 1e-12);
        assert!(d.s[0] >= d.s[1]);
    }

    #[test]
    fn solve_and_singular() {
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 3.0]);
        let b = DMatrix::from_row_slice(2, 1, &[3.0, 5.0]);
        let x = solve(&a, &b).unwrap();
        assert!((&a * &x - &b).norm() < 1e-14);
        let s = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(matches!(solve(&s, &b), Err(Error::Singular { .. })));
    }

    #[test]
    fn eigenvalues_of_rotation() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
        let mut ev = eigenvalues(&a).unwrap();
        ev.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
        assert!((ev[0].im + 2.0).abs() < 1e-14 && ev[0].re.abs() < 1e-14);
    }

    #[test]
    fn null_space_and_pinv() {
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
        let n = null_space(&a, None).unwrap();
        assert_eq!(n.ncols(), 1);
        assert!((&a * &n).norm() < 1e-14);
        let p = pinv(&a, None).unwrap();
        assert!((&a * &p * &a - &a).norm() < 1e-13);
        assert_eq!(rank(&a, None).unwrap(), 2);
    }

    #[test]
    fn qr_reconstructs() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 7.0]);
        let (q, r) = thin_qr(&a);
        assert!((&q * &r - &a).norm() < 1e-13);
        assert!((q.transpose() * &q - DMatrix::identity(2, 2)).norm() < 1e-14);
        let (q, r) = qr(&a);
        assert_eq!(q.shape(), (3, 3));
        assert!((&q * &r - &a).norm() < 1e-13);
    }
}
