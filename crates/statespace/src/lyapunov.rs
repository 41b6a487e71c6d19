//! Lyapunov, Stein and Sylvester equations, and Gramians.
//!
//! # What it solves
//!
//! | function | equation | MATLAB |
//! |---|---|---|
//! | [`lyap`] | `A X + X Aᵀ + Q = 0` | `lyap(A, Q)` |
//! | [`dlyap`] | `A X Aᵀ − X + Q = 0` (Stein) | `dlyap(A, Q)` |
//! | [`sylvester`] | `A X + X B = C` | `sylvester(A, B, C)` |
//! | [`dsylvester`] | `A X B − X = C` (Stein–Sylvester) | — |
//! | [`gram`] | controllability `A W + W Aᵀ + B Bᵀ = 0` / observability `Aᵀ W + W A + Cᵀ C = 0` (and the discrete Stein forms) | `gram(sys, 'c'/'o')` |
//!
//! The `_with_info` variants return a [`LyapunovSolution`] with the relative
//! residual and the spectral separation that governs the conditioning.
//!
//! # Method
//!
//! Bartels–Stewart: A (and B) are reduced to real Schur form by
//! [`crate::schur`], `A = U S Uᵀ`, `B = V T Vᵀ`; the right-hand side is
//! transformed, `F = Uᵀ C V`, and the quasi-triangular equation
//! `S Y + Y T = F` (resp. `S Y T − Y = F`) is solved by block
//! back-substitution, column block by column block of `Y` (1×1 and 2×2
//! diagonal blocks; each small coupled system of order ≤ 4 is solved by
//! Gaussian elimination with complete pivoting, as LAPACK `DTRSYL`/SLICOT
//! `SB03MY`/`SB04PY` do), and `X = U Y Vᵀ`. For the Lyapunov cases only one
//! Schur form is computed: `Aᵀ = U Sᵀ Uᵀ` is used through the reversal
//! permutation `P`, `P Sᵀ P` being upper quasi-triangular. When `Q` is
//! symmetric the solution is symmetrised.
//!
//! # Numerical aspects
//!
//! About `25n³` flops for the Schur form plus `O(n³)` for the rest; backward
//! stable for the quasi-triangular solve. The equation is singular when
//! `λᵢ(A) + λⱼ(B) = 0` (continuous) or `λᵢ(A)·λⱼ(B) = 1` (discrete); this is
//! checked on the computed eigenvalues with the tolerance
//! `10·(n+m)·ε·scale` (scale `‖A‖_F + ‖B‖_F`, resp. `‖A‖_F‖B‖_F + 1`) and
//! reported as [`Error::IllPosed`] naming the eigenvalue pair. The smallest
//! such distance (`min_separation`) bounds `sep(A, −B)` from above: a small
//! value means an ill-conditioned solution even when it is reported. No
//! overflow scaling factor is used (SLICOT's `scale`), so the equation is
//! solved exactly as posed.
//!
//! # Errors
//!
//! [`Error::NotSquare`], [`Error::DimensionMismatch`], [`Error::NonFinite`]
//! for bad input; [`Error::IllPosed`] when the equation has no unique
//! solution; [`Error::Unstable`] from [`gram`] for an unstable model;
//! [`Error::NoConvergence`] if the Schur form fails.
//!
//! # References
//!
//! * R. H. Bartels, G. W. Stewart, *Solution of the matrix equation
//!   AX + XB = C*, Comm. ACM 15 (1972) 820–826 (Algorithm 432).
//! * S. J. Hammarling, *Numerical solution of the stable, non-negative
//!   definite Lyapunov equation*, IMA J. Numer. Anal. 2 (1982) 303–323.
//! * SLICOT `SB03MD` (continuous and discrete Lyapunov via Schur form,
//!   example reproduced in the tests), `SB04MD`, LAPACK `DTRSYL`.
//! * G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., §7.6.3.

use crate::linalg::{ensure_finite, ensure_square};
use crate::schur::{schur, schur_eigenvalues, small_solve, Schur};
use crate::{Error, Result, StateSpace};
use nalgebra::DMatrix;

const EPS: f64 = f64::EPSILON;

