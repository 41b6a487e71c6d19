//! The H∞ servo problem (seed 002 §IV.1) for step references.
//!
//! # What it solves
//!
//! For a discrete plant G₀ (u → y) and a choice of tracked outputs y_t, find a
//! two-degree-of-freedom controller u = K₁r − K₂y that stabilises the loop,
//! keeps the weighted disturbance/robustness channel below γ, and tracks step
//! references r on y_t with zero steady-state error.
//!
//! # Method (the form implemented)
//!
//! SPEC §4's concrete form of the seed's modified generalised plant Ĝ
//! (eq. 21): one integrator of the tracking error per tracked output,
//! x_I(k+1) = x_I(k) + r(k) − y_t(k), is appended, and the controller
//! measures [y; x_I]. With r = 0 the generalised plant is seed 002 eq. (33)
//! plus the integrator:
//!
//! * q₁ = W₁·G₀u (multiplicative-uncertainty weight, W₁·I),
//! * q₂ = W₂·(w + G₀u) (disturbance weight, W₂·I),
//! * q₃ = ρ_I·x_I (optional; ρ_I = 0 drops it),
//! * measurements y = w + G₀u and x_I + ε·w_I, control u (ε =
//!   [`ServoOptions::integrator_noise`], a regulariser: with ε = 0 the LMI
//!   optimum is only approached as ‖S‖ → ∞).
//!
//! Ĝ has eigenvalues at z = 1 and its D₂₁ = [I; 0] has no full row rank, so the
//! Riccati formulas do not apply; K̂ = [K_y, K_I] comes from [`hinfsyn_lmi`].
//! The servo controller is K̂ with the integrator in front: states
//! [x_I; x_K], inputs [y; r], output u, i.e. u = K₁r − K₂y with
//! K₁ = K_I·1/(z − 1) and K₂ = −(K_y − K_I·E/(z − 1)), E selecting y_t.
//!
//! Equivalence with the seed's form: seed eq. (19)–(21) feed the controller
//! φ_r⁻¹(z)·y_t with φ_r⁻¹ = z/(z − 1) = 1 + 1/(z − 1) (eq. 20: M₁ = M₂ = I,
//! Σ = [I I; I 0]); our x_I channel is −1/(z − 1)·y_t, so the seed's
//! measurement is y_t − x_I, an invertible static recombination of ours
//! (y_t is measured too). Both define the same set of controllers; the test
//! `servo_plant_matches_seed_form` checks the transfer function identity.
//!
//! Zero steady-state error: once the loop is stable, x_I converges, so
//! r − y_t → 0 for any step r, whatever K̂ is (internal model principle).
//!
//! # Errors
//!
//! Continuous plant, bad tracked-output indices, weights that are not SISO
//! or have another sampling time; the errors of [`hinfsyn_lmi`].
//!
//! # References
//!
//! J. Hozumi, S. Hara, H. Fujioka, "Robust servo problem with H∞ norm
//! constraint", Int. J. Control 66 (1997) 803–823; seed 002 §IV.1 eqs.
//! (14)–(22) and §IV.3 eq. (33).

use crate::hinfsyn::{hinfsyn_lmi_with, HinfsynLmi, HinfsynOptions};
use crate::Error;
use nalgebra::DMatrix;
use statespace::{DiscreteController, StateSpace, StateSpaceController};

/// Options of [`hinf_servo`].
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ServoOptions {
    /// Indices of the tracked outputs of G₀.
    pub tracked: Vec<usize>,
    /// SISO weight W₁ (applied as W₁·I on every output).
    pub w1: StateSpace,
    /// SISO weight W₂ (applied as W₂·I on every output).
    pub w2: StateSpace,
    /// Weight ρ_I on the integrator states (0 = not penalised).
    pub integral_weight: f64,
    /// Fictitious noise ε on the x_I measurement (0 = exact, as in the seed).
    /// The integrator state is known exactly, which makes S of the LMIs
    /// unbounded along it (the LMI optimum is not attained); a small ε keeps
    /// S bounded and the reconstruction well conditioned. Default 1e-3.
    pub integrator_noise: f64,
    /// Options of the LMI synthesis.
    pub synthesis: HinfsynOptions,
}

impl ServoOptions {
    /// Options with the given tracked outputs and weights.
    pub fn new(tracked: Vec<usize>, w1: StateSpace, w2: StateSpace) -> Self {
        ServoOptions {
            tracked,
            w1,
            w2,
            integral_weight: 0.0,
            integrator_noise: 1e-3,
            synthesis: HinfsynOptions::default(),
        }
    }
    /// Sets ρ_I.
    pub fn with_integral_weight(mut self, rho: f64) -> Self {
        self.integral_weight = rho;
        self
    }
}

