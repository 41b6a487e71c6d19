//! Tests of `statespace::analysis`: poles, transmission zeros, staircase
//! forms, controllability tests, minimal realisation, similarity, DC gain.
//!
//! Known answers: SLICOT AB08ND's example (zeros 2 and −1), the Skogestad &
//! Postlethwaite 2×2 plant with its RHP zero at s = 4, hand-made SISO and
//! non-square systems. Properties (proptest): similarity invariance of poles
//! and zeros, zeros as rank-drop points of the system pencil, zeros of G as
//! poles of G⁻¹, minreal on hidden Kalman decompositions, malformed input.

use faer::c64;
use nalgebra::{dmatrix, DMatrix};
use num_complex::Complex64;
use proptest::prelude::*;
use statespace::testing::{any_system, nasty_system, similarity, stable_system, Dims, Nasty};
use statespace::*;

// ---------------------------------------------------------------- helpers

/// Singular values (descending) of a complex matrix, by faer.
fn csvals(m: &DMatrix<Complex64>) -> Vec<f64> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Vec::new();
    }
    let f = faer::Mat::<c64>::from_fn(m.nrows(), m.ncols(), |i, j| {
        let z = m[(i, j)];
        c64::new(z.re, z.im)
    });
    f.singular_values().unwrap()
}

/// The Rosenbrock pencil S(λ) = [A − λI, B; C, D] at a complex point.
fn pencil_at(sys: &StateSpace, z: Complex64) -> DMatrix<Complex64> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let mut s = DMatrix::from_element(n + p, n + m, Complex64::new(0.0, 0.0));
    for i in 0..n {
        for j in 0..n {
            s[(i, j)] = Complex64::new(sys.a()[(i, j)], 0.0);
        }
        s[(i, i)] -= z;
        for j in 0..m {
            s[(i, n + j)] = Complex64::new(sys.b()[(i, j)], 0.0);
        }
    }
    for i in 0..p {
        for j in 0..n {
            s[(n + i, j)] = Complex64::new(sys.c()[(i, j)], 0.0);
        }
        for j in 0..m {
            s[(n + i, n + j)] = Complex64::new(sys.d()[(i, j)], 0.0);
        }
    }
    s
}

/// First-order condition number of a simple zero z of a square pencil:
/// ‖x‖‖y‖/|yᴴ E x| with x, y the right/left null vectors of S(z) and
/// E = diag(I_n, 0) the λ-coefficient (∞ for a multiple zero).
fn zero_cond(sys: &StateSpace, z: Complex64) -> f64 {
    let s = pencil_at(sys, z);
    let k = s.ncols();
    let f = faer::Mat::<c64>::from_fn(s.nrows(), k, |i, j| c64::new(s[(i, j)].re, s[(i, j)].im));
    let d = f.svd().unwrap();
    let (u, v) = (d.U(), d.V());
    let n = sys.nstates();
    let mut yx = c64::new(0.0, 0.0);
    for i in 0..n {
        yx += u[(i, k - 1)].conj() * v[(i, k - 1)];
    }
    1.0 / yx.norm()
}

fn data_norm(sys: &StateSpace) -> f64 {
    (sys.a().norm_squared()
        + sys.b().norm_squared()
        + sys.c().norm_squared()
        + sys.d().norm_squared())
    .sqrt()
}

/// G(s) = C (sI − A)⁻¹ B + D by a dense complex LU solve.
fn eval_tf(sys: &StateSpace, s: Complex64) -> DMatrix<Complex64> {
    let n = sys.nstates();
    let ac = sys.a().map(|x| Complex64::new(x, 0.0));
    let bc = sys.b().map(|x| Complex64::new(x, 0.0));
    let cc = sys.c().map(|x| Complex64::new(x, 0.0));
    let dc = sys.d().map(|x| Complex64::new(x, 0.0));
    if n == 0 {
        return dc;
    }
    let m = DMatrix::<Complex64>::identity(n, n) * s - ac;
    let x = m.lu().solve(&bc).expect("s is not a pole");
    cc * x + dc
}

/// Greedy multiset match: every element of `a` has a distinct partner in
/// `b` within `tol(element)`; returns the worst ratio distance / tol.
fn multiset_match(a: &[Complex64], b: &[Complex64], tol: impl Fn(Complex64) -> f64) -> f64 {
    assert_eq!(a.len(), b.len(), "different counts: {a:?} vs {b:?}");
    let mut a = a.to_vec();
    // Sort by real part then imaginary part (total order on finite values).
    a.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let mut used = vec![false; b.len()];
    let mut worst: f64 = 0.0;
    for z in &a {
        let (k, d) = b
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, w)| (k, (w - z).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .expect("same counts");
        used[k] = true;
        worst = worst.max(d / tol(*z));
    }
    worst
}

fn close_set(got: &[Complex64], want: &[Complex64], tol: f64) {
    let r = multiset_match(got, want, |z| tol * (1.0 + z.norm()));
    assert!(r <= 1.0, "got {got:?}, want {want:?}");
}

fn re(x: f64) -> Complex64 {
    Complex64::new(x, 0.0)
}

