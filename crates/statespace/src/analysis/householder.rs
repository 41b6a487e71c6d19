//! Householder reflectors for the orthogonal staircase and pencil reductions.
//!
//! A sequence `Q = H₁ H₂ ⋯ H_k` of elementary reflectors
//! `H_j = I − τ_j v_j v_jᵀ` acting on the coordinates `off + j ..` of an
//! N-dimensional space. Applying `k` reflectors to an N×M matrix costs
//! O(k·N·M) instead of the O(N²·M) of a dense orthogonal factor, which keeps
//! the staircase algorithms O(n³) even when every step deflates one state.

use nalgebra::{DMatrix, DVector, DVectorView, RowDVector};

/// `Q = H₁ ⋯ H_k`, each `H_j` acting on coordinates `off + j ..`.
pub(crate) struct Reflectors {
    off: usize,
    vs: Vec<(Vec<f64>, f64)>,
}

/// LAPACK `dlarfg`: overwrites `x` with `v` (v₀ = 1) and returns τ with
/// `(I − τ v vᵀ) x_in = β e₁`.
fn make_reflector(x: &mut [f64]) -> f64 {
    let alpha = x[0];
    let xnorm = x[1..].iter().map(|t| t * t).sum::<f64>().sqrt();
    if xnorm == 0.0 {
        x[0] = 1.0;
        return 0.0;
    }
    let beta = -alpha.signum() * alpha.hypot(xnorm);
    let beta = if beta == 0.0 { xnorm } else { beta };
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for t in x[1..].iter_mut() {
        *t *= scale;
    }
    x[0] = 1.0;
    tau
}

impl Reflectors {
    /// Householder QR of the r×k matrix `basis` (k ≤ r): the first k columns
    /// of the returned `Q` span the range of `basis` when it has full column
    /// rank. `off` shifts the coordinates the reflectors act on.
    pub(crate) fn from_basis(basis: &DMatrix<f64>, off: usize) -> Self {
        let (r, k) = basis.shape();
        let k = k.min(r);
        let mut w = basis.clone();
        let mut vs = Vec::with_capacity(k);
        for j in 0..k {
            let mut v: Vec<f64> = (j..r).map(|i| w[(i, j)]).collect();
            let tau = make_reflector(&mut v);
            // Apply H_j to the remaining columns of the basis.
            for c in (j + 1)..k {
                let s: f64 = v.iter().enumerate().map(|(i, vi)| vi * w[(j + i, c)]).sum();
                let s = s * tau;
                for (i, vi) in v.iter().enumerate() {
                    w[(j + i, c)] -= s * vi;
                }
            }
            vs.push((v, tau));
        }
        Self { off, vs }
    }

    /// `M ← Qᵀ M` on the given columns of `M`.
    pub(crate) fn apply_left_t(&self, m: &mut DMatrix<f64>, cols: std::ops::Range<usize>) {
        let nc = cols.len();
        if nc == 0 {
            return;
        }
        for (j, (v, tau)) in self.vs.iter().enumerate() {
            if *tau == 0.0 {
                continue;
            }
            let r0 = self.off + j;
            let v = DVectorView::from_slice(v, v.len());
            let mut blk = m.view_mut((r0, cols.start), (v.len(), nc));
            // s = vᵀ M, M -= τ v s
            let s: RowDVector<f64> = v.transpose() * &blk;
            blk.ger(-*tau, &v, &s.transpose(), 1.0);
        }
    }

    /// `M ← M Q` (all rows of `M`).
    pub(crate) fn apply_right(&self, m: &mut DMatrix<f64>) {
        let nr = m.nrows();
        if nr == 0 {
            return;
        }
        for (j, (v, tau)) in self.vs.iter().enumerate() {
            if *tau == 0.0 {
                continue;
            }
            let c0 = self.off + j;
            let v = DVectorView::from_slice(v, v.len());
            let mut blk = m.view_mut((0, c0), (nr, v.len()));
            // w = M v, M -= τ w vᵀ
            let w: DVector<f64> = &blk * v;
            blk.ger(-*tau, &w, &v, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflectors_span_the_basis_and_are_orthogonal() {
        let basis = DMatrix::from_row_slice(4, 2, &[1.0, 2.0, 0.5, -1.0, 3.0, 0.0, -2.0, 1.0]);
        let q = Reflectors::from_basis(&basis, 1);
        let mut qm = DMatrix::identity(5, 5);
        q.apply_right(&mut qm);
        assert!((qm.transpose() * &qm - DMatrix::identity(5, 5)).norm() < 1e-14);
        assert_eq!(qm.row(0).iter().filter(|x| **x != 0.0).count(), 1);
        // Qᵀ [0; basis] has zeros below its first 2+1 rows.
        let mut b = DMatrix::zeros(5, 2);
        b.view_mut((1, 0), (4, 2)).copy_from(&basis);
        q.apply_left_t(&mut b, 0..2);
        assert!(b.view((3, 0), (2, 2)).norm() < 1e-14);
        assert!((b.norm() - basis.norm()).abs() < 1e-13);
    }
}
