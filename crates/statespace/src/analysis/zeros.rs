//! Transmission (invariant) zeros of a state-space model.
//!
//! # What it solves
//! The finite zeros of the Rosenbrock system pencil
//! ```text
//! S(λ) = [ A − λI  B ]
//!        [   C     D ]
//! ```
//! i.e. the λ at which S(λ) loses rank below its normal rank: the invariant
//! zeros. For a minimal model they are the transmission zeros; for a
//! non-minimal one they also contain the decoupling zeros that are not
//! cancelled in the pencil (as MATLAB's `tzero` and SLICOT AB08ND). Square
//! and non-square (p ≠ m) models, D = 0 or not.
//!
//! # Method
//! Emami-Naeini & Van Dooren (1982), §3–4, as in SLICOT AB08ND:
//! 1. Reduction to D of full row rank. Row-compress D by an orthogonal
//!    output transformation, `Uᵀ[C D] = [C̃ D̃; C₂ 0]`; column-compress C₂ by
//!    an orthogonal state transformation, `C₂ V = [C₂₂ 0]` with C₂₂ of full
//!    column rank τ. The τ states x₂ are then determined by the output
//!    equation and can be eliminated without changing the finite zeros:
//!    the new model is `(A₁₁, B₁, [A₂₁; C̃₁], [B₂; D̃])` of order n − τ.
//!    Repeat until D has full row rank (zero rows of the pencil are dropped:
//!    they change the normal rank, not the zeros).
//! 2. The same on the dual (pertransposed) model, which leaves D square and
//!    invertible.
//! 3. Column-compress `[C D]` by an orthogonal W so that `[C D] W = [0 D̂]`;
//!    then `S(λ) W = [A_f − λB_f  *; 0  D̂]` and the zeros are the generalised
//!    eigenvalues of the regular pencil (A_f, B_f), computed by faer's QZ.
//!    Eigenvalues with |β| negligible against |α| (infinite ones, which only
//!    appear through borderline rank decisions) are discarded.
//!
//! # Numerical aspects
//! Orthogonal transformations only; backward stable for the system pencil.
//! Rank decisions by SVD with the absolute tolerance
//! `max(n+p, n+m)·ε·‖[A B; C D]‖_F` (or a user value, [`tzeros_tol`]).
//! O(n³) operations (each reduction step is applied as Householder
//! reflectors). No balancing is done; badly scaled models should be
//! balanced first.
//!
//! # Errors
//! `InvalidArgument` for a negative tolerance; `NoConvergence` if the SVD or
//! QZ iteration fails.
//!
//! # References
//! - A. Emami-Naeini, P. Van Dooren, "Computation of zeros of linear
//!   multivariable systems", Automatica 18(4), 415–430, 1982.
//! - SLICOT AB08ND / AB08NX.

