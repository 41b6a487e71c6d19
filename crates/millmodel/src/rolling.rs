//! Roll-gap physics of one stand: Hill's roll force with Hitchcock's deformed
//! radius, the tension factor, work hardening, Bland–Ford forward slip, and
//! the gaugemeter equation solved for the exit thickness.
//!
//! # What it solves
//! For entry thickness H, unit tensions τ_b, τ_f and the loaded gap
//! S + e (unloaded gap plus eccentricity), the exit thickness h with
//! h = P(H, h, τ_b, τ_f)/K + S + e (seed 003 eq. 3, seed 001 eq. 8), the roll
//! force P (seed 003 eq. 1), the deformed radius R' and the forward slip f
//! (seed 003 eq. 5).
//!
//! # Method
//! * Force: P = k̄·Q_p·x·b·√(R'Δh) with Hill's
//!   Q_p = 1.08 + 1.79·r·√(1 − r)·μ·√(R'/h) − 1.02·r, the tension factor
//!   x = 1 − (w_b τ_b + (1 − w_b) τ_f)/k̄ (w_b = 0.7), and k̄ = 1.155·σ̄ the
//!   plane-strain resistance, σ̄ the mean of σ = A(ε₀ + ε)ⁿ over the strain
//!   interval of the bite (closed form). Strain is accumulated from the hot
//!   band H₀: stand 1 receives the hot band itself (entry strain fixed, the
//!   bite adds (2/√3)·ln(H/h)); downstream stands receive strip strained to
//!   their actual entry thickness, ε_in = (2/√3)·ln(H₀/H).
//! * Hitchcock: R' = R·(1 + C·P/(b·Δh)).
//! * Exit thickness: Newton–Raphson on the pair (h, R') with analytic
//!   partial derivatives (the flow of seed 003 Fig. 2 solves h by Newton;
//!   solving R' in the same iteration keeps it quadratic). Warm-started from
//!   the previous solution it needs one or two iterations.
//! * Forward slip: φ_n = √(h/R')·tan θ,
//!   θ = ½·asin√r + (1/(4μ))·√(h/R')·ln[(1 − τ_b/k_b)(1 − r)/(1 − τ_f/k_f)],
//!   f = (R'/h)·φ_n² = tan²θ, with k_b, k_f = 1.155·σ at entry and exit strain.
//!
//! # Numerical aspects
//! All evaluations are a handful of `ln`, `powf`, `sqrt`; no allocation.
//! The Newton iteration stops when the error estimated from quadratic
//! convergence after the last correction (dxh²/(2Δh)) is below
//! [`NewtonSettings::tol`] (1e-11 mm by default, so that steady-state mass
//! flow holds to ~1e-11 relative); warm-started, that is one evaluation.
//!
//! # Errors
//! [`MillError::CannotReduce`] when h reaches H, [`MillError::TensionExceedsYield`]
//! when a tension reaches the yield stress (the slip logarithm or the tension
//! factor would be void), [`MillError::NoConvergence`] when Newton fails.
//!
//! # References
//! Seed 003 §2.1 eqs. (1)–(5); seed 001 §2 eqs. (1), (2), (8); SPEC §6
//! physics notes; D. R. Bland, H. Ford, Proc. IMechE 159 (1948) 144–153;
//! R. Hill, Proc. IMechE 1950; W. L. Roberts, *Cold Rolling of Steel* (1978).

use crate::error::{MillError, Result};
use crate::params::{MillParams, KGF_MM2_TO_MPA};

/// 2/√3: von Mises equivalent strain factor for plane strain.
const STRAIN_FACTOR: f64 = 1.154_700_538_379_251_5;
/// Plane-strain factor k = 1.155·σ.
const PLANE_STRAIN: f64 = 1.155;

/// Settings of the Newton–Raphson iteration for exit thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct NewtonSettings {
    /// Stop when the estimated error of h is below this, mm.
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            tol: 1e-11,
            max_iter: 30,
        }
    }
}

