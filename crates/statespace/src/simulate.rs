//! Time responses: `lsim`, `step`, `impulse`, `initial`.
//!
//! # What it solves
//! The response of a model to an input sampled on a uniform time grid
//! (MATLAB's `lsim` convention: ROWS = samples, COLUMNS = channels):
//! - discrete models: the recurrence `x(k+1) = A x(k) + B u(k)`,
//!   `y(k) = C x(k) + D u(k)`, the grid spaced by the sampling time;
//! - continuous models: the exact solution for an input held constant
//!   between samples (zero-order hold), i.e. the recurrence of the ZOH
//!   discretisation at the grid spacing.
//!
//! # Method
//! `B u(k)` for all k and `C X + D U` are computed as two matrix products
//! (faer kernels); the only sequential part is `x(k+1) += A x(k)`, run in a
//! tight loop over contiguous column slices of a preallocated n×N state
//! buffer (column-major A, four columns per pass), so the kernel allocates
//! nothing per step.
//!
//! # Numerical aspects
//! O(N n² + N n (m + p)) flops. For continuous models the discretisation is
//! the exact ZOH of [`crate::zoh`], so the samples are exact (up to rounding)
//! for piecewise-constant inputs.
//!
//! # Errors
//! [`Error::DimensionMismatch`] (u not N×m, x0 not n), [`Error::NonFinite`],
//! [`Error::InvalidArgument`] (empty or non-increasing or non-uniform grid —
//! spacings must agree to 1e-9 relative —, or a discrete grid not spaced by
//! Ts).
//!
//! # References
//! MATLAB Control System Toolbox `lsim`, `step`, `impulse`, `initial`;
//! G. F. Franklin, J. D. Powell, *Digital Control of Dynamic Systems*, §6.3.

use crate::expm::gemm_into;
use crate::linalg::ensure_finite;
use crate::{Error, Result, StateSpace};
use nalgebra::{DMatrix, DVector};

/// A simulated response.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResponse {
    /// Sample times (s), N of them.
    pub t: Vec<f64>,
    /// Outputs, N×p (row k is y(t_k)).
    pub y: DMatrix<f64>,
    /// States, N×n (row k is x(t_k)).
    pub x: DMatrix<f64>,
}

/// Checks the time grid; returns the spacing (0 for a single sample).
fn check_grid(t: &[f64], ts: Option<f64>) -> Result<f64> {
    if t.is_empty() {
        return Err(Error::InvalidArgument {
            what: "t",
            detail: "the time grid is empty".into(),
        });
    }
    if !t.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite { what: "t" });
    }
    let n = t.len();
    if n == 1 {
        return Ok(ts.unwrap_or(0.0));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if !(dt > 0.0) {
        return Err(Error::InvalidArgument {
            what: "t",
            detail: format!(
                "the time grid must be increasing, got t[0] = {}, t[N-1] = {}",
                t[0],
                t[n - 1]
            ),
        });
    }
    let tmax = t[0].abs().max(t[n - 1].abs());
    let tol = 1e-9 * dt + 8.0 * f64::EPSILON * tmax;
    for k in 0..n - 1 {
        let h = t[k + 1] - t[k];
        if (h - dt).abs() > tol {
            return Err(Error::InvalidArgument {
                what: "t",
                detail: format!(
                    "the time grid must be uniform: spacing {h:e} at sample {k} differs from \
                     the mean spacing {dt:e} by more than 1e-9 relative"
                ),
            });
        }
    }
    if let Some(ts) = ts {
        if (dt - ts).abs() > 1e-9 * ts + 8.0 * f64::EPSILON * tmax {
            return Err(Error::InvalidArgument {
                what: "t",
                detail: format!(
                    "a discrete model with Ts = {ts} needs a grid spaced by Ts, got spacing {dt}"
                ),
            });
        }
    }
    Ok(dt)
}

