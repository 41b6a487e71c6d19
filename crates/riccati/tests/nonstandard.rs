//! Seed 001 §4: assumptions A1–A4 of the non-standard H∞ problem and the
//! pseudo-stabilising X∞ of eq. (26), cross-checked against the
//! stabilising X∞ of the transformed plant G̃ (error coordinates
//! x̄ = x_p − V_p x_w, which remove the weight's jω-axis modes).

use nalgebra::{dmatrix, DMatrix};
use riccati::{care, nonstandard_x, Error};
use statespace::StateSpace;

struct Built {
    plant: StateSpace,
    aw: DMatrix<f64>,
    ap: DMatrix<f64>,
    b1t: DMatrix<f64>,
    bp: DMatrix<f64>,
    cp: DMatrix<f64>,
    vp: DMatrix<f64>,
}

/// ẋ_p = A_p x_p + E C_w x_w + B u, ẋ_w = A_w x_w + B_w w (W_w with poles ±jω₀),
/// z = [C_p (x_p − V_p x_w); u], y = C_y (x_p − V_p x_w) + w.
fn build(a4_ok: bool) -> Built {
    let w0 = 25.13; // seed 001: backup-roll eccentricity, period 0.25 s
    let ap = dmatrix![-1.0, 2.0; 0.0, -3.0];
    let e = dmatrix![0.0; 1.0];
    let cw = dmatrix![1.0, 0.0];
    let aw = dmatrix![0.0, w0; -w0, 0.0];
    let bw = dmatrix![0.0; 1.0];
    let bp = dmatrix![0.0; 1.0];
    let cp = dmatrix![1.0, 0.0];
    let cy = dmatrix![1.0, 1.0];
    let vp = statespace::sylvester(&ap, &(-&aw), &(-(&e * &cw))).unwrap();
    let mut a = DMatrix::zeros(4, 4);
    a.view_mut((0, 0), (2, 2)).copy_from(&ap);
    a.view_mut((0, 2), (2, 2)).copy_from(&(&e * &cw));
    a.view_mut((2, 2), (2, 2)).copy_from(&aw);
    let mut b = DMatrix::zeros(4, 2);
    b.view_mut((2, 0), (2, 1)).copy_from(&bw);
    b.view_mut((0, 1), (2, 1)).copy_from(&bp);
    let mut c = DMatrix::zeros(3, 4);
    c.view_mut((0, 0), (1, 2)).copy_from(&cp);
    c.view_mut((0, 2), (1, 2)).copy_from(&(-(&cp * &vp)));
    c.view_mut((2, 0), (1, 2)).copy_from(&cy);
    if a4_ok {
        c.view_mut((2, 2), (1, 2)).copy_from(&(-(&cy * &vp)));
    } else {
        c.view_mut((2, 2), (1, 2)).copy_from(&dmatrix![1.0, 0.0]);
    }
    let d = dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0];
    let plant = StateSpace::new(a, b, c, d).unwrap();
    Built {
        plant,
        aw,
        ap,
        b1t: -(&vp * &bw),
        bp,
        cp,
        vp,
    }
}

#[test]
fn pseudo_x_equals_transformed_plant() {
    let bt = build(true);
    let gamma = 5.0;
    let ns = nonstandard_x(&bt.plant, 1, 1, &bt.aw, gamma).unwrap();
    assert!(ns.a3_residual < 1e-10 && ns.a4_residual < 1e-10);
    assert!(ns.pseudo.xv < 1e-12);
    assert!(ns.pseudo.max_re_other < 0.0);
    // G̃: ẋ̄ = A_p x̄ − V_p B_w w + B u, z = [C_p x̄; u].
    let mut bb = DMatrix::zeros(2, 2);
    bb.columns_mut(0, 1).copy_from(&bt.b1t);
    bb.columns_mut(1, 1).copy_from(&bt.bp);
    let q = bt.cp.transpose() * &bt.cp;
    let r = dmatrix![-gamma * gamma, 0.0; 0.0, 1.0];
    let xt = care(&bt.ap, &bb, &q, &r, None).unwrap().x;
    let mut t = DMatrix::zeros(2, 4);
    t.view_mut((0, 0), (2, 2)).fill_with_identity();
    t.view_mut((0, 2), (2, 2)).copy_from(&(-&bt.vp));
    let x_ref = t.transpose() * xt * &t;
    let err = (&ns.pseudo.x - &x_ref).norm() / x_ref.norm();
    assert!(err < 1e-9, "X vs transformed plant: {err:e}");
    // The plain (stabilising) H∞ Riccati equation has no solution here.
    assert!(riccati::hinfsyn_gamma(&bt.plant, 1, 1, gamma, &Default::default()).is_err());
}

#[test]
fn a4_violation_is_named() {
    let bt = build(false);
    match nonstandard_x(&bt.plant, 1, 1, &bt.aw, 5.0) {
        Err(Error::AssumptionViolated { which, .. }) => assert_eq!(which, "A4"),
        other => panic!("expected A4 violation, got {other:?}"),
    }
}