impl NewtonSettings {
    /// Sets the tolerance (mm).
    pub fn with_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }
    /// Sets the iteration limit.
    pub fn with_max_iter(mut self, max_iter: usize) -> Self {
        self.max_iter = max_iter;
        self
    }
}

/// Conditions at the roll bite of one stand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiteConditions {
    /// Entry thickness H, mm.
    pub entry: f64,
    /// Exit thickness h, mm (an initial guess for [`RollGap::solve_exit`]).
    pub exit: f64,
    /// Back unit tension τ_b, kgf/mm².
    pub back_tension: f64,
    /// Front unit tension τ_f, kgf/mm².
    pub front_tension: f64,
    /// Multiplier of the friction coefficient μ (1 = nominal), dimensionless.
    pub friction_scale: f64,
    /// Multiplier of the deformation resistance (1 = nominal), dimensionless.
    pub resistance_scale: f64,
}

impl BiteConditions {
    /// Nominal friction and resistance.
    pub fn new(entry: f64, exit: f64, back_tension: f64, front_tension: f64) -> Self {
        Self {
            entry,
            exit,
            back_tension,
            front_tension,
            friction_scale: 1.0,
            resistance_scale: 1.0,
        }
    }
}

/// The solved roll bite.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bite {
    /// Exit thickness h, mm.
    pub exit: f64,
    /// Roll force P, kN.
    pub force: f64,
    /// Deformed work-roll radius R', mm.
    pub deformed_radius: f64,
    /// Forward slip f, dimensionless.
    pub forward_slip: f64,
    /// Mean plane-strain deformation resistance k̄, MPa.
    pub mean_resistance: f64,
    /// Plane-strain yield stress at entry k_b, MPa.
    pub entry_yield: f64,
    /// Plane-strain yield stress at exit k_f, MPa.
    pub exit_yield: f64,
    /// Hill's force function Q_p, dimensionless.
    pub force_function: f64,
    /// Tension factor x, dimensionless.
    pub tension_factor: f64,
    /// Total derivative dP/dh at fixed H and tensions (R' following), kN/mm;
    /// the plastic modulus is Q = −dP/dh.
    pub force_slope: f64,
    /// Newton iterations used (0 when h was given).
    pub iterations: usize,
}

/// Force and partial derivatives at fixed (h, R').
#[derive(Debug, Clone, Copy)]
struct Eval {
    p: f64,  // N
    ph: f64, // ∂P/∂h at fixed R', N/mm
    pr: f64, // ∂P/∂R' at fixed h, N/mm
    kbar: f64,
    kb: f64,
    kf: f64,
    qp: f64,
    x: f64,
}

/// Terms that depend on the entry thickness only (computed once per solve).
#[derive(Debug, Clone, Copy)]
struct EntryTerms {
    e1: f64,
    p1: f64,
    kb: f64,
    a: f64,
}

/// Roll-gap model of one stand (constants precomputed from [`MillParams`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RollGap {
    stand: usize,
    radius: f64,
    width: f64,
    hitchcock: f64,
    modulus_n: f64, // N/mm
    friction: f64,
    a: f64,
    eps0: f64,
    n: f64,
    /// strain of the strip at the stand entry from the schedule, ε₀ + ε_in
    e_in: f64,
    /// (ε₀ + ε_in)^n
    p_in: f64,
    hot_band: f64,
    wb: f64,
    max_force: f64, // kN
}

impl RollGap {
    /// The roll gap of stand `stand` (0-based) of `p`.
    pub fn new(p: &MillParams, stand: usize) -> Result<Self> {
        let s = p.stands.get(stand).ok_or(MillError::Length {
            what: "stand index",
            expected: p.n_stands(),
            got: stand,
        })?;
        let mut rg = Self {
            stand,
            radius: s.roll_radius,
            width: p.width,
            hitchcock: p.hitchcock,
            modulus_n: s.mill_modulus * 1e3,
            friction: s.friction,
            a: p.material.strength_coefficient,
            eps0: p.material.prestrain,
            n: p.material.hardening_exponent,
            e_in: {
                let e = p.material.prestrain
                    + STRAIN_FACTOR * (p.schedule.hot_band() / p.schedule.entry(stand)).ln();
                e.max(p.material.prestrain)
            },
            p_in: 0.0,
            hot_band: p.schedule.hot_band(),
            wb: p.back_tension_weight,
            max_force: s.max_force,
        };
        rg.p_in = rg.e_in.powf(rg.n);
        Ok(rg)
    }