/// Which Gramian [`gram`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramKind {
    /// `A W + W Aᵀ + B Bᵀ = 0` (continuous) or `A W Aᵀ − W + B Bᵀ = 0` (discrete).
    Controllability,
    /// `Aᵀ W + W A + Cᵀ C = 0` (continuous) or `Aᵀ W A − W + Cᵀ C = 0` (discrete).
    Observability,
}

/// A solution of a Lyapunov/Stein/Sylvester equation with diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovSolution {
    /// The solution X.
    pub x: DMatrix<f64>,
    /// Relative residual `‖R‖_F / (c·‖A‖_F‖X‖_F + ‖Q‖_F)` of the equation as
    /// posed (c = 2 for Lyapunov, with ‖B‖ in place of the second ‖A‖ for
    /// Sylvester equations).
    pub residual: f64,
    /// `min |λᵢ(A) + λⱼ(B)|` (continuous) or `min |λᵢ(A)λⱼ(B) − 1|`
    /// (discrete) over the computed eigenvalues: an upper bound on the
    /// separation `sep`, whose inverse governs the sensitivity of X.
    pub min_separation: f64,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Continuous,
    Discrete,
}

/// Block starts and sizes of a quasi-triangular matrix (column-major slice).
fn blocks(t: &[f64], n: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[i + 1 + i * n] != 0.0 {
            out.push((i, 2));
            i += 2;
        } else {
            out.push((i, 1));
            i += 1;
        }
    }
    out
}

/// Solves, in place of `f` (n×m, column-major), `S Y + Y T = F`
/// (continuous) or `S Y T − Y = F` (discrete) for upper quasi-triangular S
/// (n×n) and T (m×m). Returns true when a pivot had to be perturbed (the
/// equation is numerically singular).
fn solve_quasi(s: &[f64], n: usize, t: &[f64], m: usize, f: &mut [f64], kind: Kind) -> bool {
    let sb = blocks(s, n);
    let tb = blocks(t, m);
    let tiny = f64::MIN_POSITIVE / EPS;
    let mut perturbed = false;
    let mut w = vec![0.0f64; n * 2];
    let mut sw = vec![0.0f64; n * 2];
    for &(j, bj) in &tb {
        match kind {
            Kind::Continuous => {
                // F[:, J] −= Y[:, 0..j] T[0..j, J]
                for c in 0..bj {
                    let (done, rest) = f.split_at_mut(j * n);
                    let fc = &mut rest[c * n..(c + 1) * n];
                    for l in 0..j {
                        let tl = t[l + (j + c) * m];
                        if tl != 0.0 {
                            let yl = &done[l * n..(l + 1) * n];
                            for (a, b) in fc.iter_mut().zip(yl) {
                                *a -= tl * b;
                            }
                        }
                    }
                }
            }
            Kind::Discrete => {
                // W = Y[:, 0..j] T[0..j, J]; F[:, J] −= S W.
                let w = &mut w[..n * bj];
                w.iter_mut().for_each(|x| *x = 0.0);
                for c in 0..bj {
                    let wc = &mut w[c * n..(c + 1) * n];
                    for l in 0..j {
                        let tl = t[l + (j + c) * m];
                        if tl != 0.0 {
                            let yl = &f[l * n..(l + 1) * n];
                            for (a, b) in wc.iter_mut().zip(yl) {
                                *a += tl * b;
                            }
                        }
                    }
                }
                if j > 0 {
                    let sw = &mut sw[..n * bj];
                    sw.iter_mut().for_each(|x| *x = 0.0);
                    for c in 0..bj {
                        let swc = &mut sw[c * n..(c + 1) * n];
                        for l in 0..n {
                            let wl = w[l + c * n];
                            if wl != 0.0 {
                                // S[0..min(l+2,n), l]
                                let top = (l + 2).min(n);
                                let scol = &s[l * n..l * n + top];
                                for (a, b) in swc[..top].iter_mut().zip(scol) {
                                    *a += wl * b;
                                }
                            }
                        }
                    }
                    for c in 0..bj {
                        for r in 0..n {
                            f[r + (j + c) * n] -= sw[r + c * n];
                        }
                    }
                }
            }
        }
        // Row blocks from the bottom.
        for &(i, bi) in sb.iter().rev() {
            let p = bi * bj;
            let mut k = [0.0f64; 16];
            let mut b = [0.0f64; 4];
            for c in 0..bj {
                for r in 0..bi {
                    b[r + c * bi] = f[(i + r) + (j + c) * n];
                }
            }
            // Kronecker matrix of the small equation, vec column-major (r + c·bi).
            for cx in 0..bj {
                for rx in 0..bi {
                    let row = rx + cx * bi;
                    for cy in 0..bj {
                        for ry in 0..bi {
                            let col = ry + cy * bi;
                            let sv = s[(i + rx) + (i + ry) * n];
                            let tv = t[(j + cy) + (j + cx) * m];
                            let v = match kind {
                                Kind::Continuous => {
                                    (if cx == cy { sv } else { 0.0 })
                                        + (if rx == ry { tv } else { 0.0 })
                                }
                                Kind::Discrete => sv * tv - if row == col { 1.0 } else { 0.0 },
                            };
                            k[row + col * p] = v;
                        }
                    }
                }
            }
            // Complete pivoting is backward stable for these tiny systems even
            // when K is badly scaled (a standardised 2×2 block may hold 1e5 and
            // 1e-6): near-singularity was decided on the spectra beforehand, so
            // pivots are only guarded against exact breakdown here.
            let smin = tiny;
            perturbed |= small_solve(&mut k[..p * p], &mut b[..p], p, smin);
            for c in 0..bj {
                for r in 0..bi {
                    f[(i + r) + (j + c) * n] = b[r + c * bi];
                }
            }
            if i == 0 {
                continue;
            }
            // Right-looking update of the rows above: F[0..i, J] −= S[0..i, I] Z,
            // Z = Y_IJ (continuous) or Y_IJ T_JJ (discrete).
            let mut z = [0.0f64; 4];
            for c in 0..bj {
                for r in 0..bi {
                    z[r + c * bi] = match kind {
                        Kind::Continuous => b[r + c * bi],
                        Kind::Discrete => (0..bj)
                            .map(|l| b[r + l * bi] * t[(j + l) + (j + c) * m])
                            .sum(),
                    };
                }
            }
            for c in 0..bj {
                let fc = &mut f[(j + c) * n..(j + c) * n + i];
                for r in 0..bi {
                    let zv = z[r + c * bi];
                    if zv != 0.0 {
                        let scol = &s[(i + r) * n..(i + r) * n + i];
                        for (a, sv) in fc.iter_mut().zip(scol) {
                            *a -= zv * sv;
                        }
                    }
                }
            }
        }
    }
    perturbed
}