/// Result of [`hinf_servo`].
#[derive(Clone, Debug)]
pub struct ServoDesign {
    /// The servo controller: inputs [y; r], output u (states [x_I; x_K]).
    pub k: StateSpace,
    /// The H∞ controller K̂ of the augmented plant: inputs [y; x_I].
    pub k_hat: StateSpace,
    /// The augmented generalised plant Ĝ (inputs [w; w_I; u], outputs
    /// [q₁; q₂; q₃; y; x_I]).
    pub plant: StateSpace,
    /// Achieved γ (certified bound of the synthesis).
    pub gamma: f64,
    /// The synthesis result.
    pub synthesis: HinfsynLmi,
    /// Number of measurements y.
    pub ny: usize,
}

impl ServoDesign {
    /// A real-time controller (measurements y, references r on the tracked
    /// outputs, controls u) that allocates nothing per step.
    pub fn controller(&self) -> Result<ServoController, Error> {
        Ok(ServoController {
            inner: StateSpaceController::new(&self.k, self.ny)?,
        })
    }
}

/// The servo controller as a [`DiscreteController`].
#[derive(Clone, Debug)]
pub struct ServoController {
    inner: StateSpaceController,
}

impl DiscreteController for ServoController {
    fn ts(&self) -> f64 {
        self.inner.ts()
    }
    fn n_measurements(&self) -> usize {
        self.inner.n_measurements()
    }
    fn n_references(&self) -> usize {
        self.inner.n_references()
    }
    fn n_controls(&self) -> usize {
        self.inner.n_controls()
    }
    fn step(&mut self, y: &[f64], r: &[f64], u: &mut [f64]) -> statespace::Result<()> {
        self.inner.step(y, r, u)
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
}

fn repeat_weight(w: &StateSpace, k: usize) -> Result<StateSpace, Error> {
    let mut out = w.clone();
    for _ in 1..k {
        out = statespace::append(&out, w)?;
    }
    Ok(out)
}

/// Builds the augmented generalised plant Ĝ (see the module docs).
pub fn servo_plant(g0: &StateSpace, opts: &ServoOptions) -> Result<StateSpace, Error> {
    let ts = g0.require_discrete("hinf_servo")?;
    let (n0, m, p) = (g0.nstates(), g0.ninputs(), g0.noutputs());
    for (name, w) in [("W1", &opts.w1), ("W2", &opts.w2)] {
        if w.ninputs() != 1 || w.noutputs() != 1 {
            return Err(Error::InvalidArgument {
                what: "servo weight",
                detail: format!("{name} must be SISO, got {}×{}", w.noutputs(), w.ninputs()),
            });
        }
    }
    if opts.tracked.is_empty() || opts.tracked.iter().any(|&i| i >= p) {
        return Err(Error::InvalidArgument {
            what: "tracked outputs",
            detail: format!("indices {:?} for a plant with {p} outputs", opts.tracked),
        });
    }
    let nt = opts.tracked.len();
    let w1 = repeat_weight(&opts.w1, p)?;
    let w2 = repeat_weight(&opts.w2, p)?;
    g0.domain().common(&w1.domain())?;
    g0.domain().common(&w2.domain())?;
    let (a, b, c, d) = (g0.a(), g0.b(), g0.c(), g0.d());
    let (a1, b1, c1, d1) = (w1.a(), w1.b(), w1.c(), w1.d());
    let (a2, b2, c2, d2) = (w2.a(), w2.b(), w2.c(), w2.d());
    let (n1, n2) = (w1.nstates(), w2.nstates());
    let mut e = DMatrix::zeros(nt, p);
    for (k, &i) in opts.tracked.iter().enumerate() {
        e[(k, i)] = 1.0;
    }
    let n = n0 + n1 + n2 + nt;
    let (o1, o2, oi) = (n0, n0 + n1, n0 + n1 + n2);
    let nwi = if opts.integrator_noise != 0.0 { nt } else { 0 };
    let nin = p + nwi + m;
    let nq = p + p + if opts.integral_weight != 0.0 { nt } else { 0 };
    let nout = nq + p + nt;
    let mut aa = DMatrix::zeros(n, n);
    let mut bb = DMatrix::zeros(n, nin);
    let mut cc = DMatrix::zeros(nout, n);
    let mut dd = DMatrix::zeros(nout, nin);
    // states
    aa.view_mut((0, 0), (n0, n0)).copy_from(a);
    bb.view_mut((0, p + nwi), (n0, m)).copy_from(b);
    aa.view_mut((o1, o1), (n1, n1)).copy_from(a1);
    aa.view_mut((o1, 0), (n1, n0)).copy_from(&(b1 * c));
    bb.view_mut((o1, p + nwi), (n1, m)).copy_from(&(b1 * d));
    aa.view_mut((o2, o2), (n2, n2)).copy_from(a2);
    aa.view_mut((o2, 0), (n2, n0)).copy_from(&(b2 * c));
    bb.view_mut((o2, 0), (n2, p)).copy_from(b2);
    bb.view_mut((o2, p + nwi), (n2, m)).copy_from(&(b2 * d));
    aa.view_mut((oi, oi), (nt, nt)).fill_with_identity();
    aa.view_mut((oi, 0), (nt, n0)).copy_from(&(-&e * c));
    bb.view_mut((oi, 0), (nt, p)).copy_from(&(-&e));
    bb.view_mut((oi, p + nwi), (nt, m)).copy_from(&(-&e * d));
    // q1 = W1 G0 u
    cc.view_mut((0, o1), (p, n1)).copy_from(c1);
    cc.view_mut((0, 0), (p, n0)).copy_from(&(d1 * c));
    dd.view_mut((0, p + nwi), (p, m)).copy_from(&(d1 * d));
    // q2 = W2 (w + G0 u)
    cc.view_mut((p, o2), (p, n2)).copy_from(c2);
    cc.view_mut((p, 0), (p, n0)).copy_from(&(d2 * c));
    dd.view_mut((p, 0), (p, p)).copy_from(d2);
    dd.view_mut((p, p + nwi), (p, m)).copy_from(&(d2 * d));
    // q3 = ρ_I x_I
    if opts.integral_weight != 0.0 {
        for k in 0..nt {
            cc[(2 * p + k, oi + k)] = opts.integral_weight;
        }
    }
    // y = w + G0 u
    cc.view_mut((nq, 0), (p, n0)).copy_from(c);
    dd.view_mut((nq, 0), (p, p)).fill_with_identity();
    dd.view_mut((nq, p + nwi), (p, m)).copy_from(d);
    // x_I
    cc.view_mut((nq + p, oi), (nt, nt)).fill_with_identity();
    for k in 0..nwi {
        dd[(nq + p + k, p + k)] = opts.integrator_noise;
    }
    Ok(StateSpace::new_discrete(aa, bb, cc, dd, ts)?)
}

/// Designs the H∞ servo controller (see the module docs).
pub fn hinf_servo(g0: &StateSpace, opts: &ServoOptions) -> Result<ServoDesign, Error> {
    let plant = servo_plant(g0, opts)?;
    let (p, m, nt) = (g0.noutputs(), g0.ninputs(), opts.tracked.len());
    let syn = hinfsyn_lmi_with(&plant, p + nt, m, &opts.synthesis)?;
    let kh = &syn.k;
    let nk = kh.nstates();
    let (ak, bk, ck, dk) = (kh.a(), kh.b(), kh.c(), kh.d());
    let bky = bk.columns(0, p).into_owned();
    let bki = bk.columns(p, nt).into_owned();
    let dky = dk.columns(0, p).into_owned();
    let dki = dk.columns(p, nt).into_owned();
    let mut e = DMatrix::zeros(nt, p);
    for (k, &i) in opts.tracked.iter().enumerate() {
        e[(k, i)] = 1.0;
    }
    // states [x_I; x_K], inputs [y; r]
    let ns = nt + nk;
    let mut a = DMatrix::zeros(ns, ns);
    a.view_mut((0, 0), (nt, nt)).fill_with_identity();
    a.view_mut((nt, 0), (nk, nt)).copy_from(&bki);
    a.view_mut((nt, nt), (nk, nk)).copy_from(ak);
    let mut b = DMatrix::zeros(ns, p + nt);
    b.view_mut((0, 0), (nt, p)).copy_from(&(-&e));
    b.view_mut((0, p), (nt, nt)).fill_with_identity();
    b.view_mut((nt, 0), (nk, p)).copy_from(&bky);
    let mut c = DMatrix::zeros(m, ns);
    c.view_mut((0, 0), (m, nt)).copy_from(&dki);
    c.view_mut((0, nt), (m, nk)).copy_from(ck);
    let mut d = DMatrix::zeros(m, p + nt);
    d.view_mut((0, 0), (m, p)).copy_from(&dky);
    let k = StateSpace::with_domain(a, b, c, d, g0.domain())?;
    Ok(ServoDesign {
        k,
        k_hat: syn.k.clone(),
        plant,
        gamma: syn.gamma,
        synthesis: syn,
        ny: p,
    })
}
