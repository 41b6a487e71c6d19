//! Interconnection of state-space models: series, parallel, feedback,
//! append, channel selection, linear fractional transformations and the
//! Redheffer star product.
//!
//! # What it computes
//! State-space realisations of block-diagram algebra, named after MATLAB:
//! [`series`] (`g2·g1`), [`mul`] (`g1·g2`), [`parallel`]/[`add`] (`g1 + g2`),
//! [`neg`], [`feedback`] (`G (I ∓ K G)⁻¹`), [`append`] (block diagonal),
//! [`select`] (sub-system or re-ordering of channels), [`lft_lower`] (a
//! generalised plant closed by a controller), [`lft_upper`] (an uncertainty
//! block closing the first channels), [`star`] (Redheffer star product),
//! [`scale_inputs`], [`scale_outputs`] and [`transpose`].
//!
//! # Method
//! Every closed loop is obtained from one kernel: append the subsystems,
//! then eliminate the internal signals `v = y_int` from
//! `v = C_i x + D_ie w + D_ii v`, i.e. `v = (I − D_ii)⁻¹ (C_i x + D_ie w)`,
//! which gives `A + B_i F C_i`, `B_e + B_i F D_ie`, `C_e + D_ei F C_i`,
//! `D_ee + D_ei F D_ie` with `F = (I − D_ii)⁻¹`. The states of the result are
//! the states of the first operand followed by those of the second.
//!
//! # Numerical aspects
//! No state transformation is applied (the realisations are not minimal;
//! use `minreal` afterwards if needed). The only inversion is of
//! `I − D_ii`; its reciprocal condition is checked.
//!
//! # Errors
//! [`Error::DomainMismatch`] when the operands live in different time domains
//! (checked with [`crate::TimeDomain::common`]); [`Error::DimensionMismatch`]
//! naming the sizes that do not fit; [`Error::InvalidArgument`] for channel
//! indices out of range or non-finite scale factors; [`Error::IllPosed`] when
//! the algebraic loop cannot be solved (`I ± D₁D₂`, resp. `I − D₂₂D_K`,
//! singular).
//!
//! # References
//! - K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, 1996,
//!   §3.6 (interconnections), §10 (LFTs and the star product).
//! - MATLAB Control System Toolbox: `series`, `parallel`, `feedback`,
//!   `append`, `lft`.

use crate::{linalg, Error, Result, SignalNames, StateSpace, TimeDomain};
use nalgebra::DMatrix;

/// Sign of the feedback connection in [`feedback`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u = r − K y` (the usual negative feedback).
    Negative,
    /// `u = r + K y`.
    Positive,
}

fn common(g1: &StateSpace, g2: &StateSpace) -> Result<TimeDomain> {
    g1.domain().common(&g2.domain())
}

fn block_diag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (r1, c1) = a.shape();
    let (r2, c2) = b.shape();
    let mut m = DMatrix::zeros(r1 + r2, c1 + c2);
    m.view_mut((0, 0), (r1, c1)).copy_from(a);
    m.view_mut((r1, c1), (r2, c2)).copy_from(b);
    m
}