/// The reversal permutation applied as `P Mᵀ P` (upper quasi-triangular
/// when M is): entry (i, j) is `M[n−1−j, n−1−i]`.
fn flip_transpose(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    DMatrix::from_fn(n, n, |i, j| m[(n - 1 - j, n - 1 - i)])
}

/// Reverses the column order.
fn flip_cols(m: &DMatrix<f64>) -> DMatrix<f64> {
    let c = m.ncols();
    DMatrix::from_fn(m.nrows(), c, |i, j| m[(i, c - 1 - j)])
}

fn frob(m: &DMatrix<f64>) -> f64 {
    m.norm()
}

/// Checks the spectra for (near) singularity of the equation; returns the
/// minimum separation.
fn check_spectra(
    what: &'static str,
    sa: &DMatrix<f64>,
    tb: &DMatrix<f64>,
    scale_a: f64,
    scale_b: f64,
    kind: Kind,
) -> Result<f64> {
    let la = schur_eigenvalues(sa);
    let lb = schur_eigenvalues(tb);
    let (n, m) = (la.len(), lb.len());
    let (scale, sym) = match kind {
        Kind::Continuous => (scale_a + scale_b, "λᵢ(A) + λⱼ(B)"),
        Kind::Discrete => (scale_a * scale_b + 1.0, "λᵢ(A)·λⱼ(B) − 1"),
    };
    let tol = 10.0 * (n + m) as f64 * EPS * scale;
    let mut best = f64::INFINITY;
    let mut arg = (0, 0);
    for (i, a) in la.iter().enumerate() {
        for (j, b) in lb.iter().enumerate() {
            let d = match kind {
                Kind::Continuous => (a + b).norm(),
                Kind::Discrete => (a * b - 1.0).norm(),
            };
            if d < best {
                best = d;
                arg = (i, j);
            }
        }
    }
    if n > 0 && m > 0 && best <= tol {
        return Err(Error::IllPosed {
            what,
            detail: format!(
                "{sym} = {best:e} (tolerance {tol:e}) for λᵢ(A) = {} and λⱼ(B) = {}",
                la[arg.0], lb[arg.1]
            ),
        });
    }
    Ok(best)
}

