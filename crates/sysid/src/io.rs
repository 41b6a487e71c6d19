//! Data in and out: I/O records as CSV, models as JSON.
//!
//! # What it solves
//! Real plant data arrive as CSV files with a header naming the channels
//! (`tcm identify --data file.csv`); identified models and designed
//! controllers leave as JSON (state space with sampling time and names) to
//! be loaded again elsewhere.
//!
//! # Method
//! CSV through the `csv` crate: the first non-comment line (`#` starts a
//! comment) is the header; every further line must have as many fields and
//! parse as a finite number. JSON through serde: matrices row by row.
//!
//! # Errors
//! [`Error::WrongColumnCount`] (line, expected, got), [`Error::Parse`] (line
//! and column name, e.g. a `NaN` or an empty field), [`Error::Io`] (path and
//! OS message), [`Error::Json`], and the model constructor's checks.
//!
//! # References
//! RFC 4180 (CSV); MATLAB `iddata` (named channels).

use crate::{Error, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use statespace::{SignalNames, StateSpace, TimeDomain};
use std::path::Path;

/// A table of samples with named channels (rows = samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Channel names from the header.
    pub names: Vec<String>,
    /// Samples × channels.
    pub data: DMatrix<f64>,
}

impl Table {
    /// The columns with the given names, in that order.
    pub fn columns(&self, names: &[&str]) -> Result<DMatrix<f64>> {
        let idx: Vec<usize> = names
            .iter()
            .map(|n| {
                self.names
                    .iter()
                    .position(|h| h == n)
                    .ok_or_else(|| Error::InvalidArgument {
                        what: "column name",
                        detail: format!("no column {n:?}; the header has {:?}", self.names),
                    })
            })
            .collect::<Result<_>>()?;
        Ok(DMatrix::from_fn(self.data.nrows(), idx.len(), |i, j| {
            self.data[(i, idx[j])]
        }))
    }
}

/// Parses CSV text (`file` names the source in errors).
pub fn read_csv_str(text: &str, file: &str) -> Result<Table> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header_err = |e: csv::Error| Error::Parse {
        file: file.to_string(),
        line: e.position().map(|p| p.line() as usize).unwrap_or(1),
        column: "header".into(),
        detail: e.to_string(),
    };
    let names: Vec<String> = rdr
        .headers()
        .map_err(header_err)?
        .iter()
        .map(|s| s.to_string())
        .collect();
    if names.is_empty() || names.iter().all(|n| n.is_empty()) {
        return Err(Error::Parse {
            file: file.to_string(),
            line: 1,
            column: "header".into(),
            detail: "missing header line naming the channels".into(),
        });
    }
    let mut values = Vec::new();
    let mut rows = 0;
    for rec in rdr.records() {
        let rec = rec.map_err(|e| Error::Parse {
            file: file.to_string(),
            line: e.position().map(|p| p.line() as usize).unwrap_or(0),
            column: "-".into(),
            detail: e.to_string(),
        })?;
        let line = rec
            .position()
            .map(|p| p.line() as usize)
            .unwrap_or(rows + 2);
        if rec.len() != names.len() {
            return Err(Error::WrongColumnCount {
                file: file.to_string(),
                line,
                expected: names.len(),
                got: rec.len(),
            });
        }
        for (j, field) in rec.iter().enumerate() {
            let v: f64 = field.parse().map_err(|_| Error::Parse {
                file: file.to_string(),
                line,
                column: names[j].clone(),
                detail: format!("{field:?} is not a number"),
            })?;
            if !v.is_finite() {
                return Err(Error::Parse {
                    file: file.to_string(),
                    line,
                    column: names[j].clone(),
                    detail: format!("{field:?} is not a finite number"),
                });
            }
            values.push(v);
        }
        rows += 1;
    }
    let c = names.len();
    Ok(Table {
        names,
        data: DMatrix::from_row_slice(rows, c, &values),
    })
}

/// Reads a CSV file with a header line.
pub fn read_csv(path: impl AsRef<Path>) -> Result<Table> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|e| Error::Io {
        path: p.display().to_string(),
        detail: e.to_string(),
    })?;
    read_csv_str(&text, &p.display().to_string())
}

