//! Taylor linearisation of the mill at its set-up: influence coefficients,
//! the coupled N-stand model, the 4th-order stand model of seed 001 and the
//! 3rd-order stand model of seed 000 with its state transformation T_i and
//! the inter-stand interaction terms of seed 000 eq. (9).
//!
//! # What it solves
//! Small-signal models of the simulator ([`crate::Simulator`]) around the
//! [`OperatingPoint`]:
//! * [`InfluenceCoefficients`]: ∂P/∂(H, h, τ_b, τ_f) and ∂f/∂(H, h, τ_b, τ_f)
//!   of each stand (seed 001 eqs. 1–2, seed 000 eqs. 1–2);
//! * [`LinearMill::coupled`]: all stands at once, states
//!   [ΔS₁…ΔS_N, ΔV_R1…ΔV_RN, Δτ₁…Δτ_{N−1} (, ΔP₁…ΔP_N)], inputs
//!   [ΔS_p1…ΔS_pN, ΔV_p1…ΔV_pN, ΔH₁…ΔH_N, e₁…e_N], outputs
//!   [Δh₁…Δh_N, Δτ₁…Δτ_{N−1}]; the entry thicknesses ΔH_i of stands 2…N are
//!   inputs (the transport delays stay outside the finite-dimensional model);
//! * [`LinearMill::fourth_order`]: seed 001 appendix, x = [ΔS, ΔP, ΔV_R, Δτ],
//!   u = [ΔS_p, ΔV_p], w = [ΔH, e], y = [Δh, Δτ];
//! * [`LinearMill::third_order`]: seed 000 appendix, x = [ΔS, ΔV_R, Δτ] and,
//!   with [`ThirdOrder::transformed`], x_p = T x = [Δh*, Δτ, ΔV_R]
//!   (eq. 10: A_p = T A T⁻¹, B_p = T B, E_p = T E, C_p = C T⁻¹);
//! * [`LinearMill::interaction`]: the blocks A_{i,i−1}, A_{i,i+1}, E_{i,i−1},
//!   C_{i,i+1} of seed 000 eq. (9).
//!
//! Stand models: `stand` is the stand whose gap is an input, `tension` the
//! index k of the unit tension τ_k between stands k−1 and k (1 ≤ k ≤ N−1),
//! with `stand` = k (its back tension, as seed 000 and seed 001: the speed
//! input is then the roll speed of stand k−1, which the a₃,₂ = −(E/L)(1 + f_{i−1})
//! of seed 000 and a₄,₃ of seed 001 multiply) or `stand` = k − 1 (its front
//! tension, e.g. stand 1 with τ_b2; the speed input is its own). The stands
//! not modelled are held at set-up (gaps, speeds, other tensions fixed; the
//! neighbour across τ_k responds algebraically), exactly what
//! [`crate::Simulator::freeze_tension`] reproduces.
//!
//! # Method
//! Influence coefficients by central differences of the force and slip
//! functions ([`RollGap::bite`], R' following Hitchcock) with relative steps
//! 1e-5 (thickness) and 1e-4 kgf/mm² (tension); truncation error O(δ²).
//! The models are assembled from the linearised relations:
//! Δh = [K(ΔS + e) + P_H ΔH + P_b Δτ_b + P_f Δτ_f]/(K − P_h) (rigid housing) or
//! Δh = ΔS + ΔP/K + e with ΔṖ = (ΔP_A − ΔP)/T_p (housing lag, seed 001 eq. 3);
//! ΔV_out = V_R Δf + (1 + f)ΔV_R, ΔV_in = (V_out/H)Δh − (hV_out/H²)ΔH + (h/H)ΔV_out;
//! Δτ̇_k = (E/L)(ΔV_in,k − ΔV_out,k−1). The coefficient formulas of the
//! seeds' appendices are these relations expanded (their OCR is damaged, so
//! they are not transcribed).
//!
//! Units: thickness and gap mm, speed mm/s, force kN, tension kgf/mm², time s.
//! The seed 001 model uses the total tension T_b = bHτ_b; here the unit
//! tension τ is used in both models so that they share units.
//!
//! # Errors
//! [`MillError::Length`] for stand/tension indices that do not fit;
//! bite errors from the force model.
//!
//! # References
//! Seed 000 §2, eqs. (1)–(10) and appendix; seed 001 §2, eqs. (1)–(11) and
//! appendix; seed 003 §2.

