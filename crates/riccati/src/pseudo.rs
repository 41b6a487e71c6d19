//! Pseudo-stabilising solutions of the CARE (seed 001 §4.2, eqs. 24–38).
//!
//! # What it solves
//!
//! When a weight has poles on the imaginary axis (an internal model such as
//! the eccentricity filter of seed 001), the Riccati equation
//! AᵀX + XA − (XB + S)R⁻¹(BᵀX + Sᵀ) + Q = 0 has no stabilising solution:
//! the modes A_w of the weight cannot be moved. If they are unobservable
//! from the cost — with Ã = A − BR⁻¹Sᵀ, Q̃ = Q − SR⁻¹Sᵀ there is a full
//! column rank V with ÃV = VA_w and Q̃V = 0 (eq. 32; for the H∞ equation
//! (26), Ã = A − B₂D₁₂⁺C₁ and Q̃ = C₁ᵀD₁₂^⊥D₁₂^⊥ᵀC₁, i.e. A_w a zero mode of
//! G₁₂) — then the *pseudo-stabilising* solution X satisfies XV = 0 and
//! A_x = Ã − GX has the eigenvalues of A_w plus stable ones only.
//!
//! # Method
//!
//! V is an orthonormal basis of the invariant subspace of Ã for the
//! eigenvalues of A_w (ordered Schur form, `statespace::schur` +
//! `ordschur_by`, matching each eigenvalue of A_w within a tolerance), so
//! ÃV = V·M with M = VᵀÃV similar to A_w. H is the orthonormal complement
//! and T = (H, V) is orthogonal (eq. 33: T⁻¹ÃT = [[A₁, 0], [A₁p, M]]), the
//! reduced equation (38) in (A₁ = HᵀÃH, HᵀB, Q₁ = HᵀQ̃H, R) is solved for
//! its stabilising X₁ by [`crate::care`], and X = T⁻ᵀdiag(X₁, 0)T⁻¹ = HX₁Hᵀ
//! (eq. 37). The checks XV = 0 (by construction), Q̃V = 0, the residual of
//! the full equation and the spectrum of A_x are verified and returned.
//!
//! # Errors
//!
//! [`Error::AssumptionViolated`] ("A3" when Q̃V ≠ 0: A_w is not unobservable
//! from the cost / not a zero mode; "A_w" when Ã lacks A_w's eigenvalues),
//! [`Error::NoStabilizingSolution`] when A_x has another unstable
//! eigenvalue, and the errors of [`crate::care`].
//!
//! # References
//!
//! Seed 001 §4.1–4.2 eqs. (24)–(38); its ref. (17) for the notion of a
//! pseudo-stabilising solution; K. Zhou, J. C. Doyle, K. Glover, *Robust
//! and Optimal Control* §13 for the Hamiltonian background.

use crate::are::{care, AreSolution};
use crate::{Error, Result};
use nalgebra::DMatrix;
use num_complex::Complex64;
use statespace::linalg::eigenvalues;

/// The pseudo-stabilising solution with its checks.
#[derive(Debug, Clone)]
pub struct PseudoSolution {
    /// The pseudo-stabilising solution X (XV = 0).
    pub x: DMatrix<f64>,
    /// The gain K = R⁻¹(BᵀX + Sᵀ).
    pub k: DMatrix<f64>,
    /// Orthonormal basis V of the A_w-invariant subspace (ÃV = V·M).
    pub v: DMatrix<f64>,
    /// Orthonormal complement H (T = (H, V)).
    pub h: DMatrix<f64>,
    /// M = VᵀÃV (similar to A_w).
    pub m: DMatrix<f64>,
    /// The stabilising solution X₁ of the reduced equation (38).
    pub x1: AreSolution,
    /// ‖XV‖_F / ‖X‖_F.
    pub xv: f64,
    /// ‖Q̃V‖_F / ‖Q̃‖_F.
    pub qv: f64,
    /// Relative residual of the full equation at X.
    pub residual: f64,
    /// Eigenvalues of A_x = A − BK.
    pub closed_loop_eigenvalues: Vec<Complex64>,
    /// Largest real part of the eigenvalues of A_x other than those of A_w.
    pub max_re_other: f64,
}

