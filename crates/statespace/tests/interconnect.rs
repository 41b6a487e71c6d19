//! Interconnections: the frequency response of every connection equals the
//! block-diagram algebra applied to the responses of its parts; checks of
//! domains, dimensions and ill-posed loops; malformed inputs never panic.

use nalgebra::{dmatrix, DMatrix};
use num_complex::Complex64;
use proptest::prelude::*;
use statespace::testing::{any_system, Dims};
use statespace::{
    add, append, evalfr, feedback, lft_lower, lft_upper, mul, neg, parallel, scale_inputs,
    scale_outputs, select, series, star, transpose, Error, FeedbackSign, SignalNames, StateSpace,
    TimeDomain,
};

type CM = DMatrix<Complex64>;

fn c(x: f64) -> Complex64 {
    Complex64::new(x, 0.0)
}

fn eye(n: usize) -> CM {
    CM::identity(n, n)
}

fn inv(m: &CM) -> Option<CM> {
    if m.nrows() == 0 {
        return Some(m.clone());
    }
    m.clone().try_inverse()
}

/// An evaluation point away from the poles of all systems involved: a
/// complex point s with Re s = 7 (the generators' real parts are ≤ 3).
fn pt(im: f64) -> Complex64 {
    Complex64::new(7.0, im)
}

fn ev(g: &StateSpace, s: Complex64) -> CM {
    evalfr(g, s).unwrap()
}

fn close(a: &CM, b: &CM) -> bool {
    (a - b).norm() <= 1e-9 * (1.0 + a.norm() + b.norm())
}

fn dims_small() -> Dims {
    Dims::new((0, 5), (1, 3), (1, 3))
}

fn sys_pair_same_shape() -> impl Strategy<Value = (StateSpace, StateSpace)> {
    (1usize..=3, 1usize..=3).prop_flat_map(|(m, p)| {
        let d = Dims::new((0, 5), (m, m), (p, p));
        (
            any_system(d, TimeDomain::Continuous),
            any_system(d, TimeDomain::Continuous),
        )
    })
}

/// g1: m → p, g2: p → q (so that g2·g1 is defined).
fn sys_chain() -> impl Strategy<Value = (StateSpace, StateSpace)> {
    (1usize..=3, 1usize..=3, 1usize..=3).prop_flat_map(|(m, p, q)| {
        (
            any_system(Dims::new((0, 5), (m, m), (p, p)), TimeDomain::Continuous),
            any_system(Dims::new((0, 5), (p, p), (q, q)), TimeDomain::Continuous),
        )
    })
}

/// g: m → p, k: p → m, with small D terms so the loops are well posed.
fn sys_loop() -> impl Strategy<Value = (StateSpace, StateSpace)> {
    (1usize..=3, 1usize..=3).prop_flat_map(|(m, p)| {
        (
            any_system(Dims::new((0, 5), (m, m), (p, p)), TimeDomain::Continuous),
            any_system(Dims::new((0, 5), (p, p), (m, m)), TimeDomain::Continuous),
        )
    })
}

/// Generalised plant P with (w, u) inputs and (z, y) outputs and a
/// controller K: y → u.
fn plant_and_controller() -> impl Strategy<Value = (StateSpace, StateSpace, usize, usize)> {
    (1usize..=2, 1usize..=2, 1usize..=2, 1usize..=2).prop_flat_map(|(nw, nu, nz, ny)| {
        (
            any_system(
                Dims::new((0, 5), (nw + nu, nw + nu), (nz + ny, nz + ny)),
                TimeDomain::Continuous,
            ),
            any_system(
                Dims::new((0, 4), (ny, ny), (nu, nu)),
                TimeDomain::Continuous,
            ),
            Just(nu),
            Just(ny),
        )
    })
}

