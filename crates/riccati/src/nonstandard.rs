//! The non-standard H∞ problem of seed 001 §4.1–4.2: a weight W_w with
//! poles on the imaginary axis (modes A_w) at the disturbance input.
//!
//! # What it provides
//!
//! [`nonstandard_x`] checks the replaced assumptions of seed 001 §4.1
//! (D₁₁ = 0 as in the seed):
//!
//! - A1: (A, B₂) stabilisable apart from the modes A_w;
//! - A2: D₁₂ of full column rank;
//! - A3: A_w is a zero mode of G₁₂: a full column rank V with
//!   (A − B₂D₁₂⁺C₁)V = VA_w and D₁₂^⊥ᵀC₁V = 0 (eq. 24/32; the seed's
//!   "D₁₂⁺C₁V = 0" is its OCR of the orthogonal complement);
//! - A4: C₂V = 0 (A_w unobservable in (A − B₂D₁₂⁺C₁, C₂), eq. 25),
//!
//! each reported with its number, and returns the pseudo-stabilising
//! solution X of the H∞ Riccati equation (26) at level γ
//! (X(A − B₂D₁₂⁺C₁) + (A − B₂D₁₂⁺C₁)ᵀX + X(γ⁻²B₁B₁ᵀ − B₂E₁₂⁻¹B₂ᵀ)X +
//! C₁ᵀD₁₂^⊥D₁₂^⊥ᵀC₁ = 0, E₁₂ = D₁₂ᵀD₁₂) via [`crate::care_pseudo`]:
//! XV = 0 and A_x = Ã + (γ⁻²B₁B₁ᵀ − B₂E₁₂⁻¹B₂ᵀ)X stable apart from λ(A_w).
//!
//! Not provided (yet): the complete controller of the non-standard
//! procedure (K = U·K̃ with the transformed plant G̃); see the crate report.
//!
//! # References
//!
//! Seed 001 §4.1 (assumptions A1–A4, theorem eqs. 24–25), §4.2 eqs. 26–38.

use crate::are::Kind;
use crate::check::unstabilizable_mode;
use crate::pseudo::{care_pseudo, PseudoSolution};
use crate::{Error, Result};
use nalgebra::DMatrix;
use statespace::linalg::{eigenvalues, singular_values};
use statespace::StateSpace;

/// Assumption checks and the pseudo-stabilising X∞ of eq. (26).
#[derive(Debug, Clone)]
pub struct NonstandardX {
    /// The pseudo-stabilising solution (X, V, checks).
    pub pseudo: PseudoSolution,
    /// ‖D₁₂^⊥ᵀC₁V‖ / ‖C₁‖ (A3, must be ≈ 0).
    pub a3_residual: f64,
    /// ‖C₂V‖ / ‖C₂‖ (A4, must be ≈ 0).
    pub a4_residual: f64,
    /// Smallest singular value of D₁₂ (A2).
    pub d12_sigma_min: f64,
}

/// Checks A1–A4 of seed 001 for the plant (last `ncon` inputs u, last
/// `nmeas` outputs y, D₁₁ = 0) and the jω-axis modes `aw`, and returns the
/// pseudo-stabilising X∞ at level `gamma`.
pub fn nonstandard_x(
    plant: &StateSpace,
    ncon: usize,
    nmeas: usize,
    aw: &DMatrix<f64>,
    gamma: f64,
) -> Result<NonstandardX> {
    plant.require_continuous("nonstandard_x")?;
    let n = plant.nstates();
    let (m, p) = (plant.ninputs(), plant.noutputs());
    if ncon == 0 || nmeas == 0 || ncon >= m || nmeas >= p {
        return Err(Error::InvalidArgument {
            what: "ncon/nmeas",
            detail: format!("0 < ncon < {m}, 0 < nmeas < {p} required"),
        });
    }
    let (m1, p1) = (m - ncon, p - nmeas);
    let a = plant.a();
    let b1 = plant.b().columns(0, m1).into_owned();
    let b2 = plant.b().columns(m1, ncon).into_owned();
    let c1 = plant.c().rows(0, p1).into_owned();
    let c2 = plant.c().rows(p1, nmeas).into_owned();
    let d12 = plant.d().view((0, m1), (p1, ncon)).into_owned();
    let d11 = plant.d().view((0, 0), (p1, m1)).into_owned();
    if d11.norm() > 0.0 {
        return Err(Error::AssumptionViolated {
            which: "D11 = 0",
            detail: format!(
                "seed 001's procedure assumes D11 = 0; ‖D11‖ = {:e}",
                d11.norm()
            ),
        });
    }
    // A2
    let sv = singular_values(&d12)?;
    let smin = if sv.len() == ncon { sv[ncon - 1] } else { 0.0 };
    if !(smin > 1e-10 * sv.first().copied().unwrap_or(0.0)) || smin == 0.0 {
        return Err(Error::AssumptionViolated {
            which: "A2",
            detail: format!("D12 not of full column rank: σ_min = {smin:e}"),
        });
    }
    // A1: (A, B2) stabilisable apart from A_w's modes.
    let evw = eigenvalues(aw)?;
    if let Some(mode) = unstabilizable_mode(a, &b2, Kind::Continuous) {
        let is_w = evw
            .iter()
            .any(|w| (w - mode).norm() <= 1e-6 * a.norm().max(1.0));
        if !is_w {
            return Err(Error::AssumptionViolated {
                which: "A1",
                detail: format!("(A, B2) has the unstabilisable mode {mode}, not one of A_w"),
            });
        }
    }
    // Equation (26) in the form of care_pseudo: B = [B1 B2], R = diag(−γ²I, E12),
    // S = [0, C1ᵀD12], Q = C1ᵀC1.
    let mut b = DMatrix::zeros(n, m);
    b.columns_mut(0, m1).copy_from(&b1);
    b.columns_mut(m1, ncon).copy_from(&b2);
    let mut r = DMatrix::zeros(m, m);
    for i in 0..m1 {
        r[(i, i)] = -gamma * gamma;
    }
    r.view_mut((m1, m1), (ncon, ncon))
        .copy_from(&(d12.transpose() * &d12));
    let mut s = DMatrix::zeros(n, m);
    s.columns_mut(m1, ncon).copy_from(&(c1.transpose() * &d12));
    let q = c1.transpose() * &c1;
    let pseudo = care_pseudo(a, &b, &q, &r, Some(&s), aw).map_err(|e| match e {
        Error::AssumptionViolated {
            which: "A3",
            detail,
        } => Error::AssumptionViolated {
            which: "A3",
            detail: format!("A_w is not a zero mode of G12: {detail}"),
        },
        other => other,
    })?;
    let v = &pseudo.v;
    let e12inv = statespace::linalg::inverse(&(d12.transpose() * &d12))?;
    let perp = DMatrix::identity(p1, p1) - &d12 * &e12inv * d12.transpose();
    let a3 = (&perp * &c1 * v).norm() / c1.norm().max(f64::MIN_POSITIVE);
    let a4 = (&c2 * v).norm() / c2.norm().max(f64::MIN_POSITIVE);
    if a4 > 1e-8 {
        return Err(Error::AssumptionViolated {
            which: "A4",
            detail: format!("C2V ≠ 0: ‖C2V‖/‖C2‖ = {a4:e} (A_w must be unobservable from y)"),
        });
    }
    Ok(NonstandardX {
        pseudo,
        a3_residual: a3,
        a4_residual: a4,
        d12_sigma_min: smin,
    })
}