    /// Mill modulus K, kN/mm.
    pub fn mill_modulus(&self) -> f64 {
        self.modulus_n * 1e-3
    }

    /// Force limit, kN.
    pub fn max_force(&self) -> f64 {
        self.max_force
    }

    #[inline]
    fn entry_terms(&self, c: &BiteConditions) -> EntryTerms {
        let a = self.a * c.resistance_scale;
        // Stand 1 receives the hot band itself: its entry strain is fixed
        // whatever the entry thickness. Downstream stands receive strip
        // strained from the hot band H₀ to their actual entry thickness H.
        let (e1, p1) = if self.stand == 0 {
            (self.e_in, self.p_in)
        } else {
            let e1 = (self.eps0 + STRAIN_FACTOR * (self.hot_band / c.entry).ln()).max(1e-9);
            (e1, e1.powf(self.n))
        };
        EntryTerms {
            e1,
            p1,
            kb: PLANE_STRAIN * a * p1,
            a,
        }
    }

    /// Evaluates force and partials at (h, R').
    #[inline]
    fn eval(&self, c: &BiteConditions, h: f64, rd: f64, et: &EntryTerms) -> Result<Eval> {
        let hh = c.entry;
        let dh = hh - h;
        if !(dh > 0.0) || !(h > 0.0) {
            return Err(MillError::CannotReduce {
                stand: self.stand,
                entry: hh,
                exit: h,
                gap: f64::NAN,
            });
        }
        let mu = self.friction * c.friction_scale;
        let n1 = self.n + 1.0;
        // strains and yield stresses
        let (a, e1, p1, kb) = (et.a, et.e1, et.p1, et.kb);
        let e2 = e1 + STRAIN_FACTOR * (hh / h).ln();
        let p2 = e2.powf(self.n); // (ε0+ε2)^n
        let kf = PLANE_STRAIN * a * p2;
        let de = e2 - e1;
        let (kbar, dkbar_de2) = if de > 1e-9 {
            let kbar = PLANE_STRAIN * a * (e2 * p2 - e1 * p1) / (n1 * de);
            (kbar, (kf - kbar) / de)
        } else {
            // no reduction in strain: mean = point value, derivative = σ'/2
            (0.5 * (kb + kf), 0.5 * PLANE_STRAIN * a * self.n * p2 / e2)
        };
        let dkbar_dh = dkbar_de2 * (-STRAIN_FACTOR / h);
        let tt = (self.wb * c.back_tension + (1.0 - self.wb) * c.front_tension) * KGF_MM2_TO_MPA;
        let m = kbar - tt; // = k̄·x
        if !(m > 0.0) {
            return Err(MillError::TensionExceedsYield {
                stand: self.stand,
                tension_mpa: tt,
                yield_mpa: kbar,
            });
        }
        let r = dh / hh;
        let s = (1.0 - r).sqrt();
        let q = (rd / h).sqrt();
        let g = 1.79 * mu;
        let qp = 1.08 + g * r * s * q - 1.02 * r;
        let dqp_dr = g * q * (s - r / (2.0 * s)) - 1.02;
        let dqp_dh = dqp_dr * (-1.0 / hh) + g * r * s * (-q / (2.0 * h));
        let dqp_drd = g * r * s * q / (2.0 * rd);
        let w = (rd * dh).sqrt();
        let dw_dh = -rd / (2.0 * w);
        let dw_drd = dh / (2.0 * w);
        let b = self.width;
        let p = b * m * qp * w;
        let ph = b * (dkbar_dh * qp * w + m * dqp_dh * w + m * qp * dw_dh);
        let pr = b * m * (dqp_drd * w + qp * dw_drd);
        Ok(Eval {
            p,
            ph,
            pr,
            kbar,
            kb,
            kf,
            qp,
            x: m / kbar,
        })
    }