fn cond(t: &DMatrix<f64>) -> f64 {
    let s = statespace::linalg::singular_values(t).unwrap();
    s[0] / s[s.len() - 1]
}

// ---------------------------------------------------------------- known answers

#[test]
fn siso_zero_and_poles() {
    // (s + 2)/((s + 1)(s + 3)) = (s + 2)/(s² + 4s + 3), controllable canonical form.
    let g = StateSpace::new(
        dmatrix![0.0, 1.0; -3.0, -4.0],
        dmatrix![0.0; 1.0],
        dmatrix![2.0, 1.0],
        dmatrix![0.0],
    )
    .unwrap();
    close_set(&tzeros(&g).unwrap(), &[re(-2.0)], 1e-12);
    close_set(&poles(&g).unwrap(), &[re(-1.0), re(-3.0)], 1e-12);
    assert!(is_stable(&g).unwrap());
    assert!((stability_margin(&g).unwrap() + 1.0).abs() < 1e-12);
    // The same transfer function with D ≠ 0: 1 + (s+2)/((s+1)(s+3)) =
    // (s² + 5s + 5)/(...), zeros (−5 ± √5)/2.
    let g1 = StateSpace::new(g.a().clone(), g.b().clone(), g.c().clone(), dmatrix![1.0]).unwrap();
    let s5 = 5f64.sqrt();
    close_set(
        &tzeros(&g1).unwrap(),
        &[re((-5.0 + s5) / 2.0), re((-5.0 - s5) / 2.0)],
        1e-12,
    );
}

#[test]
fn slicot_ab08nd_example() {
    // SLICOT AB08ND example (N = 6, M = 2, P = 3, D = 0): finite invariant
    // zeros 2 and −1 (the −1 is an output-decoupling zero: state 5 is unobservable).
    let a = DMatrix::from_diagonal(&nalgebra::dvector![1.0, 1.0, 3.0, -4.0, -1.0, 3.0]);
    let b = DMatrix::from_row_slice(
        6,
        2,
        &[
            0.0, -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -1.0,
        ],
    );
    let c = DMatrix::from_row_slice(
        3,
        6,
        &[
            1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0,
            1.0,
        ],
    );
    let g = StateSpace::new(a, b, c, DMatrix::zeros(3, 2)).unwrap();
    let z = tzeros(&g).unwrap();
    close_set(&z, &[re(2.0), re(-1.0)], 1e-10);
    // Independent check: the pencil (normal rank n + m = 8) drops rank there.
    for zz in &z {
        let s = csvals(&pencil_at(&g, *zz));
        assert!(s[7] < 1e-10 * s[0], "{s:?}");
    }
    let s = csvals(&pencil_at(&g, re(0.5)));
    assert!(s[7] > 1e-3 * s[0]);
    // Not observable (state 5), the unobservable mode −1 is stable.
    assert!(!is_observable(g.a(), g.c(), None).unwrap());
    assert!(is_detectable(g.a(), g.c(), TimeDomain::Continuous, None).unwrap());
    // Mode −4 is not driven by the inputs (row 4 of B is zero) but stable.
    assert!(!is_controllable(g.a(), g.b(), None).unwrap());
    assert!(is_stabilizable(g.a(), g.b(), TimeDomain::Continuous, None).unwrap());
    assert_eq!(ctrbf(&g, None).unwrap().dim, 5);
    assert_eq!(obsvf(&g, None).unwrap().dim, 5);
    assert_eq!(minreal(&g, None).unwrap().nstates(), 4);
}

#[test]
fn skogestad_rhp_zero() {
    // G(s) = 1/(s+2)·[[s−1, 4],[4.5, 2(s−1)]] (Skogestad & Postlethwaite,
    // Example 4.11): det G = 2(s−4)/(s+2), a single zero at s = 4.
    // G = diag(1, 2) + [1; −1.5]·[−3, 4]/(s + 2): minimal order 1.
    let g = StateSpace::new(
        dmatrix![-2.0],
        dmatrix![-3.0, 4.0],
        dmatrix![1.0; -1.5],
        dmatrix![1.0, 0.0; 0.0, 2.0],
    )
    .unwrap();
    close_set(&tzeros(&g).unwrap(), &[re(4.0)], 1e-12);
    // The obvious non-minimal realisation (A = −2I, B = I) has the invariant
    // zeros {4, −2}: −2 is a decoupling zero of the pencil.
    let g2 = StateSpace::new(
        dmatrix![-2.0, 0.0; 0.0, -2.0],
        DMatrix::identity(2, 2),
        dmatrix![-3.0, 4.0; 4.5, -6.0],
        dmatrix![1.0, 0.0; 0.0, 2.0],
    )
    .unwrap();
    close_set(&tzeros(&g2).unwrap(), &[re(4.0), re(-2.0)], 1e-12);
    // minreal recovers order 1 and the same frequency response.
    let r = minreal_info(&g2, None).unwrap();
    assert_eq!(r.sys.nstates(), 1);
    assert_eq!(r.removed_uncontrollable + r.removed_unobservable, 1);
    close_set(&tzeros(&r.sys).unwrap(), &[re(4.0)], 1e-12);
    for w in [0.0, 0.3, 2.0, 40.0] {
        let s = Complex64::new(0.1, w);
        assert!((eval_tf(&g2, s) - eval_tf(&r.sys, s)).norm() < 1e-12);
    }
}