/// Core: solve `S Y + Y T = F` or `S Y T − Y = F` with S, T in Schur form.
fn solve_schur_pair(
    what: &'static str,
    sa: &Schur,
    tb_t: &DMatrix<f64>,
    tb_z: &DMatrix<f64>,
    c: &DMatrix<f64>,
    kind: Kind,
    scales: (f64, f64),
) -> Result<(DMatrix<f64>, f64)> {
    let sep = check_spectra(what, &sa.t, tb_t, scales.0, scales.1, kind)?;
    let n = sa.t.nrows();
    let m = tb_t.nrows();
    let mut f = sa.z.transpose() * c * tb_z;
    let perturbed = solve_quasi(
        sa.t.as_slice(),
        n,
        tb_t.as_slice(),
        m,
        f.as_mut_slice(),
        kind,
    );
    if perturbed {
        return Err(Error::IllPosed {
            what,
            detail: format!(
                "the transformed quasi-triangular equation is numerically singular \
                 (smallest spectral separation {sep:e})"
            ),
        });
    }
    let x = &sa.z * f * tb_z.transpose();
    if !x.iter().all(|v| v.is_finite()) {
        return Err(Error::IllPosed {
            what,
            detail: format!("the solution overflows (smallest spectral separation {sep:e})"),
        });
    }
    Ok((x, sep))
}

fn is_symmetric(q: &DMatrix<f64>) -> bool {
    let n = q.nrows();
    let tol = 100.0 * EPS * frob(q);
    (0..n).all(|j| (j + 1..n).all(|i| (q[(i, j)] - q[(j, i)]).abs() <= tol))
}

fn check_lyap_input(what: &'static str, a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<usize> {
    let n = ensure_square("A", a)?;
    if q.shape() != (n, n) {
        return Err(Error::DimensionMismatch {
            what,
            expected: (n, n),
            got: q.shape(),
        });
    }
    ensure_finite("A", a)?;
    ensure_finite("Q", q)?;
    Ok(n)
}

/// Lyapunov/Stein solve given the Schur form of A (shared with [`gram`]).
fn lyap_from_schur(
    what: &'static str,
    a: &DMatrix<f64>,
    s: &Schur,
    q: &DMatrix<f64>,
    kind: Kind,
) -> Result<LyapunovSolution> {
    let n = a.nrows();
    if n == 0 {
        return Ok(LyapunovSolution {
            x: DMatrix::zeros(0, 0),
            residual: 0.0,
            min_separation: f64::INFINITY,
        });
    }
    let sym = is_symmetric(q);
    let qq = if sym {
        crate::linalg::symmetrize(q)
    } else {
        q.clone()
    };
    // Aᵀ = U Sᵀ Uᵀ = (U P)(P Sᵀ P)(U P)ᵀ.
    let tt = flip_transpose(&s.t);
    let tz = flip_cols(&s.z);
    let an = frob(a);
    let (mut x, sep) = solve_schur_pair(what, s, &tt, &tz, &(-&qq), kind, (an, an))?;
    if sym {
        x = crate::linalg::symmetrize(&x);
    }
    let r = match kind {
        Kind::Continuous => a * &x + &x * a.transpose() + &qq,
        Kind::Discrete => a * &x * a.transpose() - &x + &qq,
    };
    let denom = match kind {
        Kind::Continuous => 2.0 * an * frob(&x) + frob(&qq),
        Kind::Discrete => (an * an + 1.0) * frob(&x) + frob(&qq),
    };
    Ok(LyapunovSolution {
        residual: if denom > 0.0 { frob(&r) / denom } else { 0.0 },
        x,
        min_separation: sep,
    })
}

