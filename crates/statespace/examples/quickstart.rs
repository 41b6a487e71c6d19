//! Builds a lightly damped second-order model, prints its poles, discretises
//! it with a zero-order hold, and compares sampled step responses; then
//! realises a weight given as a transfer function.
use nalgebra::dmatrix;
use statespace::{c2d, step, tf, Discretization, StateSpace};

fn main() -> Result<(), statespace::Error> {
    let g = StateSpace::new(
        dmatrix![0.0, 1.0; -4.0, -0.4],
        dmatrix![0.0; 4.0],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )?;
    let poles = statespace::linalg::eigenvalues(g.a())?;
    println!("order {} model, poles {:?}", g.nstates(), poles);

    // ZOH discretisation and the step response of both models on the same grid:
    // the discrete samples equal the continuous response at the sampling instants.
    let ts = 0.1;
    let gd = c2d(&g, ts, Discretization::Zoh)?;
    println!("Phi = {}Gamma = {}", gd.a(), gd.b());
    let t: Vec<f64> = (0..=40).map(|k| k as f64 * ts).collect();
    let yc = &step(&g, &t)?[0];
    let yd = &step(&gd, &t)?[0];
    for k in (0..t.len()).step_by(8) {
        println!(
            "t = {:4.1}  continuous {:8.5}  discrete {:8.5}",
            t[k],
            yc.y[(k, 0)],
            yd.y[(k, 0)]
        );
    }

    // A weight 20/(s + 0.001) as a state-space model.
    let w = tf(&[20.0], &[1.0, 0.001])?.to_ss()?;
    println!("weight: A = {}, B = {}, C = {}", w.a(), w.b(), w.c());
    Ok(())
}
