//! LMI-based H∞ synthesis (Gahinet–Apkarian), continuous and discrete.
//!
//! # What it solves
//!
//! Given a generalised plant
//! `P = [A, [B1 B2]; [C1; C2], [[D11, D12], [D21, D22]]]` with `nmeas`
//! measurements y (the last outputs) and `ncon` controls u (the last inputs),
//! find a full-order controller K (u = K y) that stabilises P internally and
//! minimises ‖T_zw‖∞ = ‖F_l(P, K)‖∞, γ.
//!
//! # Method
//!
//! 1. **γ-optimal R, S** (seed 002 eqs. (24)–(26) for discrete plants; the
//!    continuous counterpart from Gahinet & Apkarian (1994), Thm. 4.3): with
//!    N_R, N_S bases of the null spaces of (B₂ᵀ, D₁₂ᵀ) and (C₂, D₂₁)
//!    (statespace `linalg::null_space`),
//!    minimise γ over symmetric R, S subject to
//!    `diag(N_R, I)ᵀ M_R(R, γ) diag(N_R, I) ⪯ 0`,
//!    `diag(N_S, I)ᵀ M_S(S, γ) diag(N_S, I) ⪯ 0`, `[[R, I], [I, S]] ⪰ 0`,
//!    with `M_R = [[AR + RAᵀ, RC₁ᵀ, B₁], [C₁R, −γI, D₁₁], [B₁ᵀ, D₁₁ᵀ, −γI]]`
//!    (continuous) or `[[ARAᵀ − R, ARC₁ᵀ, B₁], [C₁RAᵀ, C₁RC₁ᵀ − γI, D₁₁],
//!    [B₁ᵀ, D₁₁ᵀ, −γI]]` (discrete, eq. 24), and M_S the dual (eq. 25).
//!    R, S are bounded by `R, S ⪯ ρI` ([`HinfsynOptions::bound`]): LMI optima
//!    are only approached as ‖R‖, ‖S‖ grow, so the bound keeps the problem
//!    well posed.
//! 2. **Better-conditioned R, S**: at γ₁ = γ*(1 + δ) ([`HinfsynOptions::backoff`])
//!    the LMIs are solved again, now maximising t in `[[R, I], [I, S]] ⪰ tI`,
//!    which keeps I − RS far from singular.
//! 3. **Controller reconstruction** (the standard two-step reconstruction of
//!    Gahinet & Apkarian §4.3, used instead of the explicit formulas (27)–(31)
//!    of seed 002, which need the same factorisation and are more fragile near
//!    the optimum): factor I − RS = MNᵀ by an SVD (balanced M, N), form the
//!    closed-loop Lyapunov matrix X_cl = Π₂Π₁⁻¹ with Π₁ = [[R, I], [Mᵀ, 0]],
//!    Π₂ = [[I, S], [0, Nᵀ]], and solve the closed-loop bounded-real LMI —
//!    affine in Θ = [[A_K, B_K], [C_K, D_K]] once X_cl is fixed — at γ₁,
//!    maximising its margin τ (L(Θ) ⪯ −τI) so the controller sits well inside
//!    the feasible set rather than on its boundary. Discrete plants use the
//!    Schur form `[[−X⁻¹, A_cl, B_cl, 0], [A_clᵀ, −X, 0, C_clᵀ],
//!    [B_clᵀ, 0, −γI, D_clᵀ], [0, C_cl, D_cl, −γI]]`. The LMI is written after
//!    the exact congruence by X^{±1/2} (closed-loop coordinates with X = I),
//!    which keeps it well scaled when cond(X) is large.
//! 4. **D₂₂ ≠ 0** is removed exactly: design K̃ for the plant with D₂₂ = 0
//!    and return K = K̃(I + D₂₂K̃)⁻¹.
//! 5. **Self-check**: the closed loop F_l(P, K) is formed with statespace
//!    `lft_lower`, its poles are checked and its H∞ norm computed with
//!    statespace `hinf_norm`; it must be ≤ γ(1 + [`HinfsynOptions::check_tol`]).
//!
//! Unlike the Riccati formulas, nothing here needs D₁₂ of full column rank,
//! D₂₁ of full row rank or G₁₂ / G₂₁ free of zeros on the stability boundary.
//!
//! # Numerical aspects
//!
//! Three SDPs of O(n²) unknowns (interior point, clarabel). The reported γ is
//! γ₁ = γ*(1 + δ), certified by the strictly feasible reconstruction LMI
//! (≥ the true closed-loop norm, which is also reported).
//!
//! # Errors
//!
//! Dimension errors for inconsistent `nmeas` / `ncon`; [`Error::Infeasible`]
//! when no stabilising controller exists ((A, B₂) not stabilisable or
//! (C₂, A) not detectable make the LMIs infeasible); [`Error::SelfCheckFailed`]
//! if the reconstructed controller does not meet its own bound.
//!
//! # References
//!
//! P. Gahinet, P. Apkarian, "A linear matrix inequality approach to H∞
//! control", Int. J. Robust Nonlinear Control 4 (1994) 421–448.
//! P. Gahinet, "Explicit controller formulas for LMI-based H∞ synthesis",
//! Automatica 32 (1996) 1007–1014. Seed 002 (Kim, Hwang, Lee 1999) §IV.2,
//! eqs. (23)–(31).