/// Solves the continuous Lyapunov equation `A X + X Aᵀ + Q = 0` with
/// diagnostics.
pub fn lyap_with_info(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<LyapunovSolution> {
    check_lyap_input("Q of lyap (must match A)", a, q)?;
    let s = schur(a)?;
    lyap_from_schur(
        "Lyapunov equation A X + X Aᵀ + Q = 0",
        a,
        &s,
        q,
        Kind::Continuous,
    )
}

/// Solves the continuous Lyapunov equation `A X + X Aᵀ + Q = 0` (MATLAB
/// `lyap(A, Q)`). X is symmetric when Q is.
///
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, 0.0, -3.0]);
/// let q = DMatrix::identity(2, 2);
/// let x = statespace::lyap(&a, &q).unwrap();
/// assert!((&a * &x + &x * a.transpose() + &q).norm() < 1e-14);
/// ```
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(lyap_with_info(a, q)?.x)
}

/// Solves the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0` with
/// diagnostics.
pub fn dlyap_with_info(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<LyapunovSolution> {
    check_lyap_input("Q of dlyap (must match A)", a, q)?;
    let s = schur(a)?;
    lyap_from_schur(
        "Stein equation A X Aᵀ − X + Q = 0",
        a,
        &s,
        q,
        Kind::Discrete,
    )
}

/// Solves the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0`
/// (MATLAB `dlyap(A, Q)`). X is symmetric when Q is.
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(dlyap_with_info(a, q)?.x)
}