use crate::error::{MillError, Result};
use crate::params::MillParams;
use crate::rolling::{BiteConditions, NewtonSettings, RollGap};
use crate::setup::OperatingPoint;
use nalgebra::{DMatrix, DVector};
use statespace::{SignalNames, StateSpace};

/// Partial derivatives of roll force and forward slip of one stand at the set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfluenceCoefficients {
    /// ∂P/∂H, kN/mm.
    pub force_entry: f64,
    /// ∂P/∂h, kN/mm (= −Q, the plastic modulus with sign).
    pub force_exit: f64,
    /// ∂P/∂τ_b, kN per kgf/mm².
    pub force_back: f64,
    /// ∂P/∂τ_f, kN per kgf/mm².
    pub force_front: f64,
    /// ∂f/∂H, 1/mm.
    pub slip_entry: f64,
    /// ∂f/∂h, 1/mm.
    pub slip_exit: f64,
    /// ∂f/∂τ_b, per kgf/mm².
    pub slip_back: f64,
    /// ∂f/∂τ_f, per kgf/mm².
    pub slip_front: f64,
}

/// Linearisation of a mill at its set-up.
#[derive(Debug, Clone)]
pub struct LinearMill {
    n: usize,
    setup: OperatingPoint,
    coeff: Vec<InfluenceCoefficients>,
    modulus: Vec<f64>,
    ts: Vec<f64>,
    tv: Vec<f64>,
    tp: Vec<f64>,
    e_over_l: f64,
}

/// A 3rd-order stand model with the data of its transformation T_i.
#[derive(Debug, Clone)]
pub struct ThirdOrder {
    /// The model in x = [ΔS, ΔV_R, Δτ], inputs [ΔS_p, ΔV_p, ΔH, e], outputs [Δh, Δτ].
    pub model: StateSpace,
    /// T_i of seed 000 (x_p = T x).
    pub t: DMatrix<f64>,
}

impl ThirdOrder {
    /// The model in x_p = [Δh*, Δτ, ΔV_R] = T x (seed 000 eq. 10), where
    /// Δh* = Δh − F w is the part of Δh carried by the state.
    pub fn transformed(&self) -> Result<StateSpace> {
        let tinv = self
            .t
            .clone()
            .try_inverse()
            .ok_or(MillError::InvalidParameter {
                what: "T_i".into(),
                detail: "singular (K/(K − ∂P/∂h) = 0)".into(),
            })?;
        let m = &self.model;
        let a = &self.t * m.a() * &tinv;
        let b = &self.t * m.b();
        let c = m.c() * &tinv;
        let names = m.names();
        let s = StateSpace::new(a, b, c, m.d().clone())?.with_names(SignalNames {
            inputs: names.inputs.clone(),
            outputs: names.outputs.clone(),
            states: vec![
                "dh* [mm] (state part of exit thickness)".into(),
                names.states[2].clone(),
                names.states[1].clone(),
            ],
        })?;
        Ok(s)
    }
}

/// The interaction blocks of seed 000 eq. (9) for one stand, in the
/// 3rd-order coordinates x_j = [ΔS_j, ΔV_R,j−1, Δτ_j] of each stand j.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// A_{i,i−1} (3×3): effect of x_{i−1} on ẋ_i.
    pub a_prev: DMatrix<f64>,
    /// A_{i,i+1} (3×3): effect of x_{i+1} on ẋ_i (column 2 = ΔV_R,i, the
    /// stand's own speed; for the last stand the other columns are zero).
    pub a_next: DMatrix<f64>,
    /// E_{i,i−1} (3×2): effect of w_{i−1} = [ΔH_{i−1}, e_{i−1}] on ẋ_i.
    pub e_prev: DMatrix<f64>,
    /// C_{i,i+1} (2×3): effect of x_{i+1} on y_i.
    pub c_next: DMatrix<f64>,
}