/// Simulates the response to the input `u` (N×m, row k = u(t_k)) on the
/// uniform grid `t` (N samples) from the initial state `x0` (zero if
/// `None`). Continuous models hold the input constant between samples.
///
/// ```
/// use nalgebra::{dmatrix, DMatrix};
/// use statespace::{lsim, StateSpace};
/// let g = StateSpace::new_discrete(dmatrix![0.5], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0], 0.1).unwrap();
/// let t: Vec<f64> = (0..4).map(|k| k as f64 * 0.1).collect();
/// let r = lsim(&g, &DMatrix::from_element(4, 1, 1.0), &t, None).unwrap();
/// assert_eq!(r.y.column(0).as_slice(), &[0.0, 1.0, 1.5, 1.75]);
/// ```
pub fn lsim(
    sys: &StateSpace,
    u: &DMatrix<f64>,
    t: &[f64],
    x0: Option<&DVector<f64>>,
) -> Result<SimResponse> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let nt = t.len();
    if u.shape() != (nt, m) {
        return Err(Error::DimensionMismatch {
            what: "u (samples x inputs)",
            expected: (nt, m),
            got: u.shape(),
        });
    }
    ensure_finite("u", u)?;
    if let Some(x0) = x0 {
        if x0.len() != n {
            return Err(Error::DimensionMismatch {
                what: "x0 (one entry per state)",
                expected: (n, 1),
                got: (x0.len(), 1),
            });
        }
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { what: "x0" });
        }
    }
    let dt = check_grid(t, sys.ts())?;
    let (phi, gamma) = if sys.is_discrete() || nt == 1 {
        (sys.a().clone(), sys.b().clone())
    } else {
        crate::expm::expm_times_integral(sys.a(), sys.b(), dt)?
    };
    let ut = u.transpose();
    let mut xs = DMatrix::<f64>::zeros(n, nt);
    if let Some(x0) = x0 {
        xs.column_mut(0).copy_from(x0);
    }
    if nt > 1 && n > 0 {
        // X[:, 1..N] = Γ U[0..N-1]ᵀ, then X[:, k+1] += Φ X[:, k].
        let mut bu = DMatrix::<f64>::zeros(n, nt - 1);
        if m > 0 {
            let u_head = ut.columns(0, nt - 1).into_owned();
            gemm_into(&mut bu, &gamma, &u_head, 1.0, false);
        }
        xs.columns_mut(1, nt - 1).copy_from(&bu);
        propagate(phi.as_slice(), n, xs.as_mut_slice(), nt);
    }
    let mut ys = DMatrix::<f64>::zeros(p, nt);
    if p > 0 {
        if n > 0 {
            gemm_into(&mut ys, sys.c(), &xs, 1.0, false);
        }
        if m > 0 {
            gemm_into(&mut ys, sys.d(), &ut, 1.0, true);
        }
    }
    let out = SimResponse {
        t: t.to_vec(),
        y: ys.transpose(),
        x: xs.transpose(),
    };
    if !out.x.iter().chain(out.y.iter()).all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            what: "simulated response (overflow: the model is unstable over this horizon)",
        });
    }
    Ok(out)
}

/// `x_{k+1} += Φ x_k` for k = 0..N−2 on a column-major n×N buffer; Φ is
/// column-major n×n. Allocation-free. On x86-64 with AVX2+FMA (detected at
/// run time) the same loop is compiled for those instructions.
fn propagate(phi: &[f64], n: usize, xs: &mut [f64], nt: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU features this function is compiled for were
            // detected at run time just above.
            unsafe { propagate_avx2_fma(phi, n, xs, nt) };
            return;
        }
    }
    propagate_generic::<false>(phi, n, xs, nt);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn propagate_avx2_fma(phi: &[f64], n: usize, xs: &mut [f64], nt: usize) {
    propagate_generic::<true>(phi, n, xs, nt);
}

#[inline(always)]
fn propagate_generic<const FMA: bool>(phi: &[f64], n: usize, xs: &mut [f64], nt: usize) {
    for k in 0..nt - 1 {
        let (head, tail) = xs.split_at_mut((k + 1) * n);
        let xk = &head[k * n..];
        let xn = &mut tail[..n];
        matvec_acc::<FMA>(phi, n, xk, xn);
    }
}

/// `a·x + y`, fused when the FMA instruction is available.
#[inline(always)]
fn madd<const FMA: bool>(a: f64, x: f64, y: f64) -> f64 {
    if FMA {
        a.mul_add(x, y)
    } else {
        a * x + y
    }
}