#[test]
fn no_finite_zeros() {
    // 1/((s+1)(s+2)): relative degree 2, no finite zeros.
    let g = StateSpace::new(
        dmatrix![0.0, 1.0; -2.0, -3.0],
        dmatrix![0.0; 1.0],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    assert!(tzeros(&g).unwrap().is_empty());
    // Square MIMO with C B invertible and D = 0: no finite zeros.
    let g = StateSpace::new(
        dmatrix![-1.0, 2.0; 0.5, -3.0],
        DMatrix::identity(2, 2),
        dmatrix![1.0, 1.0; 0.0, 1.0],
        DMatrix::zeros(2, 2),
    )
    .unwrap();
    assert!(tzeros(&g).unwrap().is_empty());
    // Static gain and a chain of integrators.
    let s = StateSpace::gain(dmatrix![1.0, 2.0], TimeDomain::Continuous).unwrap();
    assert!(tzeros(&s).unwrap().is_empty());
    let n = 6;
    let a = DMatrix::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let mut c = DMatrix::zeros(1, n);
    c[(0, 0)] = 1.0;
    let g = StateSpace::new(a, b, c, dmatrix![0.0]).unwrap();
    assert!(tzeros(&g).unwrap().is_empty());
}

#[test]
fn non_square_zeros() {
    // Tall: [ (s+2)/(s+1) ; (s+2)/(s+3) ] — common zero at −2.
    let tall = StateSpace::new(
        dmatrix![-1.0, 0.0; 0.0, -3.0],
        dmatrix![1.0; 1.0],
        dmatrix![1.0, 0.0; 0.0, -1.0],
        dmatrix![1.0; 1.0],
    )
    .unwrap();
    close_set(&tzeros(&tall).unwrap(), &[re(-2.0)], 1e-12);
    // Wide: the transpose (dual) has the same zeros.
    let wide = StateSpace::new(
        tall.a().transpose(),
        tall.c().transpose(),
        tall.b().transpose(),
        tall.d().transpose(),
    )
    .unwrap();
    close_set(&tzeros(&wide).unwrap(), &[re(-2.0)], 1e-12);
    // Tall, strictly proper: [1/(s+1); 1/(s+3)] has no common zero.
    let sp = StateSpace::new(
        tall.a().clone(),
        tall.b().clone(),
        tall.c().clone(),
        DMatrix::zeros(2, 1),
    )
    .unwrap();
    assert!(tzeros(&sp).unwrap().is_empty());
    // 3 outputs, 2 inputs, with a zero at s = −4 shared by all channels:
    // G(s) = (s+4)/((s+1)(s+2)) · K, K 3×2 of rank 2.
    let k = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0];
    let a = dmatrix![0.0, 1.0; -2.0, -3.0];
    let a2 = DMatrix::from_fn(4, 4, |i, j| {
        if i / 2 == j / 2 {
            a[(i % 2, j % 2)]
        } else {
            0.0
        }
    });
    let b2 = dmatrix![0.0, 0.0; 1.0, 0.0; 0.0, 0.0; 0.0, 1.0];
    let c1 = dmatrix![4.0, 1.0];
    let c2 = DMatrix::from_fn(3, 4, |i, j| k[(i, j / 2)] * c1[(0, j % 2)]);
    let g = StateSpace::new(a2, b2, c2, DMatrix::zeros(3, 2)).unwrap();
    close_set(&tzeros(&g).unwrap(), &[re(-4.0), re(-4.0)], 1e-10);
}

#[test]
fn discrete_poles_and_stability() {
    let g = StateSpace::new_discrete(
        dmatrix![0.5, 0.2; 0.0, -1.2],
        dmatrix![1.0; 1.0],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
        0.01,
    )
    .unwrap();
    assert!(!is_stable(&g).unwrap());
    assert!((stability_margin(&g).unwrap() - 1.2).abs() < 1e-14);
    close_set(&poles(&g).unwrap(), &[re(0.5), re(-1.2)], 1e-14);
}

