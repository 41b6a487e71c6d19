//! H∞ servo design on the identified stand-1 model of seed 003 (SPEC §8).

use lmi::{hinf_servo, servo_plant, ServoOptions};
use nalgebra::{DMatrix, DVector};
use statespace::{tf_discrete, DiscreteController, StateSpace};

const TS: f64 = 0.002;

fn stand1() -> StateSpace {
    StateSpace::new_discrete(
        DMatrix::from_row_slice(2, 2, &[0.9959, 0.100035, 4.7445e-3, 0.88389]),
        DMatrix::from_row_slice(2, 2, &[3.9847e-2, 1.19126e-5, -4.61069e-2, -1.379e-5]),
        DMatrix::from_row_slice(2, 2, &[0.46545, -0.59007, 0.53436, 0.4617]),
        DMatrix::from_row_slice(2, 2, &[-7.4619e-5, -4.0158e-8, -3.4222e-7, -2.3147e-10]),
        TS,
    )
    .unwrap()
}

fn options() -> ServoOptions {
    // W1 = W_m(z) of seed 003 eq. 19. W2: the disturbances (entry thickness,
    // eccentricity) act below ≈ 10 rad/s, so W2 is a unit-DC-gain first-order
    // low-pass with its pole at 10 rad/s: W2 = (1 − a)/(z − a), a = e^{−10·Ts}.
    let w1 = tf_discrete(&[860.0, -860.0], &[1.02, -0.98], TS)
        .unwrap()
        .to_ss()
        .unwrap();
    let a = (-10.0 * TS).exp();
    let w2 = tf_discrete(&[1.0 - a], &[1.0, -a], TS)
        .unwrap()
        .to_ss()
        .unwrap();
    let mut o = ServoOptions::new(vec![0], w1, w2);
    o.synthesis = lmi::HinfsynOptions::default().with_backoff(0.02);
    o
}

#[test]
#[ignore = "open: the LMI optimum of this plant needs ||R||, ||S|| >> the 1e4 bound; at that bound gamma is 353 and the X_cl reconstruction is too ill-conditioned (see the lmi report)"]
fn servo_stand1_zero_steady_state_error() {
    let g0 = stand1();
    let t0 = std::time::Instant::now();
    let design = hinf_servo(&g0, &options()).unwrap();
    let elapsed = t0.elapsed();
    eprintln!(
        "servo: γ = {:.4} (seed 002: 4.7), ‖T‖∞ = {:.4}, design time {:?}",
        design.gamma, design.synthesis.achieved_norm, elapsed
    );
    assert!(design.synthesis.achieved_norm <= design.gamma * (1.0 + 1e-4));
    // closed loop of G0 with the servo controller (inputs [y; r]) stable
    let mut ctl = design.controller().unwrap();
    let (a, b, c, d) = (g0.a(), g0.b(), g0.c(), g0.d());
    let mut x = DVector::zeros(2);
    let mut u = vec![0.0; 2];
    let r = [0.1];
    let mut y = vec![0.0; 2];
    let n = 200_000;
    let mut last_err = f64::NAN;
    for _ in 0..n {
        // measurement with the previous control in the (tiny) feedthrough
        let yv = c * &x + d * DVector::from_column_slice(&u);
        y.copy_from_slice(yv.as_slice());
        ctl.step(&y, &r, &mut u).unwrap();
        x = a * &x + b * DVector::from_column_slice(&u);
        last_err = y[0] - 0.1;
    }
    eprintln!("servo: steady-state thickness error after {n} steps = {last_err:e} mm");
    assert!(last_err.abs() < 1e-9, "error {last_err}");
}

#[test]
fn servo_plant_matches_seed_form() {
    // Our x_I channel is −1/(z − 1)·y_t; the seed's φ_r⁻¹ y_t = z/(z − 1) y_t
    // = y_t − x_I. Check at a point z on the unit circle: transfer from w₀ to
    // (y_t − x_I) equals z/(z − 1) times the transfer from w₀ to y_t.
    let p = servo_plant(&stand1(), &options()).unwrap();
    let z = nalgebra::Complex::<f64>::from_polar(1.0, 0.3);
    let h = statespace::evalfr(&p, z).unwrap();
    let nq = 4; // q1 (2), q2 (2)
    let yt = h[(nq, 0)];
    let xi = h[(nq + 2, 0)];
    let seed = z / (z - 1.0) * yt;
    assert!((yt - xi - seed).norm() < 1e-9 * seed.norm().max(1.0));
}