/// Index map of the coupled model.
struct Layout {
    n: usize,
    housing: Vec<bool>,
    hidx: Vec<usize>, // state index of P_j when housing[j]
    nx: usize,
}

impl Layout {
    fn new(n: usize, housing: &[bool]) -> Self {
        let mut hidx = vec![usize::MAX; n];
        let mut nx = 3 * n - 1;
        for j in 0..n {
            if housing[j] {
                hidx[j] = nx;
                nx += 1;
            }
        }
        Self {
            n,
            housing: housing.to_vec(),
            hidx,
            nx,
        }
    }
    fn s(&self, j: usize) -> usize {
        j
    }
    fn v(&self, j: usize) -> usize {
        self.n + j
    }
    /// tension k (1..n-1)
    fn tau(&self, k: usize) -> usize {
        2 * self.n + k - 1
    }
    fn nz(&self) -> usize {
        self.nx + 4 * self.n
    }
    fn u_s(&self, j: usize) -> usize {
        self.nx + j
    }
    fn u_v(&self, j: usize) -> usize {
        self.nx + self.n + j
    }
    fn w_h(&self, j: usize) -> usize {
        self.nx + 2 * self.n + j
    }
    fn w_e(&self, j: usize) -> usize {
        self.nx + 3 * self.n + j
    }
}

impl LinearMill {
    /// Linearises the mill `p` at its set-up.
    pub fn new(p: &MillParams) -> Result<Self> {
        let setup = OperatingPoint::new(p)?;
        Self::at(p, setup)
    }

    /// Linearises at a given operating point of `p`.
    pub fn at(p: &MillParams, setup: OperatingPoint) -> Result<Self> {
        let n = p.n_stands();
        let settings = NewtonSettings::default().with_tol(1e-13);
        let mut coeff = Vec::with_capacity(n);
        for (i, s) in setup.stands.iter().enumerate() {
            let rg = RollGap::new(p, i)?;
            let base = BiteConditions::new(s.entry, s.exit, s.back_tension, s.front_tension);
            let r0 = s.bite.deformed_radius;
            let eval = |c: BiteConditions| -> Result<(f64, f64)> {
                let b = rg.bite(&c, Some(r0), &settings)?;
                Ok((b.force, b.forward_slip))
            };
            let dx = 1e-5 * s.exit;
            let dt = 1e-4;
            let cd = |plus: BiteConditions, minus: BiteConditions, d: f64| -> Result<(f64, f64)> {
                let (pp, fp) = eval(plus)?;
                let (pm, fm) = eval(minus)?;
                Ok(((pp - pm) / (2.0 * d), (fp - fm) / (2.0 * d)))
            };
            let (ph, fh) = cd(
                BiteConditions {
                    entry: base.entry + dx,
                    ..base
                },
                BiteConditions {
                    entry: base.entry - dx,
                    ..base
                },
                dx,
            )?;
            let (pe, fe) = cd(
                BiteConditions {
                    exit: base.exit + dx,
                    ..base
                },
                BiteConditions {
                    exit: base.exit - dx,
                    ..base
                },
                dx,
            )?;
            let (pb, fb) = cd(
                BiteConditions {
                    back_tension: base.back_tension + dt,
                    ..base
                },
                BiteConditions {
                    back_tension: base.back_tension - dt,
                    ..base
                },
                dt,
            )?;
            let (pf, ff) = cd(
                BiteConditions {
                    front_tension: base.front_tension + dt,
                    ..base
                },
                BiteConditions {
                    front_tension: base.front_tension - dt,
                    ..base
                },
                dt,
            )?;
            coeff.push(InfluenceCoefficients {
                force_entry: ph,
                force_exit: pe,
                force_back: pb,
                force_front: pf,
                slip_entry: fh,
                slip_exit: fe,
                slip_back: fb,
                slip_front: ff,
            });
        }
        Ok(Self {
            n,
            coeff,
            modulus: p.stands.iter().map(|s| s.mill_modulus).collect(),
            ts: p.stands.iter().map(|s| s.gap_time_constant).collect(),
            tv: p.stands.iter().map(|s| s.speed_time_constant).collect(),
            tp: p.stands.iter().map(|s| s.load_cell_time_constant).collect(),
            e_over_l: p.strip_modulus / p.stand_distance,
            setup,
        })
    }

