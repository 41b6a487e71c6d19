//! PBH tests that return the offending mode (used to explain failures).

use crate::are::Kind;
use nalgebra::DMatrix;
use num_complex::Complex64;
use statespace::linalg::{eigenvalues, singular_values};

/// An eigenvalue λ of A on or beyond the stability boundary for which
/// [A − λI, B] loses rank (relative tolerance 1e-10·‖[A B]‖), or `None`.
pub(crate) fn unstabilizable_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    kind: Kind,
) -> Option<Complex64> {
    let n = a.nrows();
    let m = b.ncols();
    let ev = eigenvalues(a).ok()?;
    let scale = a.norm() + b.norm();
    if scale == 0.0 {
        return ev.first().copied();
    }
    for &l in &ev {
        let unstable = match kind {
            Kind::Continuous => l.re >= 0.0,
            Kind::Discrete => l.norm() >= 1.0,
        };
        if !unstable || l.im < 0.0 {
            continue;
        }
        // Real form of [A − λI, B] (2n × 2(n + m)).
        let mut mtx = DMatrix::zeros(2 * n, 2 * (n + m));
        for i in 0..n {
            for j in 0..n {
                let v = a[(i, j)] - if i == j { l.re } else { 0.0 };
                mtx[(i, j)] = v;
                mtx[(n + i, n + j)] = v;
            }
            mtx[(i, n + i)] = l.im;
            mtx[(n + i, i)] = -l.im;
            for j in 0..m {
                mtx[(i, 2 * n + j)] = b[(i, j)];
                mtx[(n + i, 2 * n + m + j)] = b[(i, j)];
            }
        }
        let s = singular_values(&mtx).ok()?;
        let smin = s.get(2 * n - 1).copied().unwrap_or(0.0);
        if smin <= 1e-10 * scale {
            return Some(l);
        }
    }
    None
}

/// Dual test: an unobservable mode of (C, A) on or beyond the boundary.
pub(crate) fn undetectable_mode(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    kind: Kind,
) -> Option<Complex64> {
    unstabilizable_mode(&a.transpose(), &c.transpose(), kind)
}
