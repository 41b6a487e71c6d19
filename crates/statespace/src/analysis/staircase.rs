//! Orthogonal controllability / observability staircase forms and what is
//! built on them: controllability, observability, stabilisability and
//! detectability tests, `ctrbf` / `obsvf`, and the minimal realisation.
//!
//! # What it solves
//! For a pair (A, B) it finds an orthogonal Z with
//! ```text
//! Zᵀ A Z = [ A_c  A_12 ]    Zᵀ B = [ B_c ]
//!          [  0   A_uc ]           [  0  ]
//! ```
//! where (A_c, B_c) is controllable and in upper block-Hessenberg
//! (staircase) form: `B_c = [B₁; 0]` with B₁ of full row rank ρ₁, and each
//! sub-diagonal block `A_{i+1,i}` of full row rank ρ_{i+1}.
//!
//! # Method
//! SLICOT AB01ND: at step i the block below the staircase (B, then
//! A_{i,i−1}) is compressed by an orthogonal transformation of the remaining
//! states; its rank ρ_i is decided by an SVD with an absolute tolerance.
//! The orthogonal factor is applied as ρ_i Householder reflectors built from
//! the leading left singular vectors, so each step costs O(n²ρ_i) and the
//! whole form O(n³). The process stops when ρ_i = 0 (the remaining states are
//! uncontrollable) or when every state is reached.
//!
//! # Numerical aspects
//! Backward stable: the computed form is exact for (A + E, B + F) with
//! ‖[E F]‖ of the order of the tolerance. The default tolerance is
//! `n·ε·‖[A B]‖_F`; the rank of [B AB A²B …] is never formed.
//! Stabilisability / detectability look at the eigenvalues of the
//! uncontrollable (unobservable) block: an eigenvalue counts as stable when
//! `Re λ < −tol` (continuous) or `|λ| < 1 − tol` (discrete), so a mode on the
//! stability boundary is never called stable.
//!
//! # Errors
//! `NotSquare`, `DimensionMismatch`, `NonFinite` for bad input,
//! `InvalidArgument` for a negative or non-finite tolerance.
//!
//! # References
//! - P. Van Dooren, "The generalized eigenstructure problem in linear system
//!   theory", IEEE TAC 26(1), 1981.
//! - A. Varga, "Computation of irreducible generalized state-space
//!   realizations", Kybernetika 26(2), 1990 (SLICOT AB01ND / TB01PD).
//! - C. C. Paige, "Properties of numerical algorithms related to computing
//!   controllability", IEEE TAC 26(1), 1981.

use super::householder::Reflectors;
use crate::linalg::{eigenvalues, ensure_finite, ensure_square, thin_svd};
use crate::{Error, Result, SignalNames, StateSpace, TimeDomain};
use nalgebra::DMatrix;

/// A staircase form `x̄ = T x` of a model (see [`ctrbf`] and [`obsvf`]).
#[derive(Debug, Clone)]
pub struct Staircase {
    /// The transformed model (Ā, B̄, C̄, D) = (T A Tᵀ, T B, C Tᵀ, D).
    pub sys: StateSpace,
    /// The orthogonal transformation T (x̄ = T x, T⁻¹ = Tᵀ).
    pub t: DMatrix<f64>,
    /// Dimension of the controllable (for `ctrbf`) or observable (for
    /// `obsvf`) part: the leading `dim` states of x̄.
    pub dim: usize,
    /// Sizes ρ₁, ρ₂, … of the staircase blocks (they sum to `dim`).
    pub blocks: Vec<usize>,
    /// The absolute tolerance used for the rank decisions.
    pub tol: f64,
}

/// A minimal realisation with what was removed (see [`minreal_info`]).
#[derive(Debug, Clone)]
pub struct MinimalRealization {
    /// The minimal model.
    pub sys: StateSpace,
    /// Number of uncontrollable states removed.
    pub removed_uncontrollable: usize,
    /// Number of (controllable but) unobservable states removed.
    pub removed_unobservable: usize,
    /// The n_min×n matrix P with orthonormal rows such that the minimal
    /// state is x_min = P x (restricted to the controllable, observable part).
    pub projection: DMatrix<f64>,
}