    /// The operating point.
    pub fn setup(&self) -> &OperatingPoint {
        &self.setup
    }

    /// Influence coefficients of every stand.
    pub fn coefficients(&self) -> &[InfluenceCoefficients] {
        &self.coeff
    }

    /// Rows (over z = [x; u; w]) of Δh_j, ΔP_A,j, ΔV_in,j, ΔV_out,j.
    fn rows(
        &self,
        l: &Layout,
    ) -> (
        Vec<DVector<f64>>,
        Vec<DVector<f64>>,
        Vec<DVector<f64>>,
        Vec<DVector<f64>>,
    ) {
        let n = self.n;
        let nz = l.nz();
        let mut dh = Vec::with_capacity(n);
        let mut dpa = Vec::with_capacity(n);
        let mut vin = Vec::with_capacity(n);
        let mut vout = Vec::with_capacity(n);
        for j in 0..n {
            let c = &self.coeff[j];
            let k = self.modulus[j];
            let s = &self.setup.stands[j];
            // tensions as rows
            let mut tb = DVector::zeros(nz);
            if j > 0 {
                tb[l.tau(j)] = 1.0;
            }
            let mut tf = DVector::zeros(nz);
            if j + 1 < n {
                tf[l.tau(j + 1)] = 1.0;
            }
            let mut hh = DVector::zeros(nz);
            hh[l.w_h(j)] = 1.0;
            let mut h = DVector::zeros(nz);
            if l.housing[j] {
                h[l.s(j)] = 1.0;
                h[l.hidx[j]] = 1.0 / k;
                h[l.w_e(j)] = 1.0;
            } else {
                let den = k - c.force_exit;
                h[l.s(j)] = k / den;
                h[l.w_e(j)] = k / den;
                h += (&hh * c.force_entry + &tb * c.force_back + &tf * c.force_front) / den;
            }
            let pa =
                &hh * c.force_entry + &h * c.force_exit + &tb * c.force_back + &tf * c.force_front;
            let df = &hh * c.slip_entry + &h * c.slip_exit + &tb * c.slip_back + &tf * c.slip_front;
            let mut dvr = DVector::zeros(nz);
            dvr[l.v(j)] = 1.0;
            let vo = &df * s.roll_speed + &dvr * (1.0 + s.bite.forward_slip);
            let vi = &h * (s.exit_speed / s.entry)
                - &hh * (s.exit * s.exit_speed / (s.entry * s.entry))
                + &vo * (s.exit / s.entry);
            dh.push(h);
            dpa.push(pa);
            vin.push(vi);
            vout.push(vo);
        }
        (dh, dpa, vin, vout)
    }

    /// Full derivative matrix (nx × nz) and output matrix (ny × nz) of the
    /// coupled model.
    fn assemble(&self, housing: &[bool]) -> Result<(Layout, DMatrix<f64>, DMatrix<f64>)> {
        let n = self.n;
        if housing.len() != n {
            return Err(MillError::Length {
                what: "housing flags",
                expected: n,
                got: housing.len(),
            });
        }
        let l = Layout::new(n, housing);
        let (dh, dpa, vin, vout) = self.rows(&l);
        let nz = l.nz();
        let mut f = DMatrix::zeros(l.nx, nz);
        for j in 0..n {
            f[(l.s(j), l.s(j))] = -1.0 / self.ts[j];
            f[(l.s(j), l.u_s(j))] = 1.0 / self.ts[j];
            f[(l.v(j), l.v(j))] = -1.0 / self.tv[j];
            f[(l.v(j), l.u_v(j))] = 1.0 / self.tv[j];
            if housing[j] {
                let row = (&dpa[j] - {
                    let mut e = DVector::zeros(nz);
                    e[l.hidx[j]] = 1.0;
                    e
                }) / self.tp[j];
                f.set_row(l.hidx[j], &row.transpose());
            }
        }
        for k in 1..n {
            let row = (&vin[k] - &vout[k - 1]) * self.e_over_l;
            f.set_row(l.tau(k), &row.transpose());
        }
        let mut g = DMatrix::zeros(2 * n - 1, nz);
        for j in 0..n {
            g.set_row(j, &dh[j].transpose());
        }
        for k in 1..n {
            g[(n + k - 1, l.tau(k))] = 1.0;
        }
        Ok((l, f, g))
    }

