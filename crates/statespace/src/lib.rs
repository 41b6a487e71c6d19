//! # statespace — linear time-invariant models for control engineering
//!
//! Continuous and discrete state-space models ([`StateSpace`]) with what a
//! control engineer reaches for every day: discretisation (`c2d`, `d2c`),
//! simulation (`lsim`, `step`, `impulse`), frequency response (`freqresp`,
//! `sigma`, principal directions), norms (`hinf_norm`, `h2_norm`),
//! interconnection (`series`, `parallel`, `feedback`, `append`, `lft`,
//! `star`), analysis (poles, transmission zeros, controllability and
//! observability, minimal realisation), and Lyapunov / Sylvester equations.
//!
//! Public matrices are `nalgebra::DMatrix<f64>`; decompositions run on faer
//! through [`linalg`]. Every fallible function returns [`Result`] with an
//! [`Error`] that names the problem. Names follow MATLAB and python-control.
#![deny(missing_docs)]

pub mod controller;
pub mod error;
pub mod linalg;
pub mod model;
#[cfg(feature = "testing")]
pub mod testing;

pub use controller::*;
pub use error::{Error, Result};
pub use model::*;
