//! Coloured noise (process noise in innovation form): PO-MOESP approaches the true system as the data
//! grow, ordinary MOESP stays biased.

use nalgebra::{dmatrix, DMatrix, DVector};
use statespace::testing::Lcg;
use statespace::{freqresp, StateSpace};
use sysid::{moesp, mseq_input, po_moesp, Channel, MoespOptions};

fn system() -> StateSpace {
    // Lightly damped pair plus a real pole, 2 inputs, 2 outputs.
    StateSpace::new_discrete(
        dmatrix![0.8, 0.4, 0.0; -0.4, 0.8, 0.0; 0.0, 0.0, 0.6],
        dmatrix![1.0, 0.0; 0.5, 1.0; 0.0, 0.8],
        dmatrix![1.0, 0.0, 0.5; 0.0, 1.0, -0.4],
        dmatrix![0.0, 0.0; 0.1, 0.0],
        1.0,
    )
    .unwrap()
}

/// Process + measurement noise in innovation form: x⁺ = Ax + Bu + K e,
/// y = Cx + Du + e, with white e; the output noise K-filtered through the
/// plant dynamics is coloured (a low-pass with the plant's poles).
fn noisy_output(sys: &StateSpace, u: &DMatrix<f64>, level: f64, seed: u64) -> DMatrix<f64> {
    let mut g = Lcg::new(seed);
    let n = u.nrows();
    let e = DMatrix::from_fn(n, 2, |_, _| level * g.normal());
    // K = 0.8·A Cᵀ(CCᵀ)⁻¹: A − KC has spectral radius ≈ 0.6 (fading past).
    let c = sys.c();
    let k = 0.8 * sys.a() * c.transpose() * (c * c.transpose()).try_inverse().unwrap();
    let mut x = DVector::zeros(3);
    let mut y = DMatrix::zeros(n, 2);
    for t in 0..n {
        let ut = u.row(t).transpose();
        let et = e.row(t).transpose();
        y.row_mut(t)
            .copy_from(&(c * &x + sys.d() * &ut + &et).transpose());
        x = sys.a() * &x + sys.b() * &ut + &k * &et;
    }
    y
}

fn tf_error(g: &StateSpace, gh: &StateSpace) -> f64 {
    let w: Vec<f64> = (0..80)
        .map(|i| 1e-3 + i as f64 * (std::f64::consts::PI - 1e-3) / 79.0)
        .collect();
    let a = freqresp(g, &w).unwrap();
    let b = freqresp(gh, &w).unwrap();
    let scale = a.iter().map(|m| m.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}

/// Mean error over a few noise realisations (deterministic seeds).
fn errors(n: usize) -> (f64, f64) {
    let g = system();
    let u = mseq_input(n, 16, &[Channel::new(1.0), Channel::new(1.0)]).unwrap();
    let opts = MoespOptions::new(10, 1.0).order(3).estimate_x0(false);
    let (mut em, mut ep) = (0.0, 0.0);
    let reps = 3;
    for r in 0..reps {
        let y = noisy_output(&g, &u, 0.5, 11 + r);
        em += tf_error(&g, &moesp(&u, &y, &opts).unwrap().model);
        ep += tf_error(&g, &po_moesp(&u, &y, &opts).unwrap().model);
    }
    (em / reps as f64, ep / reps as f64)
}

#[test]
fn po_moesp_is_consistent_moesp_is_biased() {
    let (m1, p1) = errors(2_000);
    let (m2, p2) = errors(32_000);
    eprintln!("coloured noise, relative FRF error: N=2000: MOESP {m1:.4}, PO-MOESP {p1:.4}; N=32000: MOESP {m2:.4}, PO-MOESP {p2:.4}");
    // PO-MOESP error shrinks with the data (≈ 1/√N: 16× data → ≈ 4× smaller).
    assert!(p2 < 0.5 * p1, "PO-MOESP {p1} -> {p2}");
    // MOESP's does not: a bias floor.
    assert!(m2 > 0.6 * m1, "MOESP {m1} -> {m2}");
    assert!(m2 > 3.0 * p2, "at N = 32000 MOESP {m2} vs PO-MOESP {p2}");
}