fn pick(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

/// Closes internal loops of `s`: input `int_in[k]` is driven by output
/// `int_out[k]`; the result has inputs `ext_in` and outputs `ext_out`.
fn close(
    what: &'static str,
    s: &StateSpace,
    ext_in: &[usize],
    int_in: &[usize],
    ext_out: &[usize],
    int_out: &[usize],
) -> Result<StateSpace> {
    let n = s.nstates();
    let all: Vec<usize> = (0..n).collect();
    let (a, b, c, d) = (s.a(), s.b(), s.c(), s.d());
    let bi = pick(b, &all, int_in);
    let be = pick(b, &all, ext_in);
    let ci = pick(c, int_out, &all);
    let ce = pick(c, ext_out, &all);
    let dii = pick(d, int_out, int_in);
    let die = pick(d, int_out, ext_in);
    let dei = pick(d, ext_out, int_in);
    let dee = pick(d, ext_out, ext_in);
    let q = int_in.len();
    let imd = DMatrix::identity(q, q) - &dii;
    let f = linalg::inverse(&imd).map_err(|e| Error::IllPosed {
        what,
        detail: match e {
            Error::Singular { rcond, .. } => format!(
                "the algebraic loop matrix I - D_loop is singular (reciprocal pivot ratio {rcond:e})"
            ),
            other => other.to_string(),
        },
    })?;
    let fci = &f * &ci;
    let fdie = &f * &die;
    StateSpace::with_domain(
        a + &bi * &fci,
        be + &bi * &fdie,
        ce + &dei * &fci,
        dee + &dei * &fdie,
        s.domain(),
    )
    .map_err(|e| match e {
        // Overflow in the loop elimination: report it as an ill-posed loop.
        Error::NonFinite { .. } => Error::IllPosed {
            what,
            detail: "closed-loop matrices overflow (nearly singular loop)".into(),
        },
        other => other,
    })
}

/// Series connection `y = G₂ G₁ u`: the outputs of `g1` drive the inputs of
/// `g2` (MATLAB `series(g1, g2)`). States: those of g1, then g2.
pub fn series(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    let dom = common(g1, g2)?;
    if g2.ninputs() != g1.noutputs() {
        return Err(Error::DimensionMismatch {
            what:
                "series: inputs of g2 must equal outputs of g1 (expected = g1 outputs x g1 inputs)",
            expected: (g1.noutputs(), g1.ninputs()),
            got: (g2.ninputs(), g2.noutputs()),
        });
    }
    let (n1, n2) = (g1.nstates(), g2.nstates());
    let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
    a.view_mut((0, 0), (n1, n1)).copy_from(g1.a());
    a.view_mut((n1, n1), (n2, n2)).copy_from(g2.a());
    a.view_mut((n1, 0), (n2, n1)).copy_from(&(g2.b() * g1.c()));
    let mut b = DMatrix::zeros(n1 + n2, g1.ninputs());
    b.view_mut((0, 0), (n1, g1.ninputs())).copy_from(g1.b());
    b.view_mut((n1, 0), (n2, g1.ninputs()))
        .copy_from(&(g2.b() * g1.d()));
    let mut c = DMatrix::zeros(g2.noutputs(), n1 + n2);
    c.view_mut((0, 0), (g2.noutputs(), n1))
        .copy_from(&(g2.d() * g1.c()));
    c.view_mut((0, n1), (g2.noutputs(), n2)).copy_from(g2.c());
    StateSpace::with_domain(a, b, c, g2.d() * g1.d(), dom)
}

/// Product `G₁ G₂` (the outputs of `g2` drive `g1`), i.e. `series(g2, g1)`.
pub fn mul(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    series(g2, g1)
}

/// Parallel connection `G₁ + G₂` (same input, outputs summed; MATLAB
/// `parallel`). States: those of g1, then g2.
pub fn parallel(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    let dom = common(g1, g2)?;
    if (g1.noutputs(), g1.ninputs()) != (g2.noutputs(), g2.ninputs()) {
        return Err(Error::DimensionMismatch {
            what: "parallel: g2 (outputs x inputs) must match g1",
            expected: (g1.noutputs(), g1.ninputs()),
            got: (g2.noutputs(), g2.ninputs()),
        });
    }
    let a = block_diag(g1.a(), g2.a());
    let mut b = DMatrix::zeros(a.nrows(), g1.ninputs());
    b.view_mut((0, 0), g1.b().shape()).copy_from(g1.b());
    b.view_mut((g1.nstates(), 0), g2.b().shape())
        .copy_from(g2.b());
    let mut c = DMatrix::zeros(g1.noutputs(), a.nrows());
    c.view_mut((0, 0), g1.c().shape()).copy_from(g1.c());
    c.view_mut((0, g1.nstates()), g2.c().shape())
        .copy_from(g2.c());
    StateSpace::with_domain(a, b, c, g1.d() + g2.d(), dom)
}

/// Sum `G₁ + G₂` (same as [`parallel`]).
pub fn add(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    parallel(g1, g2)
}

/// Negation `−G`.
pub fn neg(g: &StateSpace) -> StateSpace {
    let out = StateSpace::with_domain(g.a().clone(), g.b().clone(), -g.c(), -g.d(), g.domain());
    match out.and_then(|s| s.with_names(g.names().clone())) {
        Ok(s) => s,
        // Negation cannot break the (already checked) invariants.
        Err(_) => g.clone(),
    }
}

/// Block-diagonal append: inputs `[u₁; u₂]`, outputs `[y₁; y₂]` (MATLAB
/// `append`).
pub fn append(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    let dom = common(g1, g2)?;
    StateSpace::with_domain(
        block_diag(g1.a(), g2.a()),
        block_diag(g1.b(), g2.b()),
        block_diag(g1.c(), g2.c()),
        block_diag(g1.d(), g2.d()),
        dom,
    )
}

/// Feedback connection: closed loop from `r` to `y` with `y = G u`,
/// `u = r ∓ K y` (`FeedbackSign::Negative` gives `G (I + K G)⁻¹`), MATLAB
/// `feedback(g, k, sign)`. `k` must have g's outputs as inputs and g's
/// inputs as outputs. States: those of g, then k.
///
/// ```
/// use nalgebra::dmatrix;
/// use statespace::{feedback, FeedbackSign, StateSpace, TimeDomain};
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
/// let k = StateSpace::gain(dmatrix![3.0], TimeDomain::Continuous).unwrap();
/// let cl = feedback(&g, &k, FeedbackSign::Negative).unwrap();
/// assert_eq!(cl.a()[(0, 0)], -4.0); // 1/(s+1) with gain 3: pole at -4
/// ```
pub fn feedback(g: &StateSpace, k: &StateSpace, sign: FeedbackSign) -> Result<StateSpace> {
    let dom = common(g, k)?;
    let (p, m) = (g.noutputs(), g.ninputs());
    if (k.ninputs(), k.noutputs()) != (p, m) {
        return Err(Error::DimensionMismatch {
            what: "feedback: k must be (inputs of g) x (outputs of g)",
            expected: (m, p),
            got: (k.noutputs(), k.ninputs()),
        });
    }
    let s = match sign {
        FeedbackSign::Negative => -1.0,
        FeedbackSign::Positive => 1.0,
    };
    // Augmented system: inputs [r (m); u_g (m); u_k (p)], outputs
    // [y_g (p); s·y_k (m)].
    let (ng, nk) = (g.nstates(), k.nstates());
    let n = ng + nk;
    let mut b = DMatrix::zeros(n, 2 * m + p);
    b.view_mut((0, 0), (ng, m)).copy_from(g.b());
    b.view_mut((0, m), (ng, m)).copy_from(g.b());
    b.view_mut((ng, 2 * m), (nk, p)).copy_from(k.b());
    let mut c = DMatrix::zeros(p + m, n);
    c.view_mut((0, 0), (p, ng)).copy_from(g.c());
    c.view_mut((p, ng), (m, nk)).copy_from(&(k.c() * s));
    let mut d = DMatrix::zeros(p + m, 2 * m + p);
    d.view_mut((0, 0), (p, m)).copy_from(g.d());
    d.view_mut((0, m), (p, m)).copy_from(g.d());
    d.view_mut((p, 2 * m), (m, p)).copy_from(&(k.d() * s));
    let aug = StateSpace::with_domain(block_diag(g.a(), k.a()), b, c, d, dom)?;
    let ext_in: Vec<usize> = (0..m).collect();
    let int_in: Vec<usize> = (m..2 * m + p).collect();
    let ext_out: Vec<usize> = (0..p).collect();
    // u_g ← s·y_k (outputs p..p+m), u_k ← y_g (outputs 0..p)
    let int_out: Vec<usize> = (p..p + m).chain(0..p).collect();
    close("feedback", &aug, &ext_in, &int_in, &ext_out, &int_out)
}

fn check_indices(what: &'static str, idx: &[usize], len: usize) -> Result<()> {
    match idx.iter().find(|&&i| i >= len) {
        Some(&i) => Err(Error::InvalidArgument {
            what,
            detail: format!("channel index {i} out of range (the model has {len})"),
        }),
        None => Ok(()),
    }
}

/// The sub-system from the listed inputs to the listed outputs, in the order
/// given (indices may repeat; an empty list gives no channels). Signal names
/// follow the selection.
pub fn select(sys: &StateSpace, inputs: &[usize], outputs: &[usize]) -> Result<StateSpace> {
    check_indices("inputs", inputs, sys.ninputs())?;
    check_indices("outputs", outputs, sys.noutputs())?;
    let n = sys.nstates();
    let all: Vec<usize> = (0..n).collect();
    let out = StateSpace::with_domain(
        sys.a().clone(),
        pick(sys.b(), &all, inputs),
        pick(sys.c(), outputs, &all),
        pick(sys.d(), outputs, inputs),
        sys.domain(),
    )?;
    let nm = sys.names();
    let names = SignalNames {
        inputs: if nm.inputs.is_empty() {
            Vec::new()
        } else {
            inputs.iter().map(|&i| nm.inputs[i].clone()).collect()
        },
        outputs: if nm.outputs.is_empty() {
            Vec::new()
        } else {
            outputs.iter().map(|&i| nm.outputs[i].clone()).collect()
        },
        states: nm.states.clone(),
    };
    out.with_names(names)
}

/// Lower LFT `F_l(P, K)`: the last `nu` inputs of `p` are driven by the
/// outputs of `k`, and the last `ny` outputs of `p` drive the inputs of `k`
/// (`u = K y`, positive feedback convention as in MATLAB `lft`). The result
/// maps the remaining inputs `w` to the remaining outputs `z`: closing a
/// generalised plant with a controller. States: those of p, then k.
///
/// Errors: [`Error::DimensionMismatch`] when `k` is not nu×ny or nu/ny exceed
/// p's channels; [`Error::IllPosed`] when `I − D₂₂ D_K` is singular.
pub fn lft_lower(p: &StateSpace, k: &StateSpace, nu: usize, ny: usize) -> Result<StateSpace> {
    common(p, k)?;
    let (pm, pp) = (p.ninputs(), p.noutputs());
    if nu > pm || ny > pp {
        return Err(Error::DimensionMismatch {
            what: "lft_lower: (ny, nu) must not exceed (outputs, inputs) of p",
            expected: (pp, pm),
            got: (ny, nu),
        });
    }
    if (k.noutputs(), k.ninputs()) != (nu, ny) {
        return Err(Error::DimensionMismatch {
            what: "lft_lower: k must have nu outputs and ny inputs",
            expected: (nu, ny),
            got: (k.noutputs(), k.ninputs()),
        });
    }
    let aug = append(p, k)?;
    let ext_in: Vec<usize> = (0..pm - nu).collect();
    let int_in: Vec<usize> = (pm - nu..pm + ny).collect();
    let ext_out: Vec<usize> = (0..pp - ny).collect();
    let int_out: Vec<usize> = (pp..pp + nu).chain(pp - ny..pp).collect();
    close("lft_lower", &aug, &ext_in, &int_in, &ext_out, &int_out)
}

/// Upper LFT `F_u(P, Δ)`: the outputs of `delta` drive the first `nu`
/// inputs of `p`, and the first `ny` outputs of `p` drive the inputs of
/// `delta`. The result maps the remaining (last) inputs of p to its
/// remaining outputs. States: those of p, then delta.
///
/// Errors as in [`lft_lower`] (ill-posed when `I − D₁₁ D_Δ` is singular).
pub fn lft_upper(delta: &StateSpace, p: &StateSpace, nu: usize, ny: usize) -> Result<StateSpace> {
    common(p, delta)?;
    let (pm, pp) = (p.ninputs(), p.noutputs());
    if nu > pm || ny > pp {
        return Err(Error::DimensionMismatch {
            what: "lft_upper: (ny, nu) must not exceed (outputs, inputs) of p",
            expected: (pp, pm),
            got: (ny, nu),
        });
    }
    if (delta.noutputs(), delta.ninputs()) != (nu, ny) {
        return Err(Error::DimensionMismatch {
            what: "lft_upper: delta must have nu outputs and ny inputs",
            expected: (nu, ny),
            got: (delta.noutputs(), delta.ninputs()),
        });
    }
    let aug = append(p, delta)?;
    let ext_in: Vec<usize> = (nu..pm).collect();
    let int_in: Vec<usize> = (0..nu).chain(pm..pm + ny).collect();
    let ext_out: Vec<usize> = (ny..pp).collect();
    let int_out: Vec<usize> = (pp..pp + nu).chain(0..ny).collect();
    close("lft_upper", &aug, &ext_in, &int_in, &ext_out, &int_out)
}

/// Redheffer star product `P₁ ⋆ P₂`: the last `nu` inputs of `p1` are driven
/// by the first `nu` outputs of `p2`, and the last `ny` outputs of `p1` drive
/// the first `ny` inputs of `p2`. Inputs of the result: the first
/// `m₁ − nu` inputs of p1, then the last `m₂ − ny` inputs of p2; outputs: the
/// first `p₁ − ny` outputs of p1, then the last `p₂ − nu` outputs of p2.
/// With `p2` of exactly nu outputs and ny inputs it is [`lft_lower`].
pub fn star(p1: &StateSpace, p2: &StateSpace, nu: usize, ny: usize) -> Result<StateSpace> {
    common(p1, p2)?;
    let (m1, q1) = (p1.ninputs(), p1.noutputs());
    let (m2, q2) = (p2.ninputs(), p2.noutputs());
    if nu > m1 || ny > q1 {
        return Err(Error::DimensionMismatch {
            what: "star: (ny, nu) must not exceed (outputs, inputs) of p1",
            expected: (q1, m1),
            got: (ny, nu),
        });
    }
    if nu > q2 || ny > m2 {
        return Err(Error::DimensionMismatch {
            what: "star: (nu, ny) must not exceed (outputs, inputs) of p2",
            expected: (q2, m2),
            got: (nu, ny),
        });
    }
    let aug = append(p1, p2)?;
    let ext_in: Vec<usize> = (0..m1 - nu).chain(m1 + ny..m1 + m2).collect();
    let int_in: Vec<usize> = (m1 - nu..m1 + ny).collect();
    let ext_out: Vec<usize> = (0..q1 - ny).chain(q1 + nu..q1 + q2).collect();
    let int_out: Vec<usize> = (q1..q1 + nu).chain(q1 - ny..q1).collect();
    close("star", &aug, &ext_in, &int_in, &ext_out, &int_out)
}

fn check_scales(what: &'static str, s: &[f64], len: usize) -> Result<()> {
    if s.len() != len {
        return Err(Error::DimensionMismatch {
            what,
            expected: (len, 1),
            got: (s.len(), 1),
        });
    }
    if s.iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFinite { what });
    }
    Ok(())
}