use crate::brl::{c, stability_measure};
use crate::sdp::{Expr, Problem, Settings};
use crate::Error;
use nalgebra::DMatrix;
use statespace::linalg::{inverse, null_space, svd};
use statespace::{StateSpace, TimeDomain};

/// Options of [`hinfsyn_lmi`].
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct HinfsynOptions {
    /// Bound ρ in R ⪯ ρI, S ⪯ ρI (default 1e6).
    pub bound: f64,
    /// Relative γ back-off δ for the reconstruction (default 1.5e-4).
    pub backoff: f64,
    /// Relative tolerance of the self-check ‖T‖∞ ≤ γ(1 + tol) (default 1e-4).
    pub check_tol: f64,
    /// Solver settings.
    pub settings: Settings,
}

impl Default for HinfsynOptions {
    fn default() -> Self {
        HinfsynOptions {
            bound: 1e4,
            backoff: 1.5e-4,
            check_tol: 1e-4,
            settings: Settings::default().with_tolerance(1e-8),
        }
    }
}

impl HinfsynOptions {
    /// Sets the bound ρ on ‖R‖, ‖S‖.
    pub fn with_bound(mut self, rho: f64) -> Self {
        self.bound = rho;
        self
    }
    /// Sets the relative γ back-off used for the reconstruction.
    pub fn with_backoff(mut self, delta: f64) -> Self {
        self.backoff = delta;
        self
    }
    /// Sets the solver settings.
    pub fn with_settings(mut self, s: Settings) -> Self {
        self.settings = s;
        self
    }
}

/// Result of [`hinfsyn_lmi`].
#[derive(Clone, Debug)]
pub struct HinfsynLmi {
    /// The controller u = K y (same time domain as the plant, n states).
    pub k: StateSpace,
    /// Certified closed-loop bound γ from the reconstruction LMI.
    pub gamma: f64,
    /// Optimum of the R, S problem (step 1): the LMI estimate of γ_opt.
    pub gamma_lmi: f64,
    /// ‖F_l(P, K)‖∞ computed by statespace `hinf_norm`.
    pub achieved_norm: f64,
    /// The closed loop F_l(P, K) from w to z.
    pub closed_loop: StateSpace,
    /// R of step 2.
    pub r: DMatrix<f64>,
    /// S of step 2.
    pub s: DMatrix<f64>,
    /// Margin t of `[[R, I], [I, S]] ⪰ tI` achieved in step 2.
    pub coupling_margin: f64,
    /// Margin τ of the reconstruction LMI L(Θ) ⪯ −τI at γ (step 3).
    pub lmi_margin: f64,
    /// Interior-point iterations of the three SDPs.
    pub iterations: [u32; 3],
}

struct Parts {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d11: DMatrix<f64>,
    d12: DMatrix<f64>,
    d21: DMatrix<f64>,
    d22: DMatrix<f64>,
}