    /// Total dP/dh with R' following Hitchcock, N/mm.
    #[inline]
    fn total_slope(&self, ev: &Eval, dh: f64) -> f64 {
        let rc = self.radius * self.hitchcock / self.width;
        let r_p = rc / dh; // ∂R'/∂P
        let r_h = rc * ev.p / (dh * dh); // ∂R'/∂h
        (ev.ph + ev.pr * r_h) / (1.0 - ev.pr * r_p)
    }

    /// Forward slip from the bite state (seed 003 eq. 5).
    #[inline]
    fn slip(&self, c: &BiteConditions, h: f64, rd: f64, kb: f64, kf: f64) -> Result<f64> {
        let mu = self.friction * c.friction_scale;
        let r = (c.entry - h) / c.entry;
        let ub = 1.0 - c.back_tension * KGF_MM2_TO_MPA / kb;
        let uf = 1.0 - c.front_tension * KGF_MM2_TO_MPA / kf;
        if !(ub > 0.0) {
            return Err(MillError::TensionExceedsYield {
                stand: self.stand,
                tension_mpa: c.back_tension * KGF_MM2_TO_MPA,
                yield_mpa: kb,
            });
        }
        if !(uf > 0.0) {
            return Err(MillError::TensionExceedsYield {
                stand: self.stand,
                tension_mpa: c.front_tension * KGF_MM2_TO_MPA,
                yield_mpa: kf,
            });
        }
        let sq = (h / rd).sqrt();
        let theta = 0.5 * r.sqrt().asin() + sq / (4.0 * mu) * (ub * (1.0 - r) / uf).ln();
        let t = theta.tan();
        // the neutral point must lie inside the bite: 0 < φ_n < α
        let phi_n = sq * t;
        let alpha = (1.0 - (c.entry - h) / (2.0 * rd)).acos();
        if !(phi_n > 0.0 && phi_n < alpha) {
            return Err(MillError::NeutralPointOutsideBite {
                stand: self.stand,
                neutral_angle: phi_n,
                bite_angle: alpha,
            });
        }
        Ok(t * t)
    }

    fn finish(
        &self,
        c: &BiteConditions,
        h: f64,
        rd: f64,
        ev: &Eval,
        iterations: usize,
    ) -> Result<Bite> {
        let f = self.slip(c, h, rd, ev.kb, ev.kf)?;
        Ok(Bite {
            exit: h,
            force: ev.p * 1e-3,
            deformed_radius: rd,
            forward_slip: f,
            mean_resistance: ev.kbar,
            entry_yield: ev.kb,
            exit_yield: ev.kf,
            force_function: ev.qp,
            tension_factor: ev.x,
            force_slope: self.total_slope(ev, c.entry - h) * 1e-3,
            iterations,
        })
    }

    /// The bite at the given exit thickness `c.exit`: solves Hitchcock's
    /// radius together with the force (Newton on R', warm-started at
    /// `radius_guess` or at R when `None`).
    pub fn bite(
        &self,
        c: &BiteConditions,
        radius_guess: Option<f64>,
        settings: &NewtonSettings,
    ) -> Result<Bite> {
        let h = c.exit;
        let dh = c.entry - h;
        let mut rd = radius_guess.unwrap_or(self.radius * 1.2);
        let rc = self.radius * self.hitchcock / self.width;
        let et = self.entry_terms(c);
        let mut last = f64::INFINITY;
        for it in 1..=settings.max_iter {
            let ev = self.eval(c, h, rd, &et)?;
            let g = rd - self.radius - rc * ev.p / dh;
            let dg = 1.0 - rc * ev.pr / dh;
            let step = g / dg;
            rd -= step;
            if !(rd > 0.0) || !rd.is_finite() {
                break;
            }
            last = step;
            if step.abs() < settings.tol * 1e2 {
                // the correction is below tolerance: the last evaluation stands
                return self.finish(c, h, rd, &ev, it);
            }
        }
        Err(MillError::NoConvergence {
            stand: self.stand,
            iterations: settings.max_iter,
            last_step: last,
        })
    }

