//! Balanced realisation and Hankel singular values.
//!
//! # What it solves
//! For a stable model, the Hankel singular values σ₁ ≥ σ₂ ≥ … ≥ 0 (the
//! square roots of the eigenvalues of W_c W_o) and a state transformation
//! x̄ = T x after which both Gramians equal diag(σ).
//!
//! # Method
//! Square-root method (Laub, Heath, Paige & Ward 1987; Tombs & Postlethwaite
//! 1987): Gramians from [`crate::lyapunov::gram`] (Bartels–Stewart), square
//! roots W_c = L_c L_cᵀ, W_o = L_o L_oᵀ from the symmetric eigendecomposition
//! (robust to the semidefinite Gramians of non-minimal models), the SVD
//! L_oᵀ L_c = U Σ Vᵀ, and T = Σ^{−1/2} Uᵀ L_oᵀ, T⁻¹ = L_c V Σ^{−1/2}.
//!
//! # Numerical aspects
//! The Gramians are formed explicitly, so Hankel singular values below about
//! √ε·σ₁ carry only a few correct digits. States whose σ_i ≤ n·ε·σ₁ are
//! numerically unreachable or unobservable; [`balreal`] removes them (the
//! count is reported) instead of dividing by a rounding-level σ_i.
//!
//! # Errors
//! `Unstable` when A is not asymptotically stable (the Gramians do not
//! exist); errors of the Lyapunov solver.
//!
//! # References
//! - A. J. Laub, M. T. Heath, C. C. Paige, R. C. Ward, "Computation of system
//!   balancing transformations and other applications of simultaneous
//!   diagonalization algorithms", IEEE TAC 32(2), 115–122, 1987.
//! - B. C. Moore, "Principal component analysis in linear systems", IEEE TAC
//!   26(1), 17–32, 1981.

use crate::linalg::{sym_eigen, symmetrize, thin_svd};
use crate::lyapunov::{gram, GramKind};
use crate::{Result, SignalNames, StateSpace};
use nalgebra::DMatrix;

/// A balanced realisation (see [`balreal`]).
#[derive(Debug, Clone)]
pub struct Balanced {
    /// The balanced model (Ā, B̄, C̄, D) = (T A T⁻¹, T B, C T⁻¹, D), of order
    /// n − `removed`.
    pub sys: StateSpace,
    /// Hankel singular values of the original model, non-increasing (all n
    /// of them, including the removed negligible ones).
    pub hsv: Vec<f64>,
    /// The (n − removed)×n transformation T (x̄ = T x).
    pub t: DMatrix<f64>,
    /// The n×(n − removed) right inverse T⁻¹ (T T⁻¹ = I).
    pub tinv: DMatrix<f64>,
    /// Number of states with σ_i ≤ n·ε·σ₁ that were removed.
    pub removed: usize,
}

/// Square root L with W = L Lᵀ of a symmetric positive semidefinite matrix
/// (negative rounding-level eigenvalues are set to zero).
fn psd_sqrt(w: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (ev, v) = sym_eigen(&symmetrize(w))?;
    let mut l = v;
    for (j, &e) in ev.iter().enumerate() {
        let s = e.max(0.0).sqrt();
        l.column_mut(j).scale_mut(s);
    }
    Ok(l)
}

struct SquareRoot {
    lc: DMatrix<f64>,
    lo: DMatrix<f64>,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
    s: Vec<f64>,
}

fn square_root(sys: &StateSpace) -> Result<SquareRoot> {
    let lc = psd_sqrt(&gram(sys, GramKind::Controllability)?)?;
    let lo = psd_sqrt(&gram(sys, GramKind::Observability)?)?;
    let d = thin_svd(&(lo.transpose() * &lc))?;
    Ok(SquareRoot {
        lc,
        lo,
        u: d.u,
        v: d.v,
        s: d.s.iter().copied().collect(),
    })
}

/// Hankel singular values of a stable model, non-increasing (MATLAB
/// `hsvd`). A model without states has none.
///
/// ```
/// use nalgebra::dmatrix;
/// // 1/(s + 1): W_c = W_o = 1/2.
/// let g = statespace::StateSpace::new(dmatrix![-1.0], dmatrix![1.0],
///     dmatrix![1.0], dmatrix![0.0]).unwrap();
/// assert!((statespace::hsvd(&g).unwrap()[0] - 0.5).abs() < 1e-14);
/// ```
pub fn hsvd(sys: &StateSpace) -> Result<Vec<f64>> {
    if sys.nstates() == 0 {
        return Ok(Vec::new());
    }
    Ok(square_root(sys)?.s)
}

/// Balanced realisation of a stable model (MATLAB `balreal`) by the
/// square-root method; both Gramians of the result equal diag(σ) of the
/// kept states.
pub fn balreal(sys: &StateSpace) -> Result<Balanced> {
    let n = sys.nstates();
    if n == 0 {
        return Ok(Balanced {
            sys: sys.clone(),
            hsv: Vec::new(),
            t: DMatrix::zeros(0, 0),
            tinv: DMatrix::zeros(0, 0),
            removed: 0,
        });
    }
    let sr = square_root(sys)?;
    let s1 = sr.s.first().copied().unwrap_or(0.0);
    let k =
        sr.s.iter()
            .filter(|&&x| x > n as f64 * f64::EPSILON * s1 && x > 0.0)
            .count();
    let mut t = sr.u.columns(0, k).transpose() * sr.lo.transpose();
    let mut tinv = &sr.lc * sr.v.columns(0, k);
    for i in 0..k {
        let f = 1.0 / sr.s[i].sqrt();
        t.row_mut(i).scale_mut(f);
        tinv.column_mut(i).scale_mut(f);
    }
    let names = SignalNames {
        inputs: sys.names().inputs.clone(),
        outputs: sys.names().outputs.clone(),
        states: Vec::new(),
    };
    let out = StateSpace::with_domain(
        &t * sys.a() * &tinv,
        &t * sys.b(),
        sys.c() * &tinv,
        sys.d().clone(),
        sys.domain(),
    )?
    .with_names(names)?;
    Ok(Balanced {
        sys: out,
        hsv: sr.s,
        t,
        tinv,
        removed: n - k,
    })
}
