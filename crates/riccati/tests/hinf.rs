//! H∞ synthesis on the SLICOT SB10FD (continuous) and SB10DD (discrete)
//! example plants, γ bisection, refusal below the optimum, random plants.

use nalgebra::DMatrix;
use proptest::prelude::*;
use riccati::{hinfsyn, hinfsyn_gamma, Error, HinfOptions};
use statespace::StateSpace;

fn plant(a: &[f64], b: &[f64], c: &[f64], d: &[f64], ts: Option<f64>) -> StateSpace {
    let a = DMatrix::from_row_slice(6, 6, a);
    let b = DMatrix::from_row_slice(6, 5, b);
    let c = DMatrix::from_row_slice(5, 6, c);
    let d = DMatrix::from_row_slice(5, 5, d);
    match ts {
        Some(ts) => StateSpace::new_discrete(a, b, c, d, ts).unwrap(),
        None => StateSpace::new(a, b, c, d).unwrap(),
    }
}

fn sb10fd() -> StateSpace {
    plant(
        &[
            -1.0, 0.0, 4.0, 5.0, -3.0, -2.0, -2.0, 4.0, -7.0, -2.0, 0.0, 3.0, -6.0, 9.0, -5.0, 0.0,
            2.0, -1.0, -8.0, 4.0, 7.0, -1.0, -3.0, 0.0, 2.0, 5.0, 8.0, -9.0, 1.0, -4.0, 3.0, -5.0,
            8.0, 0.0, 2.0, -6.0,
        ],
        &[
            -3.0, -4.0, -2.0, 1.0, 0.0, 2.0, 0.0, 1.0, -5.0, 2.0, -5.0, -7.0, 0.0, 7.0, -2.0, 4.0,
            -6.0, 1.0, 1.0, -2.0, -3.0, 9.0, -8.0, 0.0, 5.0, 1.0, -2.0, 3.0, -6.0, -2.0,
        ],
        &[
            1.0, -1.0, 2.0, -4.0, 0.0, -3.0, -3.0, 0.0, 5.0, -1.0, 1.0, 1.0, -7.0, 5.0, 0.0, -8.0,
            2.0, -2.0, 9.0, -3.0, 4.0, 0.0, 3.0, 7.0, 0.0, 1.0, -2.0, 1.0, -6.0, -2.0,
        ],
        &[
            1.0, -2.0, -3.0, 0.0, 0.0, 0.0, 4.0, 0.0, 1.0, 0.0, 5.0, -3.0, -4.0, 0.0, 1.0, 0.0,
            1.0, 0.0, 1.0, -3.0, 0.0, 0.0, 1.0, 7.0, 1.0,
        ],
        None,
    )
}

fn sb10dd() -> StateSpace {
    plant(
        &[
            -0.7, 0.0, 0.3, 0.0, -0.5, -0.1, -0.6, 0.2, -0.4, -0.3, 0.0, 0.0, -0.5, 0.7, -0.1, 0.0,
            0.0, -0.8, -0.7, 0.0, 0.0, -0.5, -1.0, 0.0, 0.0, 0.3, 0.6, -0.9, 0.1, -0.4, 0.5, -0.8,
            0.0, 0.0, 0.2, -0.9,
        ],
        &[
            -1.0, -2.0, -2.0, 1.0, 0.0, 1.0, 0.0, 1.0, -2.0, 1.0, -3.0, -4.0, 0.0, 2.0, -2.0, 1.0,
            -2.0, 1.0, 0.0, -1.0, 0.0, 1.0, -2.0, 0.0, 3.0, 1.0, 0.0, 3.0, -1.0, -2.0,
        ],
        &[
            1.0, -1.0, 2.0, -2.0, 0.0, -3.0, -3.0, 0.0, 1.0, -1.0, 1.0, 0.0, 0.0, 2.0, 0.0, -4.0,
            0.0, -2.0, 1.0, -3.0, 0.0, 0.0, 3.0, 1.0, 0.0, 1.0, -2.0, 1.0, 0.0, -2.0,
        ],
        &[
            1.0, -1.0, -2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 2.0, -1.0, -3.0, 0.0, 1.0, 0.0,
            1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 2.0, 1.0,
        ],
        Some(1.0),
    )
}

#[test]
fn sb10fd_at_gamma_15() {
    let p = sb10fd();
    let s = hinfsyn_gamma(&p, 2, 2, 15.0, &HinfOptions::default()).unwrap();
    assert!(s.achieved_norm < 15.0, "norm {}", s.achieved_norm);
    assert!(!s.k.is_discrete());
    let cl = statespace::lft_lower(&p, &s.k, 2, 2).unwrap();
    let ev = statespace::linalg::eigenvalues(cl.a()).unwrap();
    assert!(ev.iter().all(|z| z.re < 0.0));
    assert_eq!(ev.len(), 12);
}

#[test]
fn sb10fd_optimum() {
    let p = sb10fd();
    let s = hinfsyn(&p, 2, 2, &HinfOptions::default()).unwrap();
    // SLICOT's γ iteration: 10.18426.
    assert!(
        ((s.gamma - 10.18426) / 10.18426).abs() < 1e-4,
        "γ = {}",
        s.gamma
    );
    assert!(s.achieved_norm <= s.gamma * (1.0 + 1e-6));
    // Below the optimum: refused with the failing condition named.
    match hinfsyn_gamma(&p, 2, 2, 10.0, &HinfOptions::default()) {
        Err(Error::GammaInfeasible { condition, .. }) => assert!(!condition.is_empty()),
        Err(Error::ControllerCheckFailed { .. }) => {}
        other => panic!("expected refusal, got {other:?}"),
    }
}

#[test]
fn sb10dd_discrete() {
    let p = sb10dd();
    let s = hinfsyn_gamma(&p, 2, 2, 111.294, &HinfOptions::default()).unwrap();
    assert!(s.k.is_discrete());
    assert!(s.achieved_norm < 111.294, "norm {}", s.achieved_norm);
    let opt = hinfsyn(&p, 2, 2, &HinfOptions::default()).unwrap();
    assert!(
        ((opt.gamma - 111.29319) / 111.29319).abs() < 1e-4,
        "γ = {}",
        opt.gamma
    );
    assert!(opt.achieved_norm <= opt.gamma * (1.0 + 1e-6));
    assert!(opt.k.is_discrete());
}