    /// Solves the gaugemeter equation h = P(H, h, τ_b, τ_f)/K + `loaded_gap`
    /// for h (Newton–Raphson on (h, R'), seed 003 Fig. 2), starting from
    /// `c.exit` and `radius_guess`. `loaded_gap` = S + e, mm.
    #[inline]
    pub fn solve_exit(
        &self,
        c: &BiteConditions,
        loaded_gap: f64,
        radius_guess: f64,
        settings: &NewtonSettings,
    ) -> Result<Bite> {
        let hh = c.entry;
        let mut h = c.exit;
        if !(h < hh) {
            h = hh - 1e-3 * hh;
        }
        let mut rd = if radius_guess > 0.0 {
            radius_guess
        } else {
            self.radius * 1.2
        };
        let rc = self.radius * self.hitchcock / self.width;
        let kinv = 1.0 / self.modulus_n;
        let et = self.entry_terms(c);
        let mut last = f64::INFINITY;
        for it in 1..=settings.max_iter {
            let ev = match self.eval(c, h, rd, &et) {
                Ok(ev) => ev,
                Err(MillError::CannotReduce { .. }) => {
                    return Err(MillError::CannotReduce {
                        stand: self.stand,
                        entry: hh,
                        exit: h,
                        gap: loaded_gap,
                    })
                }
                Err(e) => return Err(e),
            };
            let dh = hh - h;
            let g1 = h - loaded_gap - ev.p * kinv;
            let g2 = rd - self.radius - rc * ev.p / dh;
            let j11 = 1.0 - ev.ph * kinv;
            let j12 = -ev.pr * kinv;
            let j21 = -rc * (ev.ph / dh + ev.p / (dh * dh));
            let j22 = 1.0 - rc * ev.pr / dh;
            let det = j11 * j22 - j12 * j21;
            let dxh = (g1 * j22 - j12 * g2) / det;
            let dxr = (j11 * g2 - j21 * g1) / det;
            let mut hn = h - dxh;
            if hn >= hh {
                // keep the iterate inside the bite: halve towards H
                hn = 0.5 * (h + hh);
            }
            h = hn;
            rd -= dxr;
            last = dxh;
            if !(h.is_finite() && rd.is_finite() && rd > 0.0 && h > 0.0) {
                break;
            }
            // Newton converges quadratically with constant ≈ 1/(2Δh) (the
            // force has a √Δh singularity at h = H): the error left after
            // this correction is about dxh²/(2Δh). Accept when that is below
            // tol; the force then follows from the gaugemeter equation at the
            // new h (consistent to O(dxh²)).
            if dxh * dxh < settings.tol * 2.0 * (hh - h) || dxh.abs() < settings.tol {
                let force_n = (h - loaded_gap) * self.modulus_n;
                if force_n * 1e-3 > self.max_force {
                    return Err(MillError::ForceLimit {
                        stand: self.stand,
                        entry: hh,
                        exit: h,
                        force_kn: force_n * 1e-3,
                        limit_kn: self.max_force,
                    });
                }
                // exit yield stress at the accepted h (the slip is sensitive to it)
                let e2 = et.e1 + STRAIN_FACTOR * (hh / h).ln();
                let kf = PLANE_STRAIN * et.a * e2.powf(self.n);
                let ev = Eval {
                    p: force_n,
                    kf,
                    ..ev
                };
                return self.finish(c, h, rd, &ev, it);
            }
        }
        Err(MillError::NoConvergence {
            stand: self.stand,
            iterations: settings.max_iter,
            last_step: last,
        })
    }

    /// Forward slip only, at the given bite (used by the tension dynamics in
    /// the simulator, where h and R' are already solved).
    #[inline]
    pub fn forward_slip(&self, c: &BiteConditions, bite: &Bite) -> Result<f64> {
        self.slip(
            c,
            bite.exit,
            bite.deformed_radius,
            bite.entry_yield,
            bite.exit_yield,
        )
    }
}
