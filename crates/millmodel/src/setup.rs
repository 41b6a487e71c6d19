//! Set-up (operating point) of the mill from the rolling schedule.
//!
//! # What it solves
//! Given the schedule (thicknesses, unit tensions, exit speed of the last
//! stand), the unloaded roll gaps S_i and roll speeds V_R,i for which the
//! schedule is a steady state of the simulator: h_i = P_i/K_i + S_i, equal
//! mass flow h_i·V_out,i through every stand, hence dτ/dt = 0.
//!
//! # Method
//! Per stand, the bite at the scheduled h (force and Hitchcock radius by
//! Newton, [`RollGap::bite`]); S_i = h_i − P_i/K_i; V_out,i = m/h_i with the
//! mass flow m = h_N·V_out,N; V_R,i = V_out,i/(1 + f_i) (seed 001 eq. 7).
//! The result re-solves each stand's gaugemeter equation from the computed
//! gap (as the simulator does) and reports the mass-flow residual.
//!
//! # Errors
//! Schedule errors from [`MillParams::validate`] ([`MillError::ExitNotThinner`],
//! [`MillError::NegativeTension`], ...), and per stand
//! [`MillError::ForceLimit`] (the stand cannot make the reduction at its
//! force limit) or [`MillError::TensionExceedsYield`].
//!
//! # References
//! Seed 001 §2 (set-up from the rolling plan); seed 003 Table 1.

use crate::error::{MillError, Result};
use crate::params::MillParams;
use crate::rolling::{Bite, BiteConditions, NewtonSettings, RollGap};

/// The operating point of one stand.
#[derive(Debug, Clone, PartialEq)]
pub struct StandSetup {
    /// Entry thickness H, mm.
    pub entry: f64,
    /// Exit thickness h, mm.
    pub exit: f64,
    /// Back unit tension τ_b, kgf/mm².
    pub back_tension: f64,
    /// Front unit tension τ_f, kgf/mm².
    pub front_tension: f64,
    /// The solved bite (force in kN, deformed radius in mm, slip, resistances in MPa).
    pub bite: Bite,
    /// Unloaded roll gap S, mm.
    pub gap: f64,
    /// Roll (peripheral) speed V_R, mm/s.
    pub roll_speed: f64,
    /// Strip entry speed V_in, mm/s.
    pub entry_speed: f64,
    /// Strip exit speed V_out, mm/s.
    pub exit_speed: f64,
    /// Plastic modulus Q = −dP/dh, kN/mm.
    pub plastic_modulus: f64,
    /// Gauge gain ∂h/∂S = K/(K + Q), dimensionless.
    pub gauge_gain: f64,
    /// Transport delay to the next stand (or to the end of the last
    /// stand distance for the last stand), L/V_out, s.
    pub transport_delay: f64,
    /// Transport delay from the roll bite to the exit gauge, s.
    pub gauge_delay: f64,
}

/// The operating point of the whole mill.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// One entry per stand.
    pub stands: Vec<StandSetup>,
    /// Unit tensions, kgf/mm² (N + 1 values as in the schedule).
    pub tensions: Vec<f64>,
    /// Volume flow per width h·V_out, mm²/s.
    pub mass_flow: f64,
    /// Largest relative deviation of h_i·V_out,i (with h_i re-solved from the
    /// computed gap by the simulator's Newton iteration) from the mass flow.
    pub mass_flow_residual: f64,
}

impl OperatingPoint {
    /// Computes the set-up of `p` (validating it first).
    ///
    /// ```
    /// let p = millmodel::MillParams::default();
    /// let op = millmodel::OperatingPoint::new(&p).unwrap();
    /// assert!((op.stands[0].exit_speed - 2500.0).abs() < 1.0);
    /// assert!(op.mass_flow_residual < 1e-9);
    /// ```
    pub fn new(p: &MillParams) -> Result<Self> {
        Self::with_settings(p, &NewtonSettings::default())
    }

    /// [`OperatingPoint::new`] with explicit Newton settings.
    pub fn with_settings(p: &MillParams, settings: &NewtonSettings) -> Result<Self> {
        p.validate()?;
        let n = p.n_stands();
        let sc = &p.schedule;
        let mass_flow = sc.exit_thickness[n - 1] * sc.exit_speed;
        let mut stands = Vec::with_capacity(n);
        let mut residual: f64 = 0.0;
        for i in 0..n {
            let rg = RollGap::new(p, i)?;
            let (entry, exit) = (sc.entry(i), sc.exit_thickness[i]);
            let c = BiteConditions::new(entry, exit, sc.tensions[i], sc.tensions[i + 1]);
            let bite = rg.bite(&c, None, settings)?;
            if bite.force > rg.max_force() {
                return Err(MillError::ForceLimit {
                    stand: i,
                    entry,
                    exit,
                    force_kn: bite.force,
                    limit_kn: rg.max_force(),
                });
            }
            let k = rg.mill_modulus();
            let gap = exit - bite.force / k;
            let exit_speed = mass_flow / exit;
            let roll_speed = exit_speed / (1.0 + bite.forward_slip);
            let q = -bite.force_slope;
            // re-solve as the simulator will, from a perturbed guess
            let guess = BiteConditions {
                exit: exit * (1.0 - 1e-3),
                ..c
            };
            let check = rg.solve_exit(&guess, gap, bite.deformed_radius * 1.001, settings)?;
            let v_out = (1.0 + check.forward_slip) * roll_speed;
            residual = residual.max((check.exit * v_out - mass_flow).abs() / mass_flow);
            stands.push(StandSetup {
                entry,
                exit,
                back_tension: sc.tensions[i],
                front_tension: sc.tensions[i + 1],
                bite,
                gap,
                roll_speed,
                entry_speed: mass_flow / entry,
                exit_speed,
                plastic_modulus: q,
                gauge_gain: k / (k + q),
                transport_delay: p.stand_distance / exit_speed,
                gauge_delay: p.stands[i].gauge_distance / exit_speed,
            });
        }
        Ok(Self {
            stands,
            tensions: sc.tensions.clone(),
            mass_flow,
            mass_flow_residual: residual,
        })
    }
}