fn blk(g: &CM, r0: usize, r: usize, c0: usize, cn: usize) -> CM {
    g.view((r0, c0), (r, cn)).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn series_mul_parallel_add_neg((g1, g2) in sys_chain(), w in -5.0..5.0f64) {
        let s = pt(w);
        let (h1, h2) = (ev(&g1, s), ev(&g2, s));
        prop_assert!(close(&ev(&series(&g1, &g2).unwrap(), s), &(&h2 * &h1)));
        prop_assert!(close(&ev(&mul(&g2, &g1).unwrap(), s), &(&h2 * &h1)));
        prop_assert!(close(&ev(&neg(&g1), s), &(-&h1)));
        let t = transpose(&g1).unwrap();
        prop_assert!(close(&ev(&t, s), &h1.transpose()));
    }

    #[test]
    fn parallel_and_append((g1, g2) in sys_pair_same_shape(), w in -5.0..5.0f64) {
        let s = pt(w);
        let (h1, h2) = (ev(&g1, s), ev(&g2, s));
        prop_assert!(close(&ev(&parallel(&g1, &g2).unwrap(), s), &(&h1 + &h2)));
        prop_assert!(close(&ev(&add(&g1, &g2).unwrap(), s), &(&h1 + &h2)));
        let a = append(&g1, &g2).unwrap();
        let ha = ev(&a, s);
        let (p, m) = h1.shape();
        prop_assert!(close(&blk(&ha, 0, p, 0, m), &h1));
        prop_assert!(close(&blk(&ha, p, p, m, m), &h2));
        prop_assert!(blk(&ha, 0, p, m, m).norm() == 0.0 && blk(&ha, p, p, 0, m).norm() == 0.0);
        prop_assert_eq!(a.nstates(), g1.nstates() + g2.nstates());
    }

    #[test]
    fn feedback_is_g_times_inverse_return_difference((g, k) in sys_loop(), w in -5.0..5.0f64) {
        let s = pt(w);
        let (hg, hk) = (ev(&g, s), ev(&k, s));
        let m = hg.ncols();
        for (sign, sg) in [(FeedbackSign::Negative, 1.0), (FeedbackSign::Positive, -1.0)] {
            // The loop is well posed iff I ± D_K D_G is invertible.
            let dl = DMatrix::identity(m, m) + k.d() * g.d() * sg;
            let well_posed = dl.clone().try_inverse().is_some_and(|x| x.norm() < 1e6);
            match feedback(&g, &k, sign) {
                Ok(cl) => {
                    let rd = eye(m) + &hk * &hg * c(sg);
                    if let Some(ri) = inv(&rd) {
                        if ri.norm() < 1e6 {
                            prop_assert!(close(&ev(&cl, s), &(&hg * ri)));
                        }
                    }
                    prop_assert_eq!(cl.nstates(), g.nstates() + k.nstates());
                }
                Err(Error::IllPosed { .. }) => prop_assert!(!well_posed || dl.norm() < 1e-6),
                Err(e) => prop_assert!(false, "unexpected error {e}"),
            }
        }
    }

    #[test]
    fn lft_lower_matches_formula((p, k, nu, ny) in plant_and_controller(), w in -5.0..5.0f64) {
        let s = pt(w);
        let hp = ev(&p, s);
        let hk = ev(&k, s);
        let (nz, nw) = (p.noutputs() - ny, p.ninputs() - nu);
        let p11 = blk(&hp, 0, nz, 0, nw);
        let p12 = blk(&hp, 0, nz, nw, nu);
        let p21 = blk(&hp, nz, ny, 0, nw);
        let p22 = blk(&hp, nz, ny, nw, nu);
        let dl = DMatrix::identity(ny, ny) - p.d().view((nz, nw), (ny, nu)) * k.d();
        let posed = dl.try_inverse().is_some_and(|x| x.norm() < 1e6);
        let res = lft_lower(&p, &k, nu, ny);
        prop_assert!(res.is_ok() || !posed, "{:?}", res.err());
        if let Ok(cl) = res {
            if let Some(x) = inv(&(eye(ny) - &p22 * &hk)) {
                if x.norm() < 1e6 {
                    let expect = &p11 + &p12 * &hk * x * &p21;
                    prop_assert!(close(&ev(&cl, s), &expect));
                }
            }
            // star with a controller of exactly nu outputs and ny inputs is lft_lower
            let st = star(&p, &k, nu, ny).unwrap();
            prop_assert!(close(&ev(&st, s), &ev(&cl, s)));
        }
    }

    #[test]
    fn lft_upper_matches_formula((p, d, nu, ny) in plant_and_controller(), w in -5.0..5.0f64) {
        // Δ closes the FIRST nu inputs and ny outputs of p: reinterpret the
        // generated plant with the channel blocks swapped.
        let s = pt(w);
        let hp = ev(&p, s);
        let hd = ev(&d, s);
        let (m, q) = (p.ninputs(), p.noutputs());
        let p11 = blk(&hp, 0, ny, 0, nu);
        let p12 = blk(&hp, 0, ny, nu, m - nu);
        let p21 = blk(&hp, ny, q - ny, 0, nu);
        let p22 = blk(&hp, ny, q - ny, nu, m - nu);
        let dl = DMatrix::identity(ny, ny) - p.d().view((0, 0), (ny, nu)) * d.d();
        let posed = dl.try_inverse().is_some_and(|x| x.norm() < 1e6);
        let res = lft_upper(&d, &p, nu, ny);
        prop_assert!(res.is_ok() || !posed, "{:?}", res.err());
        if let Ok(cl) = res {
            if let Some(x) = inv(&(eye(ny) - &p11 * &hd)) {
                if x.norm() < 1e6 {
                    let expect = &p22 + &p21 * &hd * x * &p12;
                    prop_assert!(close(&ev(&cl, s), &expect));
                }
            }
        }
    }

    #[test]
    fn star_product_matches_redheffer_formula(
        (p1, p2, nu, ny) in (1usize..=2, 1usize..=2, 1usize..=2, 1usize..=2, 1usize..=2, 1usize..=2)
            .prop_flat_map(|(nw1, nu, nz1, ny, nw2, nz2)| (
                any_system(Dims::new((0, 4), (nw1 + nu, nw1 + nu), (nz1 + ny, nz1 + ny)), TimeDomain::Continuous),
                any_system(Dims::new((0, 4), (ny + nw2, ny + nw2), (nu + nz2, nu + nz2)), TimeDomain::Continuous),
                Just(nu), Just(ny))),
        w in -5.0..5.0f64,
    ) {
        let s = pt(w);
        let (h1, h2) = (ev(&p1, s), ev(&p2, s));
        let (m1, q1, m2, q2) = (p1.ninputs(), p1.noutputs(), p2.ninputs(), p2.noutputs());
        let a11 = blk(&h1, 0, q1 - ny, 0, m1 - nu);
        let a12 = blk(&h1, 0, q1 - ny, m1 - nu, nu);
        let a21 = blk(&h1, q1 - ny, ny, 0, m1 - nu);
        let a22 = blk(&h1, q1 - ny, ny, m1 - nu, nu);
        let b11 = blk(&h2, 0, nu, 0, ny);
        let b12 = blk(&h2, 0, nu, ny, m2 - ny);
        let b21 = blk(&h2, nu, q2 - nu, 0, ny);
        let b22 = blk(&h2, nu, q2 - nu, ny, m2 - ny);
        let dl = DMatrix::identity(ny, ny)
            - p1.d().view((q1 - ny, m1 - nu), (ny, nu)) * p2.d().view((0, 0), (nu, ny));
        let posed = dl.try_inverse().is_some_and(|x| x.norm() < 1e6);
        let res = star(&p1, &p2, nu, ny);
        prop_assert!(res.is_ok() || !posed, "{:?}", res.err());
        if let Ok(st) = res {
            let x = inv(&(eye(ny) - &a22 * &b11));
            let y = inv(&(eye(nu) - &b11 * &a22));
            if let (Some(x), Some(y)) = (x, y) {
                if x.norm() < 1e6 && y.norm() < 1e6 {
                    let r11 = &a11 + &a12 * &b11 * &x * &a21;
                    let r12 = &a12 * &y * &b12;
                    let r21 = &b21 * &x * &a21;
                    let r22 = &b22 + &b21 * &a22 * &y * &b12;
                    let hs = ev(&st, s);
                    prop_assert_eq!(hs.shape(), (q1 - ny + q2 - nu, m1 - nu + m2 - ny));
                    prop_assert!(close(&blk(&hs, 0, q1 - ny, 0, m1 - nu), &r11));
                    prop_assert!(close(&blk(&hs, 0, q1 - ny, m1 - nu, m2 - ny), &r12));
                    prop_assert!(close(&blk(&hs, q1 - ny, q2 - nu, 0, m1 - nu), &r21));
                    prop_assert!(close(&blk(&hs, q1 - ny, q2 - nu, m1 - nu, m2 - ny), &r22));
                }
            }
        }
    }

    #[test]
    fn select_and_scale(g in any_system(Dims::new((0, 5), (1, 4), (1, 4)), TimeDomain::Continuous),
                        ins in prop::collection::vec(0usize..4, 0..5),
                        outs in prop::collection::vec(0usize..4, 0..5),
                        w in -5.0..5.0f64) {
        let s = pt(w);
        let h = ev(&g, s);
        let valid = ins.iter().all(|&i| i < g.ninputs()) && outs.iter().all(|&i| i < g.noutputs());
        match select(&g, &ins, &outs) {
            Ok(sub) => {
                prop_assert!(valid);
                let hs = ev(&sub, s);
                for (a, &i) in outs.iter().enumerate() {
                    for (b, &j) in ins.iter().enumerate() {
                        prop_assert!((hs[(a, b)] - h[(i, j)]).norm() <= 1e-12 * (1.0 + h.norm()));
                    }
                }
            }
            Err(Error::InvalidArgument { .. }) => prop_assert!(!valid),
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
        let si: Vec<f64> = (0..g.ninputs()).map(|i| i as f64 - 1.5).collect();
        let so: Vec<f64> = (0..g.noutputs()).map(|i| 2.0 + i as f64).collect();
        let hi = ev(&scale_inputs(&g, &si).unwrap(), s);
        let ho = ev(&scale_outputs(&g, &so).unwrap(), s);
        let di = CM::from_diagonal(&nalgebra::DVector::from_iterator(si.len(), si.iter().map(|&x| c(x))));
        let dout = CM::from_diagonal(&nalgebra::DVector::from_iterator(so.len(), so.iter().map(|&x| c(x))));
        prop_assert!(close(&hi, &(&h * di)));
        prop_assert!(close(&ho, &(dout * &h)));
    }

    /// Arbitrary (mismatched) sizes and channel counts: every operation
    /// returns Ok or a named error, never panics, and Ok results have the
    /// documented shape.
    #[test]
    fn malformed_inputs_never_panic(
        g1 in any_system(dims_small(), TimeDomain::Continuous),
        g2 in any_system(dims_small(), TimeDomain::Continuous),
        nu in 0usize..5, ny in 0usize..5,
        discrete in any::<bool>(),
    ) {
        let g2 = if discrete {
            let (a, b, cc, d) = g2.into_parts();
            StateSpace::new_discrete(a, b, cc, d, 0.1).unwrap()
        } else { g2 };
        let same = !discrete;
        let check = |r: statespace::Result<StateSpace>| -> std::result::Result<Option<StateSpace>, TestCaseError> {
            match r {
                Ok(s) => Ok(Some(s)),
                Err(Error::DomainMismatch { .. }) => { prop_assert!(!same); Ok(None) }
                Err(Error::DimensionMismatch { .. }) | Err(Error::IllPosed { .. })
                    | Err(Error::InvalidArgument { .. }) => Ok(None),
                Err(e) => { prop_assert!(false, "unexpected error {e}"); Ok(None) }
            }
        };
        if let Some(s) = check(series(&g1, &g2))? {
            prop_assert_eq!((s.noutputs(), s.ninputs()), (g2.noutputs(), g1.ninputs()));
        }
        if let Some(s) = check(parallel(&g1, &g2))? {
            prop_assert_eq!((s.noutputs(), s.ninputs()), (g1.noutputs(), g1.ninputs()));
        }
        if let Some(s) = check(append(&g1, &g2))? {
            prop_assert_eq!(s.ninputs(), g1.ninputs() + g2.ninputs());
        }
        if let Some(s) = check(feedback(&g1, &g2, FeedbackSign::Negative))? {
            prop_assert_eq!((s.noutputs(), s.ninputs()), (g1.noutputs(), g1.ninputs()));
        }
        if let Some(s) = check(lft_lower(&g1, &g2, nu, ny))? {
            prop_assert_eq!((s.noutputs(), s.ninputs()), (g1.noutputs() - ny, g1.ninputs() - nu));
        }
        if let Some(s) = check(lft_upper(&g2, &g1, nu, ny))? {
            prop_assert_eq!((s.noutputs(), s.ninputs()), (g1.noutputs() - ny, g1.ninputs() - nu));
        }
        if let Some(s) = check(star(&g1, &g2, nu, ny))? {
            prop_assert_eq!(s.ninputs(), g1.ninputs() - nu + g2.ninputs() - ny);
            prop_assert_eq!(s.noutputs(), g1.noutputs() - ny + g2.noutputs() - nu);
        }
        check(select(&g1, &[nu], &[ny]))?;
        check(scale_inputs(&g1, &vec![1.0; nu]))?;
        let nan_rejected = matches!(
            scale_outputs(&g1, &[f64::NAN]),
            Err(Error::NonFinite { .. }) | Err(Error::DimensionMismatch { .. })
        );
        prop_assert!(nan_rejected);
    }
}

#[test]
fn domain_and_dimension_errors_name_the_problem() {
    let gc = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
    let gd1 = StateSpace::new_discrete(
        dmatrix![0.5],
        dmatrix![1.0],
        dmatrix![1.0],
        dmatrix![0.0],
        0.1,
    )
    .unwrap();
    let gd2 = StateSpace::new_discrete(
        dmatrix![0.5],
        dmatrix![1.0],
        dmatrix![1.0],
        dmatrix![0.0],
        0.2,
    )
    .unwrap();
    assert!(matches!(
        series(&gc, &gd1),
        Err(Error::DomainMismatch { .. })
    ));
    assert!(matches!(
        parallel(&gd1, &gd2),
        Err(Error::DomainMismatch { .. })
    ));
    assert!(matches!(
        feedback(&gd1, &gc, FeedbackSign::Negative),
        Err(Error::DomainMismatch { .. })
    ));
    assert!(matches!(
        lft_lower(&gd1, &gd2, 0, 0),
        Err(Error::DomainMismatch { .. })
    ));
    assert!(series(&gd1, &gd1).unwrap().is_discrete());
    let g23 = StateSpace::gain(DMatrix::zeros(2, 3), TimeDomain::Continuous).unwrap();
    match series(&g23, &gc) {
        Err(Error::DimensionMismatch { expected, got, .. }) => {
            assert_eq!(expected, (2, 3));
            assert_eq!(got.0, 1);
        }
        other => panic!("expected DimensionMismatch, got {other:?}"),
    }
    assert!(matches!(
        parallel(&g23, &gc),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        select(&g23, &[3], &[0]),
        Err(Error::InvalidArgument { what: "inputs", .. })
    ));
    assert!(matches!(
        select(&g23, &[0], &[2]),
        Err(Error::InvalidArgument {
            what: "outputs",
            ..
        })
    ));
    assert!(matches!(
        scale_inputs(&g23, &[1.0]),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        scale_outputs(&g23, &[1.0, f64::INFINITY]),
        Err(Error::NonFinite { .. })
    ));
}

#[test]
fn ill_posed_loops_are_errors() {
    let one = StateSpace::gain(dmatrix![1.0], TimeDomain::Continuous).unwrap();
    let minus = StateSpace::gain(dmatrix![-1.0], TimeDomain::Continuous).unwrap();
    // u = r − K y with D_G D_K = −1: I + D_K D_G = 0
    assert!(matches!(
        feedback(&one, &minus, FeedbackSign::Negative),
        Err(Error::IllPosed {
            what: "feedback",
            ..
        })
    ));
    assert!(matches!(
        feedback(&one, &one, FeedbackSign::Positive),
        Err(Error::IllPosed { .. })
    ));
    assert!(feedback(&one, &one, FeedbackSign::Negative).is_ok());
    // lft: D22 = 2, DK = 0.5 → I − D22 DK = 0
    let p = StateSpace::gain(dmatrix![1.0, 1.0; 1.0, 2.0], TimeDomain::Continuous).unwrap();
    let k = StateSpace::gain(dmatrix![0.5], TimeDomain::Continuous).unwrap();
    assert!(matches!(
        lft_lower(&p, &k, 1, 1),
        Err(Error::IllPosed {
            what: "lft_lower",
            ..
        })
    ));
    let k = StateSpace::gain(dmatrix![0.25], TimeDomain::Continuous).unwrap();
    // closed loop: 1 + 1·0.25·(1 − 2·0.25)⁻¹·1 = 1.5
    let cl = lft_lower(&p, &k, 1, 1).unwrap();
    assert!((cl.d()[(0, 0)] - 1.5).abs() < 1e-15);
}

/// Closing a first-order plant 1/(s+1) with an integral controller
/// k/s by negative feedback: characteristic polynomial s² + s + k.
#[test]
fn feedback_closed_loop_poles() {
    let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
    let k = StateSpace::new(dmatrix![0.0], dmatrix![1.0], dmatrix![4.0], dmatrix![0.0]).unwrap();
    let cl = feedback(&g, &k, FeedbackSign::Negative).unwrap();
    let a = cl.a();
    // trace = −1, det = k = 4
    assert!((a.trace() + 1.0).abs() < 1e-14);
    assert!((a.determinant() - 4.0).abs() < 1e-14);
    // DC gain of G/(1 + KG) with K(0) = ∞ is 0
    let h0 = evalfr(&cl, c(0.0)).unwrap();
    assert!(h0[(0, 0)].norm() < 1e-14);
}

#[test]
fn select_keeps_signal_names() {
    let g = StateSpace::gain(dmatrix![1.0, 2.0; 3.0, 4.0], TimeDomain::Continuous)
        .unwrap()
        .with_names(SignalNames {
            inputs: vec!["u1".into(), "u2".into()],
            outputs: vec!["y1".into(), "y2".into()],
            states: vec![],
        })
        .unwrap();
    let s = select(&g, &[1], &[1, 0]).unwrap();
    assert_eq!(s.names().inputs, vec!["u2".to_string()]);
    assert_eq!(s.names().outputs, vec!["y2".to_string(), "y1".to_string()]);
    assert_eq!(s.d(), &dmatrix![4.0; 2.0]);
}