/// `G · diag(s)`: input j scaled by `s[j]`.
pub fn scale_inputs(sys: &StateSpace, s: &[f64]) -> Result<StateSpace> {
    check_scales("input scale factors", s, sys.ninputs())?;
    let b = DMatrix::from_fn(sys.nstates(), s.len(), |i, j| sys.b()[(i, j)] * s[j]);
    let d = DMatrix::from_fn(sys.noutputs(), s.len(), |i, j| sys.d()[(i, j)] * s[j]);
    StateSpace::with_domain(sys.a().clone(), b, sys.c().clone(), d, sys.domain())?
        .with_names(sys.names().clone())
}

/// `diag(s) · G`: output i scaled by `s[i]`.
pub fn scale_outputs(sys: &StateSpace, s: &[f64]) -> Result<StateSpace> {
    check_scales("output scale factors", s, sys.noutputs())?;
    let c = DMatrix::from_fn(s.len(), sys.nstates(), |i, j| sys.c()[(i, j)] * s[i]);
    let d = DMatrix::from_fn(s.len(), sys.ninputs(), |i, j| sys.d()[(i, j)] * s[i]);
    StateSpace::with_domain(sys.a().clone(), sys.b().clone(), c, d, sys.domain())?
        .with_names(sys.names().clone())
}

/// The transposed system `Gᵀ = (Aᵀ, Cᵀ, Bᵀ, Dᵀ)` (the dual realisation).
pub fn transpose(sys: &StateSpace) -> Result<StateSpace> {
    StateSpace::with_domain(
        sys.a().transpose(),
        sys.c().transpose(),
        sys.b().transpose(),
        sys.d().transpose(),
        sys.domain(),
    )
}
