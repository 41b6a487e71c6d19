//! Builds a lightly damped second-order model and prints its poles.
use nalgebra::dmatrix;
use statespace::StateSpace;

fn main() -> Result<(), statespace::Error> {
    let g = StateSpace::new(
        dmatrix![0.0, 1.0; -4.0, -0.4],
        dmatrix![0.0; 4.0],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )?;
    let poles = statespace::linalg::eigenvalues(g.a())?;
    println!("order {} model, poles {:?}", g.nstates(), poles);
    Ok(())
}