/// CSV text of a table (header, then one line per sample; full precision).
pub fn write_csv_string(names: &[String], data: &DMatrix<f64>) -> Result<String> {
    if names.len() != data.ncols() {
        return Err(Error::DimensionMismatch {
            what: "channel names vs data columns",
            expected: (data.nrows(), names.len()),
            got: data.shape(),
        });
    }
    crate::data::ensure_finite("table to write", data)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    let ioerr = |e: csv::Error| Error::Io {
        path: "<memory>".into(),
        detail: e.to_string(),
    };
    w.write_record(names).map_err(ioerr)?;
    for i in 0..data.nrows() {
        w.write_record(data.row(i).iter().map(|v| format!("{v:e}")))
            .map_err(ioerr)?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Io {
        path: "<memory>".into(),
        detail: e.to_string(),
    })?;
    String::from_utf8(bytes).map_err(|e| Error::Io {
        path: "<memory>".into(),
        detail: e.to_string(),
    })
}

/// Writes a CSV file.
pub fn write_csv(path: impl AsRef<Path>, names: &[String], data: &DMatrix<f64>) -> Result<()> {
    let s = write_csv_string(names, data)?;
    let p = path.as_ref();
    std::fs::write(p, s).map_err(|e| Error::Io {
        path: p.display().to_string(),
        detail: e.to_string(),
    })
}

/// The JSON form of a state-space model (matrices row by row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// A, n rows.
    pub a: Vec<Vec<f64>>,
    /// B.
    pub b: Vec<Vec<f64>>,
    /// C.
    pub c: Vec<Vec<f64>>,
    /// D.
    pub d: Vec<Vec<f64>>,
    /// Sampling time in seconds; absent for continuous models.
    pub ts: Option<f64>,
    /// Input, output and state names (may be empty).
    #[serde(default)]
    pub inputs: Vec<String>,
    /// Output names.
    #[serde(default)]
    pub outputs: Vec<String>,
    /// State names.
    #[serde(default)]
    pub states: Vec<String>,
    /// Sizes (n, m, p), so that empty matrices keep their shape.
    pub dims: (usize, usize, usize),
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

fn mat(what: &str, v: &[Vec<f64>], r: usize, c: usize) -> Result<DMatrix<f64>> {
    if v.len() != r && !(r == 0 && v.is_empty()) || v.iter().any(|row| row.len() != c) {
        return Err(Error::Json(format!("matrix {what} must be {r}×{c}")));
    }
    Ok(DMatrix::from_fn(r, c, |i, j| v[i][j]))
}

/// JSON text of a model.
pub fn model_to_json(model: &StateSpace) -> Result<String> {
    let n = model.names();
    let f = ModelFile {
        a: rows(model.a()),
        b: rows(model.b()),
        c: rows(model.c()),
        d: rows(model.d()),
        ts: model.ts(),
        inputs: n.inputs.clone(),
        outputs: n.outputs.clone(),
        states: n.states.clone(),
        dims: (model.nstates(), model.ninputs(), model.noutputs()),
    };
    serde_json::to_string_pretty(&f).map_err(|e| Error::Json(e.to_string()))
}

/// A model from JSON text (checked by the `StateSpace` constructor).
pub fn model_from_json(text: &str) -> Result<StateSpace> {
    let f: ModelFile = serde_json::from_str(text).map_err(|e| Error::Json(e.to_string()))?;
    let (n, m, p) = f.dims;
    let domain = match f.ts {
        Some(ts) => TimeDomain::Discrete { ts },
        None => TimeDomain::Continuous,
    };
    let sys = StateSpace::with_domain(
        mat("A", &f.a, n, n)?,
        mat("B", &f.b, n, m)?,
        mat("C", &f.c, p, n)?,
        mat("D", &f.d, p, m)?,
        domain,
    )?;
    Ok(sys.with_names(SignalNames {
        inputs: f.inputs,
        outputs: f.outputs,
        states: f.states,
    })?)
}

/// Writes a model file.
pub fn save_model(path: impl AsRef<Path>, model: &StateSpace) -> Result<()> {
    let p = path.as_ref();
    std::fs::write(p, model_to_json(model)?).map_err(|e| Error::Io {
        path: p.display().to_string(),
        detail: e.to_string(),
    })
}

/// Reads a model file.
pub fn load_model(path: impl AsRef<Path>) -> Result<StateSpace> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|e| Error::Io {
        path: p.display().to_string(),
        detail: e.to_string(),
    })?;
    model_from_json(&text)
}