/// Pseudo-stabilising solution of the CARE
/// AᵀX + XA − (XB + S)R⁻¹(BᵀX + Sᵀ) + Q = 0 for the modes `aw` (k×k).
pub fn care_pseudo(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    aw: &DMatrix<f64>,
) -> Result<PseudoSolution> {
    let n = a.nrows();
    let m = b.ncols();
    if a.shape() != (n, n) || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(Error::DimensionMismatch {
            what: "A, B, Q, R of the pseudo-stabilising CARE",
            expected: (n, m),
            got: (b.nrows(), r.nrows()),
        });
    }
    let kw = aw.nrows();
    if aw.shape() != (kw, kw) || kw == 0 || kw >= n {
        return Err(Error::DimensionMismatch {
            what: "A_w (mode matrix, 0 < k < n)",
            expected: (kw, kw),
            got: aw.shape(),
        });
    }
    let zero = DMatrix::zeros(n, m);
    let s = s.unwrap_or(&zero);
    let rinv = statespace::linalg::inverse(r).map_err(|_| Error::SingularR { rcond: 0.0 })?;
    let at = a - b * &rinv * s.transpose();
    let qt = q - s * &rinv * s.transpose();
    // Invariant subspace of Ã for the eigenvalues of A_w.
    let evw = eigenvalues(aw)?;
    let sc = at.norm().max(1.0);
    let tol = 1e-6 * sc;
    let sch = statespace::schur(&at)?;
    let (ord, cnt) = statespace::ordschur_by(&sch, |l| {
        evw.iter()
            .any(|w| (w - l).norm() <= tol || (w.conj() - l).norm() <= tol)
    })?;
    if cnt != kw {
        return Err(Error::AssumptionViolated {
            which: "A_w",
            detail: format!(
                "Ã = A − BR⁻¹Sᵀ has {cnt} eigenvalues matching the {kw} of A_w (tolerance {tol:e})"
            ),
        });
    }
    let v = ord.z.columns(0, kw).into_owned();
    let h = ord.z.columns(kw, n - kw).into_owned();
    let mm = v.transpose() * &at * &v;
    let qv = (&qt * &v).norm() / qt.norm().max(f64::MIN_POSITIVE);
    if qv > 1e-8 {
        return Err(Error::AssumptionViolated {
            which: "A3",
            detail: format!(
                "the modes A_w are observable from the cost: ‖Q̃V‖/‖Q̃‖ = {qv:e} (A_w must be a zero mode of G12, eq. 24/32)"
            ),
        });
    }
    let a1 = h.transpose() * &at * &h;
    let b1 = h.transpose() * b;
    let mut q1 = h.transpose() * &qt * &h;
    q1 = (&q1 + q1.transpose()) * 0.5;
    let x1 = care(&a1, &b1, &q1, r, None)?;
    let mut x = &h * &x1.x * h.transpose();
    x = (&x + x.transpose()) * 0.5;
    let xv = (&x * &v).norm() / x.norm().max(f64::MIN_POSITIVE);
    let k = &rinv * (b.transpose() * &x + s.transpose());
    // Residual of the full equation.
    let atx = a.transpose() * &x;
    let quad = (&x * b + s) * &k;
    let res = &atx + atx.transpose() - &quad + q;
    let residual = res.norm() / (q.norm() + 2.0 * atx.norm() + quad.norm()).max(f64::MIN_POSITIVE);
    let acl = a - b * &k;
    let ev = eigenvalues(&acl)?;
    // Remove A_w's eigenvalues (one match each) and test the rest.
    let mut used = vec![false; ev.len()];
    for w in &evw {
        if let Some((i, _)) = ev
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .min_by(|x, y| (x.1 - w).norm().total_cmp(&(y.1 - w).norm()))
        {
            used[i] = true;
        }
    }
    let max_re_other = ev
        .iter()
        .enumerate()
        .filter(|(i, _)| !used[*i])
        .map(|(_, z)| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if !(max_re_other < 0.0) {
        return Err(Error::NoStabilizingSolution {
            measure: "max Re λ(A_x) apart from λ(A_w)",
            value: max_re_other,
            bound: "< 0",
        });
    }
    Ok(PseudoSolution {
        x,
        k,
        v,
        h,
        m: mm,
        x1,
        xv,
        qv,
        residual,
        closed_loop_eigenvalues: ev,
        max_re_other,
    })
}