#[test]
fn controllability_known_cases() {
    let a = dmatrix![1.0, 1.0; 0.0, 1.0];
    assert!(is_controllable(&a, &dmatrix![0.0; 1.0], None).unwrap());
    assert!(!is_controllable(&a, &dmatrix![1.0; 0.0], None).unwrap());
    assert!(is_observable(&a, &dmatrix![1.0, 0.0], None).unwrap());
    assert!(!is_observable(&a, &dmatrix![0.0, 1.0], None).unwrap());
    // Repeated eigenvalue with a single input: never controllable, even
    // though B has no zero entries (PBH at λ = 1 loses rank).
    let i2 = DMatrix::<f64>::identity(2, 2);
    assert!(!is_controllable(&i2, &dmatrix![1.0; 1.0], None).unwrap());
    // A weakly controllable mode: tolerance decides.
    let a = dmatrix![-1.0, 0.0; 0.0, -2.0];
    let b = dmatrix![1.0; 1e-9];
    assert!(is_controllable(&a, &b, None).unwrap());
    assert!(!is_controllable(&a, &b, Some(1e-6)).unwrap());
    // Stabilisability: the uncontrollable mode decides.
    let a = dmatrix![-1.0, 0.0; 0.0, 2.0];
    let ct = TimeDomain::Continuous;
    assert!(is_stabilizable(&a, &dmatrix![0.0; 1.0], ct, None).unwrap());
    assert!(!is_stabilizable(&a, &dmatrix![1.0; 0.0], ct, None).unwrap());
    assert!(is_detectable(&a, &dmatrix![0.0, 1.0], ct, None).unwrap());
    assert!(!is_detectable(&a, &dmatrix![1.0, 0.0], ct, None).unwrap());
    // Uncontrollable mode on the imaginary axis: not stabilisable.
    let a = dmatrix![0.0, 1.0, 0.0; -1.0, 0.0, 0.0; 0.0, 0.0, -1.0];
    assert!(!is_stabilizable(&a, &dmatrix![0.0; 0.0; 1.0], ct, None).unwrap());
    // Discrete: uncontrollable mode at z = 0.5 is fine, at z = −1 is not.
    let dt = TimeDomain::Discrete { ts: 0.1 };
    let a = dmatrix![0.5, 0.0; 0.0, 3.0];
    assert!(is_stabilizable(&a, &dmatrix![0.0; 1.0], dt, None).unwrap());
    assert!(!is_stabilizable(&a, &dmatrix![0.0; 1.0], ct, None).unwrap());
    let a = dmatrix![-1.0, 0.0; 0.0, 3.0];
    assert!(!is_stabilizable(&a, &dmatrix![0.0; 1.0], dt, None).unwrap());
    assert!(is_stabilizable(&a, &dmatrix![0.0; 1.0], ct, None).unwrap());
    // Empty input set: controllable only without states.
    let e = DMatrix::<f64>::zeros(0, 0);
    assert!(is_controllable(&e, &DMatrix::zeros(0, 1), None).unwrap());
    assert!(!is_controllable(&dmatrix![-1.0], &DMatrix::zeros(1, 0), None).unwrap());
    assert!(is_stabilizable(&dmatrix![-1.0], &DMatrix::zeros(1, 0), ct, None).unwrap());
}