    /// The coupled N-stand model (seed 000 eq. 9 in physical coordinates).
    /// `housing[j]` adds the housing lag state ΔP_j (seed 001 eq. 3) for stand j.
    /// Inputs [ΔS_p (N), ΔV_p (N), ΔH (N), e (N)], outputs [Δh (N), Δτ (N−1)].
    pub fn coupled(&self, housing: &[bool]) -> Result<StateSpace> {
        let n = self.n;
        let (l, f, g) = self.assemble(housing)?;
        let nx = l.nx;
        let a = f.columns(0, nx).into_owned();
        let b = f.columns(nx, 4 * n).into_owned();
        let c = g.columns(0, nx).into_owned();
        let d = g.columns(nx, 4 * n).into_owned();
        let mut states: Vec<String> = (1..=n).map(|j| format!("dS{j} [mm]")).collect();
        states.extend((1..=n).map(|j| format!("dVR{j} [mm/s]")));
        states.extend((2..=n).map(|j| format!("dtau_b{j} [kgf/mm2]")));
        for j in 0..n {
            if housing[j] {
                states.push(format!("dP{} [kN]", j + 1));
            }
        }
        let mut inputs: Vec<String> = (1..=n).map(|j| format!("dSp{j} [mm]")).collect();
        inputs.extend((1..=n).map(|j| format!("dVp{j} [mm/s]")));
        inputs.extend((1..=n).map(|j| format!("dH{j} [mm]")));
        inputs.extend((1..=n).map(|j| format!("e{j} [mm]")));
        let mut outputs: Vec<String> = (1..=n).map(|j| format!("dh{j} [mm]")).collect();
        outputs.extend((2..=n).map(|j| format!("dtau_b{j} [kgf/mm2]")));
        Ok(StateSpace::new(a, b, c, d)?.with_names(SignalNames {
            inputs,
            outputs,
            states,
        })?)
    }

    fn check_pair(&self, stand: usize, tension: usize) -> Result<usize> {
        let n = self.n;
        if tension == 0 || tension >= n {
            return Err(MillError::Length {
                what: "tension index (1..N-1; N ≥ 2 needed)",
                expected: n.saturating_sub(1),
                got: tension,
            });
        }
        if stand != tension && stand + 1 != tension {
            return Err(MillError::Length {
                what: "stand next to the tension (k or k-1)",
                expected: tension,
                got: stand,
            });
        }
        Ok(tension - 1) // the stand whose speed drives the tension
    }

