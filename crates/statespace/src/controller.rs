//! Real-time discrete controllers.
//!
//! One trait, [`DiscreteController`], for everything that runs in a sampled
//! loop: measurements `y` and references `r` in, control `u` out, once per
//! sampling period, with **no allocation per step** (buffers are sized at
//! construction). The state-space implementation [`StateSpaceController`]
//! runs any discrete model `x⁺ = A x + B [y; r]`, `u = C x + D [y; r]`;
//! later crates (LQ/preview, H∞, DDC) implement the trait for their own
//! controllers so that the mill simulator can run any of them.
//!
//! Sign convention: the controller's output is the plant input itself; a
//! negative-feedback law `u = −K y` is a controller whose D (or C) carries −K.

use crate::{Error, Result, StateSpace};
use nalgebra::{DMatrix, DVector};

/// A controller stepped once per sampling period.
pub trait DiscreteController {
    /// Sampling period in seconds.
    fn ts(&self) -> f64;
    /// Number of measurements expected in `y`.
    fn n_measurements(&self) -> usize;
    /// Number of references expected in `r` (0 for a pure regulator).
    fn n_references(&self) -> usize;
    /// Number of control signals written to `u`.
    fn n_controls(&self) -> usize;
    /// Computes `u(k)` from `y(k)` and `r(k)` and advances the internal state.
    /// Errors (without touching the state) when a slice has the wrong length.
    fn step(&mut self, y: &[f64], r: &[f64], u: &mut [f64]) -> Result<()>;
    /// Returns the internal state to its initial value.
    fn reset(&mut self);
}

/// Checks the slice lengths of a [`DiscreteController::step`] call.
pub fn check_step_sizes<C: DiscreteController + ?Sized>(
    c: &C,
    y: &[f64],
    r: &[f64],
    u: &[f64],
) -> Result<()> {
    let chk = |what: &'static str, k: usize, got: usize| {
        if k == got {
            Ok(())
        } else {
            Err(Error::DimensionMismatch {
                what,
                expected: (k, 1),
                got: (got, 1),
            })
        }
    };
    chk("controller measurements y", c.n_measurements(), y.len())?;
    chk("controller references r", c.n_references(), r.len())?;
    chk("controller output u", c.n_controls(), u.len())
}

/// A discrete state-space controller with inputs `[y; r]` and output `u`.
#[derive(Debug, Clone)]
pub struct StateSpaceController {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    ts: f64,
    ny: usize,
    nr: usize,
    x: DVector<f64>,
    x0: DVector<f64>,
    xn: DVector<f64>,
}

impl StateSpaceController {
    /// Wraps a discrete model whose first `ny` inputs are measurements and
    /// whose remaining inputs are references.
    pub fn new(k: &StateSpace, ny: usize) -> Result<Self> {
        let ts = k.require_discrete("StateSpaceController")?;
        if ny > k.ninputs() {
            return Err(Error::InvalidArgument {
                what: "ny",
                detail: format!(
                    "{ny} measurements but the controller has only {} inputs",
                    k.ninputs()
                ),
            });
        }
        let n = k.nstates();
        Ok(Self {
            a: k.a().clone(),
            b: k.b().clone(),
            c: k.c().clone(),
            d: k.d().clone(),
            ts,
            ny,
            nr: k.ninputs() - ny,
            x: DVector::zeros(n),
            x0: DVector::zeros(n),
            xn: DVector::zeros(n),
        })
    }

    /// Sets the initial state used by [`DiscreteController::reset`] and
    /// resets to it.
    pub fn set_initial_state(&mut self, x0: &[f64]) -> Result<()> {
        if x0.len() != self.x.len() {
            return Err(Error::DimensionMismatch {
                what: "controller initial state",
                expected: (self.x.len(), 1),
                got: (x0.len(), 1),
            });
        }
        self.x0.copy_from_slice(x0);
        self.x.copy_from(&self.x0);
        Ok(())
    }

    /// The current controller state.
    pub fn state(&self) -> &[f64] {
        self.x.as_slice()
    }
}

impl DiscreteController for StateSpaceController {
    fn ts(&self) -> f64 {
        self.ts
    }
    fn n_measurements(&self) -> usize {
        self.ny
    }
    fn n_references(&self) -> usize {
        self.nr
    }
    fn n_controls(&self) -> usize {
        self.c.nrows()
    }
    fn step(&mut self, y: &[f64], r: &[f64], u: &mut [f64]) -> Result<()> {
        check_step_sizes(self, y, r, u)?;
        let n = self.x.len();
        let input = |j: usize| if j < self.ny { y[j] } else { r[j - self.ny] };
        for (i, ui) in u.iter_mut().enumerate() {
            let mut s = 0.0;
            for k in 0..n {
                s += self.c[(i, k)] * self.x[k];
            }
            for j in 0..self.ny + self.nr {
                s += self.d[(i, j)] * input(j);
            }
            *ui = s;
        }
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += self.a[(i, k)] * self.x[k];
            }
            for j in 0..self.ny + self.nr {
                s += self.b[(i, j)] * input(j);
            }
            self.xn[i] = s;
        }
        std::mem::swap(&mut self.x, &mut self.xn);
        Ok(())
    }
    fn reset(&mut self) {
        self.x.copy_from(&self.x0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn integrator_controller() {
        // x+ = x + (r - y) Ts, u = x : a discrete integrator of the error.
        let k = StateSpace::new_discrete(
            dmatrix![1.0],
            dmatrix![-0.1, 0.1],
            dmatrix![1.0],
            dmatrix![0.0, 0.0],
            0.1,
        )
        .unwrap();
        let mut c = StateSpaceController::new(&k, 1).unwrap();
        let mut u = [0.0];
        for _ in 0..10 {
            c.step(&[0.0], &[1.0], &mut u).unwrap();
        }
        assert!((u[0] - 0.9).abs() < 1e-12);
        assert!(c.step(&[0.0, 1.0], &[1.0], &mut u).is_err());
        c.reset();
        assert_eq!(c.state(), &[0.0]);
    }
}