fn split(p: &StateSpace, nmeas: usize, ncon: usize) -> Result<Parts, Error> {
    let (m, q) = (p.ninputs(), p.noutputs());
    if ncon == 0 || ncon >= m {
        return Err(Error::InvalidArgument {
            what: "ncon",
            detail: format!(
                "{ncon} controls but the plant has {m} inputs (need 0 < ncon < inputs)"
            ),
        });
    }
    if nmeas == 0 || nmeas >= q {
        return Err(Error::InvalidArgument {
            what: "nmeas",
            detail: format!(
                "{nmeas} measurements but the plant has {q} outputs (need 0 < nmeas < outputs)"
            ),
        });
    }
    let (m1, p1) = (m - ncon, q - nmeas);
    let (a, b, cc, d) = (p.a(), p.b(), p.c(), p.d());
    if a.iter()
        .chain(b.iter())
        .chain(cc.iter())
        .chain(d.iter())
        .any(|x| !x.is_finite())
    {
        return Err(Error::NonFinite {
            what: "plant matrices",
        });
    }
    Ok(Parts {
        a: a.clone(),
        b1: b.columns(0, m1).into_owned(),
        b2: b.columns(m1, ncon).into_owned(),
        c1: cc.rows(0, p1).into_owned(),
        c2: cc.rows(p1, nmeas).into_owned(),
        d11: d.view((0, 0), (p1, m1)).into_owned(),
        d12: d.view((0, m1), (p1, ncon)).into_owned(),
        d21: d.view((p1, 0), (nmeas, m1)).into_owned(),
        d22: d.view((p1, m1), (nmeas, ncon)).into_owned(),
    })
}

fn blockdiag(a: &DMatrix<f64>, k: usize) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + k, a.ncols() + k);
    out.view_mut((0, 0), a.shape()).copy_from(a);
    for i in 0..k {
        out[(a.nrows() + i, a.ncols() + i)] = 1.0;
    }
    out
}

fn hstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((0, a.ncols()), b.shape()).copy_from(b);
    out
}

fn vstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    hstack(&a.transpose(), &b.transpose()).transpose()
}

/// The R, S LMIs of step 1/2 added to `prob`; returns (R, S, γ-expression).
fn add_rs_lmis(
    prob: &mut Problem,
    pp: &Parts,
    discrete: bool,
    gamma: &Expr,
    nr: &DMatrix<f64>,
    ns: &DMatrix<f64>,
    slack: Option<&Expr>,
) -> Result<(crate::Var, crate::Var), Error> {
    let n = pp.a.nrows();
    let (p1, m1) = (pp.c1.nrows(), pp.b1.ncols());
    let rv = prob.symmetric(n);
    let sv = prob.symmetric(n);
    let (r, s) = (rv.expr(), sv.expr());
    let gi = |k: usize| gamma.times_matrix(&DMatrix::identity(k, k));
    let (a, b1, c1, d11) = (&pp.a, &pp.b1, &pp.c1, &pp.d11);
    let mr = if discrete {
        let ara = (r.congruence(&a.transpose())? - r.clone())?;
        let arc = r.lmul(a)?.rmul(&c1.transpose())?;
        let crc = (r.congruence(&c1.transpose())? - gi(p1)?)?;
        Expr::block(&[
            vec![Some(ara), Some(arc.clone()), c(b1)],
            vec![Some(arc.t()), Some(crc), c(d11)],
            vec![c(&b1.transpose()), c(&d11.transpose()), Some(-gi(m1)?)],
        ])?
    } else {
        let ar = r.lmul(a)?.sym2()?;
        let rc = r.rmul(&c1.transpose())?;
        Expr::block(&[
            vec![Some(ar), Some(rc.clone()), c(b1)],
            vec![Some(rc.t()), Some(-gi(p1)?), c(d11)],
            vec![c(&b1.transpose()), c(&d11.transpose()), Some(-gi(m1)?)],
        ])?
    };
    let ms = if discrete {
        let asa = (s.congruence(a)? - s.clone())?;
        let asb = s.lmul(&a.transpose())?.rmul(b1)?;
        let bsb = (s.congruence(b1)? - gi(m1)?)?;
        Expr::block(&[
            vec![Some(asa), Some(asb.clone()), c(&c1.transpose())],
            vec![Some(asb.t()), Some(bsb), c(&d11.transpose())],
            vec![c(c1), c(d11), Some(-gi(p1)?)],
        ])?
    } else {
        let sa = s.rmul(a)?.sym2()?;
        let sb = s.rmul(b1)?;
        Expr::block(&[
            vec![Some(sa), Some(sb.clone()), c(&c1.transpose())],
            vec![Some(sb.t()), Some(-gi(m1)?), c(&d11.transpose())],
            vec![c(c1), c(d11), Some(-gi(p1)?)],
        ])?
    };
    let lr = mr.congruence(&blockdiag(nr, m1))?;
    let ls = ms.congruence(&blockdiag(ns, p1))?;
    match slack {
        // L + t·I ⪯ 0: the LMIs hold with margin t
        Some(t) => {
            let (kr, ks) = (lr.rows(), ls.rows());
            prob.negative_semidefinite(&(lr + t.times_matrix(&DMatrix::identity(kr, kr))?)?)?;
            prob.negative_semidefinite(&(ls + t.times_matrix(&DMatrix::identity(ks, ks))?)?)?;
        }
        None => {
            prob.negative_semidefinite(&lr)?;
            prob.negative_semidefinite(&ls)?;
        }
    }
    Ok((rv, sv))
}

