//! The studies, one module per paper (and the free simulation).
//!
//! Each exposes a `Tuning` (serde, with the paper's values as defaults) and
//! `run(&Context) -> Result<StudyOutput>`, which designs on the linear
//! models, runs on the nonlinear mill, writes CSV and SVG files into
//! `<out>/<study>/` and returns metrics and a report section.

pub mod ddc;
pub mod identify;