/// Raw staircase of a pair (A, B).
pub(crate) struct PairStaircase {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub z: Option<DMatrix<f64>>,
    pub blocks: Vec<usize>,
    pub ncont: usize,
    pub tol: f64,
}

fn check_pair(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<usize> {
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
    Ok(n)
}

fn check_output_pair(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<usize> {
    let n = ensure_square("A", a)?;
    if c.ncols() != n {
        return Err(Error::DimensionMismatch {
            what: "C (columns must equal the order of A)",
            expected: (c.nrows(), n),
            got: c.shape(),
        });
    }
    ensure_finite("A", a)?;
    ensure_finite("C", c)?;
    Ok(n)
}

/// Resolves a user tolerance (absolute, on singular values) or the default
/// `n·ε·‖[A B]‖_F` (at least the smallest positive normal number).
pub(crate) fn pair_tolerance(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: Option<f64>) -> Result<f64> {
    match tol {
        Some(t) if !(t.is_finite() && t >= 0.0) => Err(Error::InvalidArgument {
            what: "tol",
            detail: format!("tolerance must be finite and >= 0, got {t}"),
        }),
        Some(t) => Ok(t),
        None => {
            let n = a.nrows().max(1) as f64;
            let nrm = (a.norm_squared() + b.norm_squared()).sqrt();
            Ok((n * f64::EPSILON * nrm).max(f64::MIN_POSITIVE))
        }
    }
}

/// Controllability staircase of (A, B) (inputs already validated).
pub(crate) fn pair_staircase(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tol: f64,
    want_z: bool,
) -> Result<PairStaircase> {
    let n = a.nrows();
    let m = b.ncols();
    let mut a = a.clone();
    let mut b = b.clone();
    let mut z = if want_z {
        Some(DMatrix::identity(n, n))
    } else {
        None
    };
    let mut blocks = Vec::new();
    let mut k = 0usize;
    let mut kprev = 0usize;
    while k < n {
        let r = n - k;
        let blk = if k == 0 {
            b.view((0, 0), (n, m)).into_owned()
        } else {
            a.view((k, kprev), (r, k - kprev)).into_owned()
        };
        if blk.ncols() == 0 {
            break;
        }
        let d = thin_svd(&blk)?;
        let rho = d.s.iter().filter(|&&s| s > tol).count();
        let (c0, c1) = if k == 0 { (0, m) } else { (kprev, k) };
        if rho == 0 {
            // Everything below the staircase is below the tolerance.
            if k == 0 {
                b.fill(0.0);
            } else {
                a.view_mut((k, c0), (r, c1 - c0)).fill(0.0);
            }
            break;
        }
        let u1 = d.u.columns(0, rho).into_owned();
        let q = Reflectors::from_basis(&u1, k);
        q.apply_left_t(&mut a, 0..n);
        q.apply_right(&mut a);
        q.apply_left_t(&mut b, 0..m);
        if let Some(z) = z.as_mut() {
            q.apply_right(z);
        }
        // The rows below the new block are below the tolerance: make the
        // form exact.
        if k + rho < n {
            if k == 0 {
                b.view_mut((rho, 0), (n - rho, m)).fill(0.0);
            } else {
                a.view_mut((k + rho, c0), (n - k - rho, c1 - c0)).fill(0.0);
            }
        }
        blocks.push(rho);
        kprev = k;
        k += rho;
    }
    Ok(PairStaircase {
        a,
        b,
        z,
        blocks,
        ncont: k,
        tol,
    })
}

/// Whether (A, B) is controllable, by the orthogonal staircase (SLICOT
/// AB01ND) with the absolute tolerance `tol` on the rank decisions
/// (default `n·ε·‖[A B]‖_F`).
///
/// ```
/// use nalgebra::dmatrix;
/// let a = dmatrix![0.0, 1.0; 0.0, 0.0];
/// assert!(statespace::is_controllable(&a, &dmatrix![0.0; 1.0], None).unwrap());
/// assert!(!statespace::is_controllable(&a, &dmatrix![1.0; 0.0], None).unwrap());
/// ```
pub fn is_controllable(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: Option<f64>) -> Result<bool> {
    let n = check_pair(a, b)?;
    let tol = pair_tolerance(a, b, tol)?;
    Ok(pair_staircase(a, b, tol, false)?.ncont == n)
}

/// Whether (A, C) is observable (the staircase of the dual pair (Aᵀ, Cᵀ)).
pub fn is_observable(a: &DMatrix<f64>, c: &DMatrix<f64>, tol: Option<f64>) -> Result<bool> {
    let n = check_output_pair(a, c)?;
    let ct = c.transpose();
    let at = a.transpose();
    let tol = pair_tolerance(&at, &ct, tol)?;
    Ok(pair_staircase(&at, &ct, tol, false)?.ncont == n)
}

/// Whether the eigenvalue `z` lies strictly inside the stability region of
/// `domain` with margin `margin`.
pub(crate) fn strictly_stable(z: num_complex::Complex64, domain: TimeDomain, margin: f64) -> bool {
    match domain {
        TimeDomain::Continuous => z.re < -margin,
        TimeDomain::Discrete { .. } => z.norm() < 1.0 - margin,
    }
}

fn uncontrollable_part_stable(st: &PairStaircase, domain: TimeDomain) -> Result<bool> {
    let n = st.a.nrows();
    let nu = n - st.ncont;
    if nu == 0 {
        return Ok(true);
    }
    let auc = st.a.view((st.ncont, st.ncont), (nu, nu)).into_owned();
    let ev = eigenvalues(&auc)?;
    Ok(ev.iter().all(|&z| strictly_stable(z, domain, st.tol)))
}

/// Whether (A, B) is stabilisable in `domain`: every uncontrollable mode
/// (eigenvalue of the uncontrollable block of the staircase) satisfies
/// `Re λ < −tol` (continuous) or `|λ| < 1 − tol` (discrete). `tol` is the
/// rank tolerance of the staircase (default `n·ε·‖[A B]‖_F`).
///
/// ```
/// use nalgebra::dmatrix;
/// use statespace::TimeDomain;
/// let a = dmatrix![-1.0, 0.0; 0.0, 2.0];
/// assert!(statespace::is_stabilizable(&a, &dmatrix![0.0; 1.0], TimeDomain::Continuous, None).unwrap());
/// assert!(!statespace::is_stabilizable(&a, &dmatrix![1.0; 0.0], TimeDomain::Continuous, None).unwrap());
/// ```
pub fn is_stabilizable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    domain: TimeDomain,
    tol: Option<f64>,
) -> Result<bool> {
    check_pair(a, b)?;
    let tol = pair_tolerance(a, b, tol)?;
    let st = pair_staircase(a, b, tol, false)?;
    uncontrollable_part_stable(&st, domain)
}

/// Whether (A, C) is detectable in `domain` (stabilisability of (Aᵀ, Cᵀ)).
pub fn is_detectable(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    domain: TimeDomain,
    tol: Option<f64>,
) -> Result<bool> {
    check_output_pair(a, c)?;
    let ct = c.transpose();
    let at = a.transpose();
    let tol = pair_tolerance(&at, &ct, tol)?;
    let st = pair_staircase(&at, &ct, tol, false)?;
    uncontrollable_part_stable(&st, domain)
}

fn keep_io_names(sys: &StateSpace) -> SignalNames {
    SignalNames {
        inputs: sys.names().inputs.clone(),
        outputs: sys.names().outputs.clone(),
        states: Vec::new(),
    }
}

/// Controllability staircase form of `sys`: x̄ = T x with T orthogonal,
/// ```text
/// Ā = [A_c  *  ]   B̄ = [B_c]   C̄ = [C_c  C_uc]
///     [ 0  A_uc]       [ 0 ]
/// ```
/// with the controllable part first (SLICOT's order; MATLAB's `ctrbf` puts
/// it last). `dim` is the controllable dimension. `tol` as in
/// [`is_controllable`].
pub fn ctrbf(sys: &StateSpace, tol: Option<f64>) -> Result<Staircase> {
    let tol = pair_tolerance(sys.a(), sys.b(), tol)?;
    let st = pair_staircase(sys.a(), sys.b(), tol, true)?;
    let z =
        st.z.unwrap_or_else(|| DMatrix::identity(sys.nstates(), sys.nstates()));
    let c = sys.c() * &z;
    let out = StateSpace::with_domain(st.a, st.b, c, sys.d().clone(), sys.domain())?
        .with_names(keep_io_names(sys))?;
    Ok(Staircase {
        sys: out,
        t: z.transpose(),
        dim: st.ncont,
        blocks: st.blocks,
        tol,
    })
}

/// Observability staircase form of `sys` (the dual of [`ctrbf`]):
/// ```text
/// Ā = [A_o   0  ]   B̄ = [B_o ]   C̄ = [C_o  0]
///     [ *  A_uo ]       [B_uo]
/// ```
/// with the observable part first; `dim` is the observable dimension.
pub fn obsvf(sys: &StateSpace, tol: Option<f64>) -> Result<Staircase> {
    let at = sys.a().transpose();
    let ct = sys.c().transpose();
    let tol = pair_tolerance(&at, &ct, tol)?;
    let st = pair_staircase(&at, &ct, tol, true)?;
    let z =
        st.z.unwrap_or_else(|| DMatrix::identity(sys.nstates(), sys.nstates()));
    let b = z.transpose() * sys.b();
    let out = StateSpace::with_domain(
        st.a.transpose(),
        b,
        st.b.transpose(),
        sys.d().clone(),
        sys.domain(),
    )?
    .with_names(keep_io_names(sys))?;
    Ok(Staircase {
        sys: out,
        t: z.transpose(),
        dim: st.ncont,
        blocks: st.blocks,
        tol,
    })
}

fn leading(sys: &StateSpace, k: usize) -> Result<StateSpace> {
    StateSpace::with_domain(
        sys.a().view((0, 0), (k, k)).into_owned(),
        sys.b().rows(0, k).into_owned(),
        sys.c().columns(0, k).into_owned(),
        sys.d().clone(),
        sys.domain(),
    )?
    .with_names(keep_io_names(sys))
}

/// Minimal realisation with diagnostics: removes the uncontrollable part
/// (controllability staircase), then the unobservable part of what is left
/// (observability staircase). Both steps are orthogonal; the transfer
/// function is unchanged up to the tolerance. `tol` is the absolute rank
/// tolerance of both staircases. The default is MATLAB's `minreal` choice,
/// `√ε·‖[A B]‖_F` (resp. `√ε·‖[Aᵀ Cᵀ]‖_F` of the controllable part): models
/// built by interconnection carry cancellations that are exact only up to
/// rounding amplified by the conditioning of the construction, which the
/// strict `n·ε` tolerance of [`is_controllable`] would keep as states.
pub fn minreal_info(sys: &StateSpace, tol: Option<f64>) -> Result<MinimalRealization> {
    let n = sys.nstates();
    let loose = |a: &DMatrix<f64>, b: &DMatrix<f64>| -> Result<f64> {
        match tol {
            Some(_) => pair_tolerance(a, b, tol),
            None => Ok(
                (f64::EPSILON.sqrt() * (a.norm_squared() + b.norm_squared()).sqrt())
                    .max(f64::MIN_POSITIVE),
            ),
        }
    };
    let cf = ctrbf(sys, Some(loose(sys.a(), sys.b())?))?;
    let sc = leading(&cf.sys, cf.dim)?;
    let of = obsvf(&sc, Some(loose(sc.a(), &sc.c().transpose())?))?;
    let so = leading(&of.sys, of.dim)?;
    // x_min = T_o[..no, :] · T_c[..nc, :] · x
    let projection = of.t.rows(0, of.dim) * cf.t.rows(0, cf.dim);
    Ok(MinimalRealization {
        removed_uncontrollable: n - cf.dim,
        removed_unobservable: cf.dim - of.dim,
        sys: so,
        projection,
    })
}

/// Minimal realisation (MATLAB `minreal`): the controllable and observable
/// part of `sys`, found by orthogonal staircases; see [`minreal_info`] for
/// the number of removed states.
///
/// ```
/// use nalgebra::dmatrix;
/// // Two copies of 1/(s+1) driven by the same input, summed: order 2 -> 1.
/// let g = statespace::StateSpace::new(
///     dmatrix![-1.0, 0.0; 0.0, -1.0], dmatrix![1.0; 1.0],
///     dmatrix![1.0, 1.0], dmatrix![0.0]).unwrap();
/// assert_eq!(statespace::minreal(&g, None).unwrap().nstates(), 1);
/// ```
pub fn minreal(sys: &StateSpace, tol: Option<f64>) -> Result<StateSpace> {
    Ok(minreal_info(sys, tol)?.sys)
}