/// Solves; on a numerical stall (clarabel's "insufficient progress" near the
/// boundary of the feasible set) retries once with 100× looser tolerances.
fn solve_robust(prob: &Problem, settings: &Settings) -> Result<crate::Solution, Error> {
    match prob.solve(settings) {
        Err(Error::SolverFailed {
            kind: crate::FailureKind::Numerical,
            ..
        }) => {
            let mut loose = settings.clone();
            loose.tol_gap_abs *= 100.0;
            loose.tol_gap_rel *= 100.0;
            loose.tol_feas *= 100.0;
            prob.solve(&loose)
        }
        other => other,
    }
}

/// LMI H∞ synthesis with default options; `nmeas` measurements (last outputs)
/// and `ncon` controls (last inputs), MATLAB's `hinfsyn(P, nmeas, ncon)` order.
pub fn hinfsyn_lmi(p: &StateSpace, nmeas: usize, ncon: usize) -> Result<HinfsynLmi, Error> {
    hinfsyn_lmi_with(p, nmeas, ncon, &HinfsynOptions::default())
}

/// [`hinfsyn_lmi`] with options.
pub fn hinfsyn_lmi_with(
    p: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &HinfsynOptions,
) -> Result<HinfsynLmi, Error> {
    let pp = split(p, nmeas, ncon)?;
    let n = pp.a.nrows();
    let discrete = p.is_discrete();
    let (p1, m1) = (pp.c1.nrows(), pp.b1.ncols());
    let (p2, m2) = (nmeas, ncon);
    if n == 0 {
        return Err(Error::InvalidArgument {
            what: "plant",
            detail: "static plants (no states) are not supported".into(),
        });
    }
    let nr = null_space(&hstack(&pp.b2.transpose(), &pp.d12.transpose()), None)?;
    let ns = null_space(&hstack(&pp.c2, &pp.d21), None)?;
    let rho = opts.bound;
    let eye = DMatrix::<f64>::identity(n, n);

    // ---- step 1: minimise γ ------------------------------------------------
    let mut prob = Problem::new();
    let g = prob.scalar();
    let (rv, sv) = add_rs_lmis(&mut prob, &pp, discrete, &g.expr(), &nr, &ns, None)?;
    let coupling = |r: &Expr, s: &Expr| {
        Expr::block(&[
            vec![Some(r.clone()), c(&eye)],
            vec![c(&eye), Some(s.clone())],
        ])
    };
    prob.positive_semidefinite(&coupling(&rv.expr(), &sv.expr())?)?;
    let bnd = Expr::identity(n, rho);
    prob.positive_semidefinite(&(bnd.clone() - rv.expr())?)?;
    prob.positive_semidefinite(&(bnd.clone() - sv.expr())?)?;
    prob.positive_semidefinite(&g.expr())?;
    prob.minimize(&g.expr())?;
    let sol1 = solve_robust(&prob, &opts.settings)?;
    let gamma_lmi = sol1.scalar(&g);

    // ---- step 2: at γ₁ = γ*(1 + δ), maximise the coupling margin -----------
    let gamma1 = gamma_lmi * (1.0 + opts.backoff);
    let mut prob = Problem::new();
    let t = prob.scalar();
    let (rv, sv) = add_rs_lmis(
        &mut prob,
        &pp,
        discrete,
        &Expr::constant(DMatrix::from_element(1, 1, gamma1)),
        &nr,
        &ns,
        Some(&t.expr()),
    )?;
    let cp = (coupling(&rv.expr(), &sv.expr())?
        - t.expr().times_matrix(&DMatrix::identity(2 * n, 2 * n))?)?;
    prob.positive_semidefinite(&cp)?;
    prob.positive_semidefinite(&(bnd.clone() - rv.expr())?)?;
    prob.positive_semidefinite(&(bnd - sv.expr())?)?;
    prob.minimize(&(-t.expr()))?;
    let sol2 = solve_robust(&prob, &opts.settings)?;
    let (r, s) = (sol2.value(&rv), sol2.value(&sv));
    let coupling_margin = sol2.scalar(&t);

    // ---- step 3: X_cl from R, S, then the closed-loop BRL in Θ -------------
    let irs = &eye - &r * &s;
    let d = svd(&irs)?;
    let sq = d.s.map(|x| x.sqrt());
    let mm = &d.u * DMatrix::from_diagonal(&sq);
    let nn = &d.v * DMatrix::from_diagonal(&sq);
    let pi1 = vstack(
        &hstack(&r, &eye),
        &hstack(&mm.transpose(), &DMatrix::zeros(n, n)),
    );
    let pi2 = vstack(
        &hstack(&eye, &s),
        &hstack(&DMatrix::zeros(n, n), &nn.transpose()),
    );
    let x = pi2 * inverse(&pi1)?;
    let x = (&x + x.transpose()) * 0.5;
    let nk = n;
    let ncl = n + nk;
    // closed-loop data, affine in Θ = [[A_K, B_K], [C_K, D_K]]
    let mut a0 = DMatrix::zeros(ncl, ncl);
    a0.view_mut((0, 0), (n, n)).copy_from(&pp.a);
    let mut b0 = DMatrix::zeros(ncl, nk + m2);
    b0.view_mut((0, nk), (n, m2)).copy_from(&pp.b2);
    b0.view_mut((n, 0), (nk, nk)).fill_with_identity();
    let mut c0 = DMatrix::zeros(nk + p2, ncl);
    c0.view_mut((0, n), (nk, nk)).fill_with_identity();
    c0.view_mut((nk, 0), (p2, n)).copy_from(&pp.c2);
    let b1e = vstack(&pp.b1, &DMatrix::zeros(nk, m1));
    let d21e = vstack(&DMatrix::zeros(nk, m1), &pp.d21);
    let c1e = hstack(&pp.c1, &DMatrix::zeros(p1, nk));
    let d12e = hstack(&DMatrix::zeros(p1, nk), &pp.d12);

    let mut prob = Problem::new();
    let th = prob.full(nk + m2, nk + p2);
    let tau = prob.scalar();
    let g3 = Expr::constant(DMatrix::from_element(1, 1, gamma1));
    let the = th.expr();
    let acl = (Expr::constant(a0) + the.lmul(&b0)?.rmul(&c0)?)?;
    let bcl = (Expr::constant(b1e) + the.lmul(&b0)?.rmul(&d21e)?)?;
    let ccl = (Expr::constant(c1e) + the.lmul(&d12e)?.rmul(&c0)?)?;
    let dcl = (Expr::constant(pp.d11.clone()) + the.lmul(&d12e)?.rmul(&d21e)?)?;
    let gi = |k: usize| g3.times_matrix(&DMatrix::identity(k, k));
    // Congruence by X^{±1/2} (an exact reformulation): the LMI is then
    // written in closed-loop coordinates where X = I, which keeps its
    // constant part well conditioned even when cond(X) is 1e8.
    let (xe, xv) = statespace::linalg::sym_eigen(&x)?;
    if xe.min() <= 0.0 {
        return Err(Error::SelfCheckFailed {
            detail: format!(
                "closed-loop Lyapunov matrix from R, S is not positive definite (λmin = {:e})",
                xe.min()
            ),
        });
    }
    let xh = &xv * DMatrix::from_diagonal(&xe.map(|v| v.sqrt())) * xv.transpose();
    let xmh = &xv * DMatrix::from_diagonal(&xe.map(|v| 1.0 / v.sqrt())) * xv.transpose();
    let at = acl.lmul(&xh)?.rmul(&xmh)?;
    let bt = bcl.lmul(&xh)?;
    let ct = ccl.rmul(&xmh)?;
    let lmi = if discrete {
        let i = DMatrix::<f64>::identity(ncl, ncl);
        Expr::block(&[
            vec![c(&(-&i)), Some(at.clone()), Some(bt.clone()), None],
            vec![Some(at.t()), c(&(-&i)), None, Some(ct.t())],
            vec![Some(bt.t()), None, Some(-gi(m1)?), Some(dcl.t())],
            vec![None, Some(ct), Some(dcl), Some(-gi(p1)?)],
        ])?
    } else {
        Expr::block(&[
            vec![Some(at.sym2()?), Some(bt.clone()), Some(ct.t())],
            vec![Some(bt.t()), Some(-gi(m1)?), Some(dcl.t())],
            vec![Some(ct), Some(dcl), Some(-gi(p1)?)],
        ])?
    };
    let nl = lmi.rows();
    prob.negative_semidefinite(&(lmi + tau.expr().times_matrix(&DMatrix::identity(nl, nl))?)?)?;
    prob.minimize(&(-tau.expr()))?;
    let sol3 = solve_robust(&prob, &opts.settings)?;
    let lmi_margin = sol3.scalar(&tau);
    if !(lmi_margin > 0.0) {
        return Err(Error::SelfCheckFailed {
            detail: format!(
                "reconstruction LMI at γ = {gamma1} has no strictly feasible controller (margin {lmi_margin:e})"
            ),
        });
    }
    let gamma = gamma1;
    let theta = sol3.value(&th);
    let ak = theta.view((0, 0), (nk, nk)).into_owned();
    let bk = theta.view((0, nk), (nk, p2)).into_owned();
    let ck = theta.view((nk, 0), (m2, nk)).into_owned();
    let dk = theta.view((nk, nk), (m2, p2)).into_owned();

    // ---- D22 ≠ 0: K = K̃ (I + D22 K̃)⁻¹ ---------------------------------------
    let (ak, bk, ck, dk) = if pp.d22.iter().any(|&v| v != 0.0) {
        let mi = inverse(&(DMatrix::identity(m2, m2) + &dk * &pp.d22))?;
        let bd = &bk * &pp.d22 * &mi;
        (&ak - &bd * &ck, &bk - &bd * &dk, &mi * &ck, &mi * &dk)
    } else {
        (ak, bk, ck, dk)
    };
    let domain = p.domain();
    let k = StateSpace::with_domain(ak, bk, ck, dk, domain)?;

    // ---- self-check ---------------------------------------------------------
    let cl = statespace::lft_lower(p, &k, ncon, nmeas)?;
    let meas = stability_measure(cl.a(), discrete)?;
    let stable = if matches!(domain, TimeDomain::Discrete { .. }) {
        meas < 1.0
    } else {
        meas < 0.0
    };
    if !stable {
        return Err(Error::SelfCheckFailed {
            detail: format!("closed loop not stable: spectral measure {meas:e}"),
        });
    }
    let achieved = statespace::hinf_norm(&cl)?.value;
    if achieved > gamma * (1.0 + opts.check_tol) {
        return Err(Error::SelfCheckFailed {
            detail: format!(
                "closed-loop H∞ norm {achieved} exceeds the certified γ = {gamma} by more than {}",
                opts.check_tol
            ),
        });
    }
    Ok(HinfsynLmi {
        k,
        gamma,
        gamma_lmi,
        achieved_norm: achieved,
        closed_loop: cl,
        r,
        s,
        coupling_margin,
        lmi_margin,
        iterations: [sol1.iterations, sol2.iterations, sol3.iterations],
    })
}