#[test]
fn ctrbf_obsvf_structure() {
    // Controllable 2-state part and an uncontrollable mode mixed by a rotation.
    let a0 = dmatrix![-1.0, 1.0, 0.5; 0.0, -2.0, 0.3; 0.0, 0.0, 4.0];
    let b0 = dmatrix![0.0; 1.0; 0.0];
    let c0 = dmatrix![1.0, 0.0, 1.0];
    let g0 = StateSpace::new(a0, b0, c0, dmatrix![0.0]).unwrap();
    let t = dmatrix![1.0, 0.5, -0.2; 0.3, 1.0, 0.4; -0.1, 0.2, 1.0];
    let g = ss2ss(&g0, &t).unwrap();
    let f = ctrbf(&g, None).unwrap();
    assert_eq!(f.dim, 2);
    assert_eq!(f.blocks.iter().sum::<usize>(), 2);
    assert!(f.sys.a().view((2, 0), (1, 2)).norm() == 0.0);
    assert!(f.sys.b()[(2, 0)] == 0.0);
    assert!((f.sys.a()[(2, 2)] - 4.0).abs() < 1e-12);
    assert!((&f.t * f.t.transpose() - DMatrix::identity(3, 3)).norm() < 1e-14);
    let back = ss2ss(&g, &f.t).unwrap();
    assert!((back.a() - f.sys.a()).norm() < 1e-12);
    assert!((back.b() - f.sys.b()).norm() < 1e-12);
    assert!((back.c() - f.sys.c()).norm() < 1e-12);
    // Not stabilisable: the uncontrollable mode is at +4.
    assert!(!is_stabilizable(g.a(), g.b(), TimeDomain::Continuous, None).unwrap());
    // Observability form of the dual is the transpose of ctrbf.
    let o = obsvf(&g, None).unwrap();
    assert_eq!(o.dim, 3);
    let gu = StateSpace::new(
        g.a().clone(),
        g.b().clone(),
        dmatrix![0.0, 0.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    assert_eq!(obsvf(&gu, None).unwrap().dim, 0);
}

#[test]
fn dcgain_and_ss2ss() {
    let g = StateSpace::new(
        dmatrix![0.0, 1.0; -3.0, -4.0],
        dmatrix![0.0; 1.0],
        dmatrix![2.0, 1.0],
        dmatrix![0.5],
    )
    .unwrap();
    // (s+2)/((s+1)(s+3)) + 0.5 at s = 0: 2/3 + 1/2.
    assert!((dcgain(&g).unwrap()[(0, 0)] - (2.0 / 3.0 + 0.5)).abs() < 1e-14);
    let int = StateSpace::new(dmatrix![0.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
    assert!(matches!(dcgain(&int), Err(Error::Singular { .. })));
    // Discrete: 0.2/(z − 0.8) at z = 1 is 1; a pole at z = 1 is singular.
    let gd = StateSpace::new_discrete(
        dmatrix![0.8],
        dmatrix![1.0],
        dmatrix![0.2],
        dmatrix![0.0],
        0.1,
    )
    .unwrap();
    assert!((dcgain(&gd).unwrap()[(0, 0)] - 1.0).abs() < 1e-14);
    let gd1 = StateSpace::new_discrete(
        dmatrix![1.0],
        dmatrix![1.0],
        dmatrix![1.0],
        dmatrix![0.0],
        0.1,
    )
    .unwrap();
    assert!(matches!(dcgain(&gd1), Err(Error::Singular { .. })));
    // ss2ss: same transfer function, x̄ = T x.
    let t = dmatrix![2.0, 1.0; 0.5, 3.0];
    let h = ss2ss(&g, &t).unwrap();
    assert!((h.b() - &t * g.b()).norm() < 1e-14);
    assert!((h.c() * &t - g.c()).norm() < 1e-13);
    assert!((dcgain(&h).unwrap() - dcgain(&g).unwrap()).norm() < 1e-13);
    assert!(matches!(
        ss2ss(&g, &dmatrix![1.0, 2.0; 2.0, 4.0]),
        Err(Error::Singular { .. })
    ));
    assert!(matches!(
        ss2ss(&g, &dmatrix![1.0]),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn malformed_input_is_an_error() {
    let a = dmatrix![1.0, 2.0; 3.0, 4.0];
    assert!(matches!(
        is_controllable(&a, &dmatrix![1.0], None),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        is_controllable(&dmatrix![1.0, 2.0], &dmatrix![1.0], None),
        Err(Error::NotSquare { .. })
    ));
    assert!(matches!(
        is_observable(&a, &dmatrix![1.0], None),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        is_stabilizable(&a, &dmatrix![f64::NAN; 1.0], TimeDomain::Continuous, None),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        is_controllable(&a, &dmatrix![1.0; 1.0], Some(-1.0)),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        ctrb(&a, &dmatrix![1.0]),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        obsv(&a, &dmatrix![1.0]),
        Err(Error::DimensionMismatch { .. })
    ));
    let g = StateSpace::new(
        a.clone(),
        dmatrix![1.0; 0.0],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    assert!(matches!(
        tzeros_tol(&g, Some(f64::NAN)),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        minreal(&g, Some(-2.0)),
        Err(Error::InvalidArgument { .. })
    ));
}

#[test]
fn hankel_singular_values_known() {
    // b c / (s − a), a < 0: W_c = b²/(2|a|), W_o = c²/(2|a|), σ = |bc|/(2|a|).
    let g = StateSpace::new(dmatrix![-4.0], dmatrix![2.0], dmatrix![3.0], dmatrix![1.0]).unwrap();
    assert!((hsvd(&g).unwrap()[0] - 6.0 / 8.0).abs() < 1e-14);
    // Discrete b c/(z − a): W = b²/(1 − a²), σ = |bc|/(1 − a²).
    let gd = StateSpace::new_discrete(
        dmatrix![0.5],
        dmatrix![1.0],
        dmatrix![3.0],
        dmatrix![0.0],
        0.1,
    )
    .unwrap();
    assert!((hsvd(&gd).unwrap()[0] - 3.0 / 0.75).abs() < 1e-13);
    // Non-minimal: two copies of 1/(s+1), i.e. 2/(s+1) of order 2: one HSV
    // equal to 1 and one zero.
    let g2 = StateSpace::new(
        dmatrix![-1.0, 0.0; 0.0, -1.0],
        dmatrix![1.0; 1.0],
        dmatrix![1.0, 1.0],
        dmatrix![0.0],
    )
    .unwrap();
    let h = hsvd(&g2).unwrap();
    // 2/(s+1): σ = 2·1/2 = 1.
    assert!((h[0] - 1.0).abs() < 1e-14 && h[1].abs() < 1e-7, "{h:?}");
    let b = balreal(&g2).unwrap();
    assert_eq!(b.removed, 1);
    assert_eq!(b.sys.nstates(), 1);
    assert!((b.sys.a()[(0, 0)] + 1.0).abs() < 1e-12);
    // Unstable: no Gramians.
    let u = StateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
    assert!(matches!(hsvd(&u), Err(Error::Unstable { .. })));
    assert!(matches!(balreal(&u), Err(Error::Unstable { .. })));
}

// ---------------------------------------------------------------- properties

fn domains() -> impl Strategy<Value = TimeDomain> {
    prop_oneof![
        Just(TimeDomain::Continuous),
        Just(TimeDomain::Discrete { ts: 0.1 })
    ]
}

fn any_kind() -> impl Strategy<Value = StateSpace> {
    let d = Dims::new((1, 12), (1, 3), (1, 3));
    domains().prop_flat_map(move |dom| {
        prop_oneof![
            stable_system(d, dom).boxed(),
            any_system(d, dom).boxed(),
            nasty_system(d, dom, Nasty::NearBoundary).boxed(),
            nasty_system(d, dom, Nasty::SingularA).boxed(),
            nasty_system(d, dom, Nasty::BadlyScaled).boxed(),
            nasty_system(d, dom, Nasty::Repeated).boxed(),
        ]
    })
}

/// Eigenvalue condition numbers of A (1/|yᴴx| for unit eigenvectors),
/// through faer's complex eigendecomposition of A and Aᵀ... estimated
/// generously by ‖V‖‖V⁻¹‖ of the eigenvector matrix.
fn eig_cond(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let f = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    // Defective or numerically defective A: no useful eigenvector basis.
    let Ok(e) = f.eigen() else { return 1e8 };
    let u = e.U();
    let m = faer::Mat::<c64>::from_fn(n, n, |i, j| u[(i, j)]);
    match m.singular_values() {
        Ok(s) if s[n - 1] > 0.0 && s.iter().all(|x| x.is_finite()) => s[0] / s[n - 1],
        _ => 1e8,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Poles are invariant under similarity (tolerance from the eigenvector
    /// conditioning of both A and T A T⁻¹).
    #[test]
    fn poles_invariant_under_similarity(
        (g, t) in any_kind().prop_flat_map(|g| { let n = g.nstates(); (Just(g), similarity(n)) })
    ) {
        let h = ss2ss(&g, &t).unwrap();
        let p = poles(&g).unwrap();
        let q = poles(&h).unwrap();
        let kappa = eig_cond(g.a()).max(eig_cond(h.a())).min(1e8);
        let na = g.a().norm().max(h.a().norm());
        let tol = 1e3 * (g.nstates() as f64) * f64::EPSILON * kappa * cond(&t) * na.max(1.0);
        // Repeated eigenvalues split like √(perturbation): allow for that.
        let r = multiset_match(&p, &q, |_| tol.max(1e-7 * na.max(1.0)));
        prop_assert!(r <= 1.0, "{p:?} vs {q:?}, ratio {r}");
        // Stability agrees unless the margin is within the pole tolerance
        // of the boundary.
        let boundary = if g.is_discrete() { 1.0 } else { 0.0 };
        let near = (stability_margin(&g).unwrap() - boundary).abs() <= tol.max(1e-7 * na.max(1.0));
        prop_assert!(near || is_stable(&g).unwrap() == is_stable(&h).unwrap());
    }

    /// Every computed zero is a rank-drop point of the pencil (backward
    /// error), and the zeros are invariant under similarity.
    #[test]
    fn zeros_are_pencil_rank_drops_and_similarity_invariant(
        (g, t) in any_kind().prop_flat_map(|g| { let n = g.nstates(); (Just(g), similarity(n)) })
    ) {
        let (n, m, p) = (g.nstates(), g.ninputs(), g.noutputs());
        let z = tzeros(&g).unwrap();
        let h = ss2ss(&g, &t).unwrap();
        let zh = tzeros(&h).unwrap();
        let nr = n + m.min(p); // generic normal rank
        let nrm = data_norm(&g);
        let nrmh = data_norm(&h);
        let kt = cond(&t);
        for zz in &z {
            let s = csvals(&pencil_at(&g, *zz));
            prop_assert!(s[nr - 1] <= 1e3 * ((n + m + p) as f64) * f64::EPSILON * (nrm + zz.norm()),
                "zero {zz} of g: sigma {:?}", s);
        }
        for zz in &zh {
            // A zero of h is a zero of a nearby pencil of h; in g's coordinates
            // the backward error grows at most by cond(T).
            let s = csvals(&pencil_at(&g, *zz));
            prop_assert!(s[nr - 1] <= 1e3 * kt * ((n + m + p) as f64) * f64::EPSILON * (nrmh + nrm + zz.norm()),
                "zero {zz} of h: sigma {:?}", s);
        }
        // The number of invariant zeros of a non-minimal model (e.g. A = λI
        // with fewer inputs than states) depends on rank decisions at
        // rounding level; compare counts and values on minimal models.
        let tm = Some(1e-8 * nrm);
        prop_assume!(is_controllable(g.a(), g.b(), tm).unwrap() && is_observable(g.a(), g.c(), tm).unwrap());
        prop_assert_eq!(z.len(), zh.len(), "counts differ: {:?} vs {:?}", z, zh);
        // Multiset comparison with a first-order tolerance per zero:
        // κ(z)·(backward error of both computations).
        if m == p {
            let r = multiset_match(&z, &zh, |zz| {
                let be = 1e3 * (kt + 1.0) * ((n + m + p) as f64) * f64::EPSILON * (nrm + nrmh + zz.norm());
                (zero_cond(&g, zz) * be).max(1e-12 * (1.0 + zz.norm()))
            });
            prop_assert!(r <= 1.0, "{:?} vs {:?}: ratio {}", z, zh, r);
        }
    }

    /// For square systems with invertible D, the zeros of G are the poles of
    /// G⁻¹ = (A − BD⁻¹C, BD⁻¹, −D⁻¹C, D⁻¹).
    #[test]
    fn zeros_are_poles_of_inverse(
        g in (1usize..=10, 1usize..=3).prop_flat_map(|(n, m)|
            stable_system(Dims::new((n, n), (m, m), (m, m)), TimeDomain::Continuous))
    ) {
        let m = g.ninputs();
        // Make D well conditioned: D + 2I.
        let d = g.d() + DMatrix::identity(m, m) * 2.0;
        let g = StateSpace::new(g.a().clone(), g.b().clone(), g.c().clone(), d.clone()).unwrap();
        let di = d.clone().try_inverse().unwrap();
        let ai = g.a() - g.b() * &di * g.c();
        let z = tzeros(&g).unwrap();
        let q = statespace::linalg::eigenvalues(&ai).unwrap();
        let kappa = eig_cond(&ai).min(1e8);
        let tol = 1e4 * f64::EPSILON * kappa * ai.norm().max(1.0);
        let r = multiset_match(&z, &q, |_| tol.max(1e-9));
        prop_assert!(r <= 1.0, "{z:?} vs {q:?}");
    }

    /// A controllable+uncontrollable, observable+unobservable block diagonal
    /// system hidden behind a similarity: minreal returns exactly the
    /// controllable and observable order and the same frequency response.
    #[test]
    fn minreal_recovers_hidden_kalman_decomposition(
        nco in 1usize..=4, nc_uo in 0usize..=3, nuc in 0usize..=3,
        m in 1usize..=2, p in 1usize..=2, seed in 0u64..1000,
        t in (1usize..=1).prop_flat_map(|_| similarity(10)),
    ) {
        let mut rng = statespace::testing::Lcg::new(seed);
        let n = nco + nc_uo + nuc;
        // Stable diagonal blocks with distinct real eigenvalues.
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            a[(i, i)] = -0.5 - 0.37 * i as f64 - 0.1 * rng.uniform();
        }
        // Couplings that keep the Kalman structure: x_co and x_cuo driven
        // by u; x_cuo not seen by y; x_uc not driven.
        let mut b = DMatrix::zeros(n, m);
        for i in 0..(nco + nc_uo) {
            for j in 0..m { b[(i, j)] = rng.normal(); }
        }
        let mut c = DMatrix::zeros(p, n);
        for i in 0..p {
            for j in 0..nco { c[(i, j)] = rng.normal(); }
            for j in (nco + nc_uo)..n { c[(i, j)] = rng.normal(); }
        }
        let d = rng.matrix(p, m);
        let g0 = StateSpace::new(a, b, c, d).unwrap();
        // Reduce the random 10×10 T to n×n.
        let t = t.view((0, 0), (n, n)).into_owned() + DMatrix::identity(n, n) * 0.5;
        prop_assume!(cond(&t) < 1e4);
        let g = ss2ss(&g0, &t).unwrap();
        let r = minreal_info(&g, None).unwrap();
        // The controllable-and-observable order is nco when the random
        // couplings make those modes minimal (generic; check directly).
        let gco = StateSpace::new(
            g0.a().view((0, 0), (nco, nco)).into_owned(),
            g0.b().rows(0, nco).into_owned(),
            g0.c().columns(0, nco).into_owned(),
            g0.d().clone(),
        ).unwrap();
        prop_assume!(is_controllable(gco.a(), gco.b(), Some(1e-6)).unwrap()
            && is_observable(gco.a(), gco.c(), Some(1e-6)).unwrap());
        prop_assert_eq!(r.sys.nstates(), nco);
        prop_assert_eq!(r.removed_uncontrollable, nuc);
        prop_assert_eq!(r.removed_unobservable, nc_uo);
        prop_assert!((&r.projection * r.projection.transpose() - DMatrix::identity(nco, nco)).norm() < 1e-10);
        let scale = 1.0 + eval_tf(&g0, Complex64::new(0.0, 1.0)).norm();
        for w in [0.0, 0.1, 1.0, 10.0] {
            let s = Complex64::new(0.05, w);
            let e = (eval_tf(&g0, s) - eval_tf(&r.sys, s)).norm();
            prop_assert!(e < 1e-8 * scale * cond(&t), "w = {w}: error {e}");
        }
        // A minimal system is left alone.
        let again = minreal_info(&r.sys, None).unwrap();
        prop_assert_eq!(again.sys.nstates(), nco);
    }

    /// The staircase agrees with the exact structure of random hidden
    /// uncontrollable parts, and stabilisability follows the hidden modes.
    #[test]
    fn staircase_finds_hidden_uncontrollable_modes(
        nc in 1usize..=6, nuc in 1usize..=4, unstable in any::<bool>(), seed in 0u64..1000,
        t in similarity(10),
    ) {
        let mut rng = statespace::testing::Lcg::new(seed);
        let n = nc + nuc;
        let mut a = rng.matrix(n, n) * 0.5;
        for i in nc..n { for j in 0..nc { a[(i, j)] = 0.0; } }
        // Uncontrollable block: stable, or with one mode at +0.5.
        for i in nc..n { for j in nc..n { a[(i, j)] = if i == j { -1.0 - i as f64 * 0.1 } else { 0.0 }; } }
        if unstable { a[(n - 1, n - 1)] = 0.5; }
        let mut b = DMatrix::zeros(n, 2);
        for i in 0..nc { for j in 0..2 { b[(i, j)] = rng.normal(); } }
        let t = t.view((0, 0), (n, n)).into_owned() + DMatrix::identity(n, n) * 0.5;
        prop_assume!(cond(&t) < 1e4);
        let ti = t.clone().try_inverse().unwrap();
        let ah = &t * &a * &ti;
        let bh = &t * &b;
        let ac = a.view((0, 0), (nc, nc)).into_owned();
        let bc = b.rows(0, nc).into_owned();
        prop_assume!(is_controllable(&ac, &bc, Some(1e-6)).unwrap());
        // The hidden structure is exact only up to the rounding of T A T⁻¹:
        // decide ranks at 1e-9·‖[A B]‖.
        let tol = Some(1e-9 * (ah.norm_squared() + bh.norm_squared()).sqrt());
        prop_assert!(!is_controllable(&ah, &bh, tol).unwrap());
        let g = StateSpace::new(ah.clone(), bh.clone(), DMatrix::zeros(1, n), DMatrix::zeros(1, 2)).unwrap();
        prop_assert_eq!(ctrbf(&g, tol).unwrap().dim, nc);
        prop_assert_eq!(is_stabilizable(&ah, &bh, TimeDomain::Continuous, tol).unwrap(), !unstable);
        // Duality.
        prop_assert_eq!(
            is_detectable(&ah.transpose(), &bh.transpose(), TimeDomain::Continuous, tol).unwrap(),
            !unstable
        );
    }

    /// balreal: both Gramians of the balanced model equal diag(σ), the
    /// Hankel singular values are similarity invariant and the frequency
    /// response is unchanged.
    #[test]
    fn balreal_balances(
        (g, t) in domains().prop_flat_map(|dom| stable_system(Dims::new((1, 10), (1, 3), (1, 3)), dom))
            .prop_flat_map(|g| { let n = g.nstates(); (Just(g), similarity(n)) })
    ) {
        let b = balreal(&g).unwrap();
        let k = b.sys.nstates();
        let s1 = b.hsv[0];
        let wc = gram(&b.sys, GramKind::Controllability).unwrap();
        let wo = gram(&b.sys, GramKind::Observability).unwrap();
        let dg = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(k, b.hsv.iter().copied().take(k)));
        let tol = 1e-7 * s1 * cond(&b.t.rows(0, k).into_owned()).clamp(1.0, 1e6);
        prop_assert!((&wc - &dg).norm() <= tol, "Wc {wc} vs {dg}");
        prop_assert!((&wo - &dg).norm() <= tol, "Wo {wo} vs {dg}");
        prop_assert!(b.hsv.windows(2).all(|w| w[0] >= w[1]));
        let h2 = hsvd(&ss2ss(&g, &t).unwrap()).unwrap();
        for (x, y) in b.hsv.iter().zip(h2.iter()) {
            // Large HSVs are well conditioned; tiny ones only to √ε·σ₁.
            prop_assert!((x - y).abs() <= 1e-9 * s1 * cond(&t) + 1e-6 * s1, "{:?} vs {:?}", b.hsv, h2);
        }
        for w in [0.05, 0.7, 3.0] {
            let s = match g.domain() {
                TimeDomain::Continuous => Complex64::new(0.0, w),
                TimeDomain::Discrete { ts } => Complex64::from_polar(1.0, w * ts),
            };
            let e = (eval_tf(&g, s) - eval_tf(&b.sys, s)).norm();
            prop_assert!(e <= 1e-7 * (1.0 + eval_tf(&g, s).norm()), "{e}");
        }
    }

    /// Arbitrary shapes and entries (NaN and infinities included) never panic.
    #[test]
    fn malformed_input_never_panics(
        (r1, c1, r2, c2) in (0usize..5, 0usize..5, 0usize..5, 0usize..5),
        vals in prop::collection::vec(prop_oneof![
            8 => -10.0..10.0f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => Just(0.0)], 50),
        tol in prop_oneof![Just(None), (-1.0..1.0f64).prop_map(Some), Just(Some(f64::NAN))],
    ) {
        let a = DMatrix::from_fn(r1, c1, |i, j| vals[(i * 5 + j) % 50]);
        let b = DMatrix::from_fn(r2, c2, |i, j| vals[(i * 7 + j + 13) % 50]);
        let _ = is_controllable(&a, &b, tol);
        let _ = is_observable(&a, &b, tol);
        let _ = is_stabilizable(&a, &b, TimeDomain::Continuous, tol);
        let _ = is_detectable(&a, &b, TimeDomain::Discrete { ts: 1.0 }, tol);
        let _ = ctrb(&a, &b);
        let _ = obsv(&a, &b);
        if let Ok(g) = StateSpace::new(a.clone(), b.clone(), b.transpose(), DMatrix::zeros(c2, c2)) {
            let _ = tzeros_tol(&g, tol);
            let _ = minreal(&g, tol);
            let _ = dcgain(&g);
            let _ = balreal(&g);
            let _ = hsvd(&g);
            let _ = ss2ss(&g, &a);
            prop_assert!(poles(&g).unwrap().len() == g.nstates());
        }
    }
}