    fn stand_model(&self, stand: usize, tension: usize, housing: bool) -> Result<StateSpace> {
        let n = self.n;
        let sp = self.check_pair(stand, tension)?;
        let mut hflags = vec![false; n];
        hflags[stand] = housing;
        let (l, f, g) = self.assemble(&hflags)?;
        let mut xs = vec![l.s(stand)];
        if housing {
            xs.push(l.hidx[stand]);
        }
        xs.push(l.v(sp));
        xs.push(l.tau(tension));
        let us = [l.u_s(stand), l.u_v(sp), l.w_h(stand), l.w_e(stand)];
        let ys = [stand, n + tension - 1];
        let a = DMatrix::from_fn(xs.len(), xs.len(), |r, c| f[(xs[r], xs[c])]);
        let b = DMatrix::from_fn(xs.len(), 4, |r, c| f[(xs[r], us[c])]);
        let c = DMatrix::from_fn(2, xs.len(), |r, c| g[(ys[r], xs[c])]);
        let d = DMatrix::from_fn(2, 4, |r, c| g[(ys[r], us[c])]);
        let (i1, s1, k1) = (stand + 1, sp + 1, tension + 1);
        let mut states = vec![format!("dS{i1} [mm]")];
        if housing {
            states.push(format!("dP{i1} [kN]"));
        }
        states.push(format!("dVR{s1} [mm/s]"));
        states.push(format!("dtau_b{k1} [kgf/mm2]"));
        let names = SignalNames {
            inputs: vec![
                format!("dSp{i1} [mm]"),
                format!("dVp{s1} [mm/s]"),
                format!("dH{i1} [mm]"),
                format!("e{i1} [mm]"),
            ],
            outputs: vec![format!("dh{i1} [mm]"), format!("dtau_b{k1} [kgf/mm2]")],
            states,
        };
        Ok(StateSpace::new(a, b, c, d)?.with_names(names)?)
    }

    /// The 4th-order stand model of seed 001 (appendix): x = [ΔS, ΔP, ΔV_R, Δτ],
    /// inputs [ΔS_p, ΔV_p, ΔH, e] (u then w), outputs [Δh, Δτ]; `stand` and
    /// `tension` as in the module docs.
    pub fn fourth_order(&self, stand: usize, tension: usize) -> Result<StateSpace> {
        self.stand_model(stand, tension, true)
    }

    /// The 3rd-order stand model of seed 000 (appendix): x = [ΔS, ΔV_R, Δτ],
    /// inputs [ΔS_p, ΔV_p, ΔH, e], outputs [Δh, Δτ], with T_i.
    pub fn third_order(&self, stand: usize, tension: usize) -> Result<ThirdOrder> {
        let model = self.stand_model(stand, tension, false)?;
        let c = model.c();
        let t = DMatrix::from_row_slice(
            3,
            3,
            &[
                c[(0, 0)],
                c[(0, 1)],
                c[(0, 2)],
                0.0,
                0.0,
                1.0,
                0.0,
                1.0,
                0.0,
            ],
        );
        Ok(ThirdOrder { model, t })
    }

    /// The interaction blocks of seed 000 eq. (9) for stand `i` (0-based,
    /// 1 ≤ i ≤ N−1: a stand with a back tension).
    pub fn interaction(&self, i: usize) -> Result<Interaction> {
        let n = self.n;
        if i == 0 || i >= n {
            return Err(MillError::Length {
                what: "stand with a back tension (1..N-1)",
                expected: n.saturating_sub(1),
                got: i,
            });
        }
        let (l, f, g) = self.assemble(&vec![false; n])?;
        // 3rd-order coordinates of stand j: [S_j, V_{j-1}, τ_j] (absent → None)
        let coords = |j: usize| -> [Option<usize>; 3] {
            [
                Some(l.s(j)),
                if j >= 1 { Some(l.v(j - 1)) } else { None },
                if j >= 1 && j < n {
                    Some(l.tau(j))
                } else {
                    None
                },
            ]
        };
        let own = coords(i);
        let prev = coords(i - 1);
        let next: [Option<usize>; 3] = if i + 1 < n {
            coords(i + 1)
        } else {
            [None, Some(l.v(i)), None]
        };
        let block = |m: &DMatrix<f64>, rows: &[Option<usize>], cols: &[Option<usize>]| {
            DMatrix::from_fn(rows.len(), cols.len(), |r, c| match (rows[r], cols[c]) {
                (Some(a), Some(b)) => m[(a, b)],
                _ => 0.0,
            })
        };
        let a_prev = block(&f, &own, &prev);
        let a_next = block(&f, &own, &next);
        let e_prev = block(&f, &own, &[Some(l.w_h(i - 1)), Some(l.w_e(i - 1))]);
        let yrows = [Some(i), Some(n + i - 1)];
        let c_next = block(&g, &yrows, &next);
        Ok(Interaction {
            a_prev,
            a_next,
            e_prev,
            c_next,
        })
    }
}