fn check_sylv_input(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<(usize, usize)> {
    let n = ensure_square("A", a)?;
    let m = ensure_square("B", b)?;
    if c.shape() != (n, m) {
        return Err(Error::DimensionMismatch {
            what: "C of the Sylvester equation (rows of A × columns of B)",
            expected: (n, m),
            got: c.shape(),
        });
    }
    ensure_finite("A", a)?;
    ensure_finite("B", b)?;
    ensure_finite("C", c)?;
    Ok((n, m))
}

fn sylv_impl(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    kind: Kind,
) -> Result<LyapunovSolution> {
    let (n, m) = check_sylv_input(a, b, c)?;
    if n == 0 || m == 0 {
        return Ok(LyapunovSolution {
            x: DMatrix::zeros(n, m),
            residual: 0.0,
            min_separation: f64::INFINITY,
        });
    }
    let what = match kind {
        Kind::Continuous => "Sylvester equation A X + X B = C",
        Kind::Discrete => "Stein–Sylvester equation A X B − X = C",
    };
    let sa = schur(a)?;
    let sb = schur(b)?;
    let (an, bn) = (frob(a), frob(b));
    let (x, sep) = solve_schur_pair(what, &sa, &sb.t, &sb.z, c, kind, (an, bn))?;
    let (r, denom) = match kind {
        Kind::Continuous => (a * &x + &x * b - c, (an + bn) * frob(&x) + frob(c)),
        Kind::Discrete => (a * &x * b - &x - c, (an * bn + 1.0) * frob(&x) + frob(c)),
    };
    Ok(LyapunovSolution {
        residual: if denom > 0.0 { frob(&r) / denom } else { 0.0 },
        x,
        min_separation: sep,
    })
}

/// Solves the Sylvester equation `A X + X B = C` with diagnostics.
pub fn sylvester_with_info(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<LyapunovSolution> {
    sylv_impl(a, b, c, Kind::Continuous)
}

/// Solves the Sylvester equation `A X + X B = C` (MATLAB `sylvester(A, B, C)`)
/// for A n×n, B m×m, C n×m.
pub fn sylvester(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(sylv_impl(a, b, c, Kind::Continuous)?.x)
}

/// Solves the Stein–Sylvester equation `A X B − X = C` with diagnostics.
pub fn dsylvester_with_info(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<LyapunovSolution> {
    sylv_impl(a, b, c, Kind::Discrete)
}

/// Solves the Stein–Sylvester equation `A X B − X = C` for A n×n, B m×m,
/// C n×m.
pub fn dsylvester(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(sylv_impl(a, b, c, Kind::Discrete)?.x)
}

/// Gramian of a stable model (continuous or discrete according to its
/// domain): controllability `A W + W Aᵀ + B Bᵀ = 0` /
/// `A W Aᵀ − W + B Bᵀ = 0`, observability `Aᵀ W + W A + Cᵀ C = 0` /
/// `Aᵀ W A − W + Cᵀ C = 0`. Errors with [`Error::Unstable`] when A is not
/// (asymptotically) stable, since the Gramian is then not defined.
pub fn gram(sys: &StateSpace, kind: GramKind) -> Result<DMatrix<f64>> {
    Ok(gram_with_info(sys, kind)?.x)
}

/// [`gram`] with the diagnostics of the underlying Lyapunov equation.
pub fn gram_with_info(sys: &StateSpace, kind: GramKind) -> Result<LyapunovSolution> {
    let (a, q) = match kind {
        GramKind::Controllability => (sys.a().clone(), sys.b() * sys.b().transpose()),
        GramKind::Observability => (sys.a().transpose(), sys.c().transpose() * sys.c()),
    };
    let s = schur(&a)?;
    let ev = s.eigenvalues();
    let discrete = sys.is_discrete();
    let (measure, worst) = if discrete {
        (
            "modulus",
            ev.iter()
                .map(|z| z.norm())
                .fold(f64::NEG_INFINITY, f64::max),
        )
    } else {
        (
            "real part",
            ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let unstable = if discrete { worst >= 1.0 } else { worst >= 0.0 };
    if !ev.is_empty() && unstable {
        return Err(Error::Unstable {
            operation: "gram",
            measure,
            value: worst,
        });
    }
    let (what, k) = if discrete {
        ("Gramian Stein equation", Kind::Discrete)
    } else {
        ("Gramian Lyapunov equation", Kind::Continuous)
    };
    lyap_from_schur(what, &a, &s, &q, k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn quasi_solver_continuous_and_discrete_on_random_blocks() {
        // A matrix with a complex pair and real eigenvalues.
        let a = m(
            4,
            4,
            &[
                -1.0, 2.0, 0.5, 0.1, -3.0, -1.0, 0.2, 0.3, 0.0, 0.0, -2.0, 1.0, 0.4, 0.0, 0.0, -0.5,
            ],
        );
        let b = m(3, 3, &[-0.5, 1.0, 0.0, -2.0, -0.5, 0.3, 0.0, 0.1, -4.0]);
        let c = DMatrix::from_fn(4, 3, |i, j| (i as f64 + 1.0) * 0.3 - j as f64);
        let x = sylvester(&a, &b, &c).unwrap();
        assert!((&a * &x + &x * &b - &c).norm() < 1e-12 * (1.0 + x.norm()));
        let a2 = &a * 0.3;
        let x = dsylvester(&a2, &b, &c).unwrap();
        assert!((&a2 * &x * &b - &x - &c).norm() < 1e-12 * (1.0 + x.norm()));
    }

    #[test]
    fn lyap_and_dlyap_small() {
        let a = m(3, 3, &[-1.0, 1.0, 0.0, -1.0, -1.0, 0.5, 0.0, 0.0, -2.0]);
        let q = m(3, 3, &[2.0, 0.5, 0.0, 0.5, 1.0, 0.1, 0.0, 0.1, 3.0]);
        let s = lyap_with_info(&a, &q).unwrap();
        assert!(s.residual < 1e-14, "{}", s.residual);
        assert_eq!(s.x, s.x.transpose());
        let ad = &a * 0.4;
        let s = dlyap_with_info(&ad, &q).unwrap();
        assert!(s.residual < 1e-14, "{}", s.residual);
    }

    #[test]
    fn singular_equations_are_ill_posed() {
        // λ = ±1: λ₁ + λ₂ = 0.
        let a = m(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let q = DMatrix::identity(2, 2);
        assert!(matches!(lyap(&a, &q), Err(Error::IllPosed { .. })));
        // λ = 1 in discrete time: λ·λ = 1.
        let a = m(2, 2, &[1.0, 0.3, 0.0, 0.5]);
        assert!(matches!(dlyap(&a, &q), Err(Error::IllPosed { .. })));
    }

    #[test]
    fn lightly_damped_discrete_pair() {
        // |λ| = 0.99995, a rotation-like 2×2 block (regression from proptest).
        let a = m(
            2,
            2,
            &[
                0.9949627289833098,
                0.0099499589573428,
                -0.0099499589573428,
                0.9949627289833098,
            ],
        );
        for q in [DMatrix::identity(2, 2), DMatrix::zeros(2, 2)] {
            let s = dlyap_with_info(&a, &q).unwrap();
            assert!(s.residual < 1e-12, "{}", s.residual);
        }
    }
}