use super::householder::Reflectors;
use crate::linalg::{thin_svd, view};
use crate::{Error, Result, StateSpace};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::gevd::{gevd_real, gevd_scratch, ComputeEigenvectors};
use faer::Par;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// A model (A, B, C, D) during the reduction.
struct Quad {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl Quad {
    fn dual(self) -> Quad {
        Quad {
            a: self.a.transpose(),
            b: self.c.transpose(),
            c: self.b.transpose(),
            d: self.d.transpose(),
        }
    }
}

/// Number of singular values of `m` above `tol`, with the thin SVD.
fn svd_rank(m: &DMatrix<f64>, tol: f64) -> Result<(usize, crate::linalg::Svd)> {
    let d = thin_svd(m)?;
    let r = d.s.iter().filter(|&&s| s > tol).count();
    Ok((r, d))
}

/// Step 1 of the method: reduce to a model with the same finite zeros and
/// D of full row rank.
fn reduce(mut q: Quad, tol: f64) -> Result<Quad> {
    loop {
        let n = q.a.nrows();
        let m = q.b.ncols();
        let p = q.c.nrows();
        if p == 0 {
            return Ok(q);
        }
        // Row compression of D: Uᵀ D = [D̃; 0].
        let sigma = if m == 0 {
            0
        } else {
            let (sigma, d) = svd_rank(&q.d, tol)?;
            if sigma > 0 {
                let u1 = d.u.columns(0, sigma).into_owned();
                let refl = Reflectors::from_basis(&u1, 0);
                refl.apply_left_t(&mut q.c, 0..n);
                refl.apply_left_t(&mut q.d, 0..m);
            }
            sigma
        };
        if sigma == p {
            return Ok(q);
        }
        let c2 = q.c.rows(sigma, p - sigma).into_owned();
        let tau = if n == 0 { 0 } else { svd_rank(&c2, tol)?.0 };
        if tau == 0 {
            // The rows [C₂ 0] of the pencil are negligible: drop them.
            q.c = q.c.rows(0, sigma).into_owned();
            q.d = q.d.rows(0, sigma).into_owned();
            continue;
        }
        // Column compression of C₂: C₂ V = [C₂₂ 0], V's first τ columns
        // spanning the row space of C₂.
        let (_, d) = svd_rank(&c2, tol)?;
        let v1 = d.v.columns(0, tau).into_owned();
        let refl = Reflectors::from_basis(&v1, 0);
        refl.apply_left_t(&mut q.a, 0..n);
        refl.apply_right(&mut q.a);
        refl.apply_left_t(&mut q.b, 0..m);
        let mut ct = q.c.rows(0, sigma).into_owned();
        refl.apply_right(&mut ct);
        // Eliminate x₂ (the first τ states).
        let n1 = n - tau;
        let a11 = q.a.view((tau, tau), (n1, n1)).into_owned();
        let b1 = q.b.rows(tau, n1).into_owned();
        let mut c_new = DMatrix::zeros(tau + sigma, n1);
        c_new
            .rows_mut(0, tau)
            .copy_from(&q.a.view((0, tau), (tau, n1)));
        c_new.rows_mut(tau, sigma).copy_from(&ct.columns(tau, n1));
        let mut d_new = DMatrix::zeros(tau + sigma, m);
        d_new.rows_mut(0, tau).copy_from(&q.b.rows(0, tau));
        d_new.rows_mut(tau, sigma).copy_from(&q.d.rows(0, sigma));
        q = Quad {
            a: a11,
            b: b1,
            c: c_new,
            d: d_new,
        };
    }
}

/// The regular pencil (A_f, B_f) whose finite generalised eigenvalues are
/// the invariant zeros (the output of steps 1–3).
pub(crate) fn zero_pencil(sys: &StateSpace, tol: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let q = Quad {
        a: sys.a().clone(),
        b: sys.b().clone(),
        c: sys.c().clone(),
        d: sys.d().clone(),
    };
    let q = reduce(q, tol)?;
    let q = reduce(q.dual(), tol)?.dual();
    let nf = q.a.nrows();
    let r = q.d.nrows();
    if q.d.ncols() != r {
        return Err(Error::IllPosed {
            what: "zero pencil reduction",
            detail: format!(
                "reduced feedthrough is {}x{} instead of square (rank decisions at tolerance {tol:e} are inconsistent)",
                r,
                q.d.ncols()
            ),
        });
    }
    if nf == 0 || r == 0 {
        return Ok((q.a, DMatrix::identity(nf, nf)));
    }
    // [C D] W = [0 D̂]: W = [W₂ W₁] with W₁ spanning the row space of [C D].
    let mut cd = DMatrix::zeros(r, nf + r);
    cd.columns_mut(0, nf).copy_from(&q.c);
    cd.columns_mut(nf, r).copy_from(&q.d);
    let d = thin_svd(&cd)?;
    let refl = Reflectors::from_basis(&d.v.columns(0, r).into_owned(), 0);
    let mut ab = DMatrix::zeros(nf, nf + r);
    ab.columns_mut(0, nf).copy_from(&q.a);
    ab.columns_mut(nf, r).copy_from(&q.b);
    let mut e = DMatrix::zeros(nf, nf + r);
    e.columns_mut(0, nf).fill_with_identity();
    refl.apply_right(&mut ab);
    refl.apply_right(&mut e);
    Ok((
        ab.columns(r, nf).into_owned(),
        e.columns(r, nf).into_owned(),
    ))
}

/// Generalised eigenvalues (α_i, β_i) of the real pencil (A, B) by faer's QZ
/// (no eigenvectors).
pub(crate) fn generalized_eigenvalues(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<Vec<(Complex64, f64)>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut fa = view(a).to_owned();
    let mut fb = view(b).to_owned();
    let mut re = Diag::<f64>::zeros(n);
    let mut im = Diag::<f64>::zeros(n);
    let mut beta = Diag::<f64>::zeros(n);
    let par = Par::Seq;
    let mut buf = MemBuffer::new(gevd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    gevd_real(
        fa.as_mut(),
        fb.as_mut(),
        re.as_mut(),
        im.as_mut(),
        beta.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| Error::NoConvergence {
        what: "QZ iteration (generalised eigenvalues)",
        iterations: 0,
    })?;
    let (re, im, beta) = (re.column_vector(), im.column_vector(), beta.column_vector());
    // For a complex pair faer's raw output is reliable for the first member
    // only (the second α is not scaled to the shared β); like faer's own
    // `generalized_eigen`, take the conjugate of the first.
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if im[i] != 0.0 && i + 1 < n {
            let z = Complex64::new(re[i], im[i]);
            out.push((z, beta[i]));
            out.push((z.conj(), beta[i]));
            i += 2;
        } else {
            out.push((Complex64::new(re[i], im[i]), beta[i]));
            i += 1;
        }
    }
    Ok(out)
}

/// Transmission zeros of `sys` with an explicit absolute rank tolerance
/// (`None`: `max(n+p, n+m)·ε·‖[A B; C D]‖_F`). See [`tzeros`].
pub fn tzeros_tol(sys: &StateSpace, tol: Option<f64>) -> Result<Vec<Complex64>> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let tol = match tol {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            return Err(Error::InvalidArgument {
                what: "tol",
                detail: format!("tolerance must be finite and >= 0, got {t}"),
            })
        }
        Some(t) => t,
        None => {
            let nrm = (sys.a().norm_squared()
                + sys.b().norm_squared()
                + sys.c().norm_squared()
                + sys.d().norm_squared())
            .sqrt();
            ((n + p).max(n + m).max(1) as f64 * f64::EPSILON * nrm).max(f64::MIN_POSITIVE)
        }
    };
    if n == 0 {
        return Ok(Vec::new());
    }
    let (af, bf) = zero_pencil(sys, tol)?;
    let nf = af.nrows();
    if nf == 0 {
        return Ok(Vec::new());
    }
    let ev = generalized_eigenvalues(&af, &bf)?;
    let na = af.norm().max(f64::MIN_POSITIVE);
    let nb = bf.norm().max(f64::MIN_POSITIVE);
    let eps_n = 10.0 * nf as f64 * f64::EPSILON;
    Ok(ev
        .into_iter()
        .filter(|(alpha, beta)| {
            // Finite when |β|/‖B_f‖ is not negligible against |α|/‖A_f‖.
            beta.abs() / nb > eps_n * alpha.norm() / na && beta.abs() > 0.0
        })
        .map(|(alpha, beta)| alpha / beta)
        .collect())
}

/// Transmission (invariant) zeros of `sys`: the finite λ where the system
/// pencil `[A − λI, B; C, D]` loses rank (MATLAB `tzero`), by the
/// Emami-Naeini – Van Dooren reduction and QZ (see the module docs). In no
/// particular order, complex zeros in conjugate pairs.
///
/// ```
/// use nalgebra::dmatrix;
/// // G(s) = (s + 2) / ((s + 1)(s + 3)) in controllable canonical form.
/// let g = statespace::StateSpace::new(dmatrix![0.0, 1.0; -3.0, -4.0],
///     dmatrix![0.0; 1.0], dmatrix![2.0, 1.0], dmatrix![0.0]).unwrap();
/// let z = statespace::tzeros(&g).unwrap();
/// assert_eq!(z.len(), 1);
/// assert!((z[0].re + 2.0).abs() < 1e-12 && z[0].im.abs() < 1e-12);
/// ```
pub fn tzeros(sys: &StateSpace) -> Result<Vec<Complex64>> {
    tzeros_tol(sys, None)
}