/// `y += A x` with A column-major n×n, four columns per pass.
#[inline(always)]
fn matvec_acc<const FMA: bool>(a: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    let y = &mut y[..n];
    let mut j = 0;
    while j + 4 <= n {
        let (x0, x1, x2, x3) = (x[j], x[j + 1], x[j + 2], x[j + 3]);
        let c0 = &a[j * n..(j + 1) * n];
        let c1 = &a[(j + 1) * n..(j + 2) * n];
        let c2 = &a[(j + 2) * n..(j + 3) * n];
        let c3 = &a[(j + 3) * n..(j + 4) * n];
        for ((((yi, a0), a1), a2), a3) in y.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            let mut s = madd::<FMA>(*a0, x0, *yi);
            s = madd::<FMA>(*a1, x1, s);
            s = madd::<FMA>(*a2, x2, s);
            *yi = madd::<FMA>(*a3, x3, s);
        }
        j += 4;
    }
    while j < n {
        let xj = x[j];
        let c = &a[j * n..(j + 1) * n];
        for (yi, aij) in y.iter_mut().zip(c) {
            *yi = madd::<FMA>(*aij, xj, *yi);
        }
        j += 1;
    }
}

/// Step responses, one per input (unit step on that input, zero initial
/// state), MATLAB `step`.
pub fn step(sys: &StateSpace, t: &[f64]) -> Result<Vec<SimResponse>> {
    let m = sys.ninputs();
    let nt = t.len();
    (0..m)
        .map(|j| {
            let mut u = DMatrix::zeros(nt, m);
            u.column_mut(j).fill(1.0);
            lsim(sys, &u, t, None)
        })
        .collect()
}

/// Impulse responses, one per input (MATLAB `impulse`): continuous models
/// start from x(0) = B e_j with zero input (the Dirac's direct feedthrough
/// D·δ(t) is not representable on a grid and is omitted); discrete models
/// get a unit pulse u(0) = e_j.
pub fn impulse(sys: &StateSpace, t: &[f64]) -> Result<Vec<SimResponse>> {
    let m = sys.ninputs();
    let nt = t.len();
    (0..m)
        .map(|j| {
            if sys.is_discrete() {
                let mut u = DMatrix::zeros(nt, m);
                if nt > 0 {
                    u[(0, j)] = 1.0;
                }
                lsim(sys, &u, t, None)
            } else {
                let x0 = sys.b().column(j).into_owned();
                lsim(sys, &DMatrix::zeros(nt, m), t, Some(&x0))
            }
        })
        .collect()
}

/// Free response from the initial state `x0` (MATLAB `initial`).
pub fn initial(sys: &StateSpace, x0: &DVector<f64>, t: &[f64]) -> Result<SimResponse> {
    lsim(sys, &DMatrix::zeros(t.len(), sys.ninputs()), t, Some(x0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn matvec_matches_nalgebra() {
        for n in [1usize, 3, 4, 5, 9] {
            let a = DMatrix::from_fn(n, n, |i, j| (i * 7 + j * 3) as f64 - 4.0);
            let x = DVector::from_fn(n, |i, _| i as f64 * 0.5 - 1.0);
            let mut y = vec![1.0; n];
            matvec_acc::<false>(a.as_slice(), n, x.as_slice(), &mut y);
            let want = &a * &x + DVector::from_element(n, 1.0);
            for i in 0..n {
                assert!((y[i] - want[i]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn continuous_first_order_step_is_exact() {
        let g =
            StateSpace::new(dmatrix![-2.0], dmatrix![2.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.05).collect();
        let r = &step(&g, &t).unwrap()[0];
        for (k, tk) in t.iter().enumerate() {
            assert!((r.y[(k, 0)] - (1.0 - (-2.0 * tk).exp())).abs() < 1e-14);
        }
    }

    #[test]
    fn grid_checks() {
        let g = StateSpace::new_discrete(
            dmatrix![0.5],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            0.1,
        )
        .unwrap();
        let u = DMatrix::zeros(3, 1);
        assert!(lsim(&g, &u, &[0.0, 0.2, 0.4], None).is_err());
        assert!(lsim(&g, &u, &[0.0, 0.1, 0.3], None).is_err());
        assert!(lsim(&g, &u, &[0.0, 0.1], None).is_err());
        assert!(lsim(&g, &u, &[0.0, 0.1, 0.2], None).is_ok());
    }
}
