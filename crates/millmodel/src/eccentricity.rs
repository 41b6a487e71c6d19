//! Gaugemeter thickness estimate and the roll-eccentricity estimator of
//! seed 001 §3 (eqs. 12–19), as a real-time component.
//!
//! # What it solves
//! The gaugemeter estimate ĥ_g = ΔP/M + ΔS (12) misses the eccentricity e,
//! which moves the roll gap without changing the force. With the exit gauge
//! reading Δh_m(t) = Δh(t − τ_d) (transport delay τ_d), the delayed
//! eccentricity sample is ê*(t − τ_d) = Δh_m(t) − ΔP(t − τ_d)/M − ΔS(t − τ_d)
//! (14). Each harmonic ω_j is extracted by Goodwin's filter (17)
//! ê_j(z) = (εC_j z − ε)/(z² − (2 − ε)C_j z + (1 − ε))·ê*(z), C_j = cos ω_jT,
//! which has gain exactly 1 and phase 0 at ω_j; the current eccentricity is
//! extrapolated by periodicity (15), (18): ê(t) = Σ_j ê_j(t − τ_j) with
//! τ_j = m_j·P_j − τ_d, m_j the smallest integer with m_j·P_j ≥ τ_d, so that
//! the filter output of τ_j ago (an estimate for t − τ_j − τ_d = t − m_jP_j)
//! equals the current value; the compensated estimate is
//! Δĥ = ΔP/M + ΔS + ê (19).
//!
//! # Method
//! All delays are ring buffers sized at construction with linear
//! interpolation for fractional delays; each step is O(p) with no allocation.
//! [`EccentricityEstimator`] implements [`statespace::DiscreteController`]
//! with measurements y = [Δh_m, ΔP, ΔS] and outputs [ê, Δĥ, ĥ_g].
//!
//! # Numerical aspects
//! The filter's poles have radius √(1 − ε), the estimate settles with time
//! constant ≈ 2T/ε. Its rejection of a sine 20 % off ω_j is about
//! θ/(2.2ε) with θ = ω_jT (for θ ≪ 1): ε = 0.005 needs T ≳ 4.4 ms at the
//! seed's ω₀ = 25.13 rad/s for a 10× rejection; the default T is 10 ms.
//!
//! # Errors
//! [`MillError::InvalidParameter`] for non-positive T, ε ∉ (0, 1),
//! frequencies at or beyond Nyquist, τ_d < 0.
//!
//! # References
//! Seed 001 §3, eqs. (12)–(19), Fig. 2; G. C. Goodwin et al., IEEE Trans.
//! ASSP 34(3) 479–485 (1986); W. J. Edwards, G. C. Goodwin, IFAC 1987.

use crate::error::{MillError, Result};
use statespace::{check_step_sizes, DiscreteController};

/// Settings of the eccentricity estimator.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct EccentricitySettings {
    /// Sampling time T, s (default 10 ms, see the module docs).
    pub ts: f64,
    /// Harmonic frequencies ω_j, rad/s (default: the seed's backup-roll
    /// frequency ω₀ = 2π/0.25 s = 25.13 rad/s and its 3rd harmonic).
    pub frequencies: Vec<f64>,
    /// Filter parameter ε, 0 < ε < 1 (seed 001: 0.005).
    pub epsilon: f64,
    /// Transport delay of the exit gauge τ_d, s (seed 001: 0.15 s).
    pub gauge_delay: f64,
    /// Mill modulus M used by the gaugemeter, kN/mm.
    pub mill_modulus: f64,
}

impl Default for EccentricitySettings {
    fn default() -> Self {
        let w0 = 2.0 * std::f64::consts::PI / 0.25;
        Self {
            ts: 0.01,
            frequencies: vec![w0, 3.0 * w0],
            epsilon: 0.005,
            gauge_delay: 0.15,
            mill_modulus: 4000.0,
        }
    }
}

impl EccentricitySettings {
    /// Sets the sampling time (s).
    pub fn with_ts(mut self, ts: f64) -> Self {
        self.ts = ts;
        self
    }
    /// Sets the harmonic frequencies (rad/s).
    pub fn with_frequencies(mut self, w: Vec<f64>) -> Self {
        self.frequencies = w;
        self
    }
    /// Sets ε.
    pub fn with_epsilon(mut self, eps: f64) -> Self {
        self.epsilon = eps;
        self
    }
    /// Sets the gauge delay τ_d (s).
    pub fn with_gauge_delay(mut self, tau: f64) -> Self {
        self.gauge_delay = tau;
        self
    }
    /// Sets the mill modulus M (kN/mm).
    pub fn with_mill_modulus(mut self, m: f64) -> Self {
        self.mill_modulus = m;
        self
    }
}

/// Goodwin's sinusoid-extraction filter (seed 001 eq. 17) for one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct GoodwinFilter {
    c: f64,
    eps: f64,
    y1: f64,
    y2: f64,
    u1: f64,
    u2: f64,
}

impl GoodwinFilter {
    /// The filter for frequency `w` (rad/s) at sampling time `ts` (s).
    pub fn new(w: f64, ts: f64, eps: f64) -> Result<Self> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(MillError::InvalidParameter {
                what: "ts".into(),
                detail: format!("must be > 0, got {ts}"),
            });
        }
        if !(eps > 0.0 && eps < 1.0) {
            return Err(MillError::InvalidParameter {
                what: "epsilon".into(),
                detail: format!("must be in (0, 1), got {eps}"),
            });
        }
        if !(w > 0.0 && w * ts < std::f64::consts::PI) {
            return Err(MillError::InvalidParameter {
                what: "frequency".into(),
                detail: format!(
                    "{w} rad/s must be in (0, π/T = {})",
                    std::f64::consts::PI / ts
                ),
            });
        }
        Ok(Self {
            c: (w * ts).cos(),
            eps,
            y1: 0.0,
            y2: 0.0,
            u1: 0.0,
            u2: 0.0,
        })
    }

    /// One step: input ê*_j(k), returns ê_j(k).
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let y = (2.0 - self.eps) * self.c * self.y1 - (1.0 - self.eps) * self.y2
            + self.eps * self.c * self.u1
            - self.eps * self.u2;
        self.y2 = self.y1;
        self.y1 = y;
        self.u2 = self.u1;
        self.u1 = u;
        y
    }

    /// Numerator and denominator in descending powers of z.
    pub fn coefficients(&self) -> ([f64; 3], [f64; 3]) {
        (
            [0.0, self.eps * self.c, -self.eps],
            [1.0, -(2.0 - self.eps) * self.c, 1.0 - self.eps],
        )
    }

    /// Clears the state.
    pub fn reset(&mut self) {
        *self = Self {
            y1: 0.0,
            y2: 0.0,
            u1: 0.0,
            u2: 0.0,
            ..*self
        };
    }
}

/// A fixed-length delay with linear interpolation (no allocation per step).
#[derive(Debug, Clone, PartialEq)]
struct Fifo {
    buf: Vec<f64>,
    head: usize,
    whole: usize,
    frac: f64,
}

impl Fifo {
    fn new(delay_samples: f64) -> Self {
        let whole = delay_samples.floor() as usize;
        Self {
            buf: vec![0.0; whole + 2],
            head: 0,
            whole,
            frac: delay_samples - whole as f64,
        }
    }
    /// Pushes x(k), returns x(k − d).
    #[inline]
    fn push(&mut self, x: f64) -> f64 {
        let n = self.buf.len();
        self.head = (self.head + 1) % n;
        self.buf[self.head] = x;
        let a = self.buf[(self.head + n - self.whole) % n];
        let b = self.buf[(self.head + n - self.whole - 1) % n];
        a + self.frac * (b - a)
    }
    fn reset(&mut self) {
        self.buf.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// The eccentricity estimator and compensated gaugemeter of seed 001 §3.
///
/// ```
/// use millmodel::{EccentricityEstimator, EccentricitySettings};
/// use statespace::DiscreteController;
/// let mut est = EccentricityEstimator::new(EccentricitySettings::default()).unwrap();
/// let mut out = [0.0; 3];
/// est.step(&[0.0, 0.0, 0.0], &[], &mut out).unwrap();
/// assert_eq!(out, [0.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EccentricityEstimator {
    settings: EccentricitySettings,
    p_delay: Fifo,
    s_delay: Fifo,
    filters: Vec<GoodwinFilter>,
    extrapolate: Vec<Fifo>,
    last_raw: f64,
}

impl EccentricityEstimator {
    /// Builds the estimator.
    pub fn new(settings: EccentricitySettings) -> Result<Self> {
        let ts = settings.ts;
        if !(settings.gauge_delay.is_finite() && settings.gauge_delay >= 0.0) {
            return Err(MillError::InvalidParameter {
                what: "gauge_delay".into(),
                detail: format!("must be ≥ 0, got {}", settings.gauge_delay),
            });
        }
        if !(settings.mill_modulus.is_finite() && settings.mill_modulus > 0.0) {
            return Err(MillError::InvalidParameter {
                what: "mill_modulus".into(),
                detail: format!("must be > 0, got {}", settings.mill_modulus),
            });
        }
        let mut filters = Vec::with_capacity(settings.frequencies.len());
        let mut extrapolate = Vec::with_capacity(settings.frequencies.len());
        for &w in &settings.frequencies {
            filters.push(GoodwinFilter::new(w, ts, settings.epsilon)?);
            let period = 2.0 * std::f64::consts::PI / w;
            let m = (settings.gauge_delay / period - 1e-12).ceil().max(0.0);
            let tau_j = m * period - settings.gauge_delay;
            extrapolate.push(Fifo::new(tau_j / ts));
        }
        let d = settings.gauge_delay / ts;
        Ok(Self {
            p_delay: Fifo::new(d),
            s_delay: Fifo::new(d),
            filters,
            extrapolate,
            settings,
            last_raw: 0.0,
        })
    }

    /// Settings.
    pub fn settings(&self) -> &EccentricitySettings {
        &self.settings
    }

    /// The delays τ_j of eq. (18), s.
    pub fn extrapolation_delays(&self) -> Vec<f64> {
        self.extrapolate
            .iter()
            .map(|f| (f.whole as f64 + f.frac) * self.settings.ts)
            .collect()
    }

    /// The last raw sample ê*(t − τ_d) of eq. (14), mm.
    pub fn raw(&self) -> f64 {
        self.last_raw
    }

    /// One step with the exit-gauge deviation `dh_m` (mm), force deviation
    /// `dp` (kN) and gap deviation `ds` (mm) at the current time. Returns
    /// (ê, Δĥ, ĥ_g) in mm: eccentricity estimate, compensated thickness
    /// estimate (19) and plain gaugemeter (12).
    #[inline]
    pub fn update(&mut self, dh_m: f64, dp: f64, ds: f64) -> (f64, f64, f64) {
        let m = self.settings.mill_modulus;
        let hg = dp / m + ds;
        let p_old = self.p_delay.push(dp);
        let s_old = self.s_delay.push(ds);
        let raw = dh_m - p_old / m - s_old;
        self.last_raw = raw;
        let mut e = 0.0;
        for (f, x) in self.filters.iter_mut().zip(self.extrapolate.iter_mut()) {
            let ej = f.step(raw);
            e += x.push(ej);
        }
        (e, hg + e, hg)
    }
}

impl DiscreteController for EccentricityEstimator {
    fn ts(&self) -> f64 {
        self.settings.ts
    }
    fn n_measurements(&self) -> usize {
        3
    }
    fn n_references(&self) -> usize {
        0
    }
    fn n_controls(&self) -> usize {
        3
    }
    /// y = [Δh_m (mm), ΔP (kN), ΔS (mm)], u = [ê, Δĥ, ĥ_g] (mm).
    fn step(&mut self, y: &[f64], r: &[f64], u: &mut [f64]) -> statespace::Result<()> {
        check_step_sizes(self, y, r, u)?;
        let (e, h, g) = self.update(y[0], y[1], y[2]);
        u[0] = e;
        u[1] = h;
        u[2] = g;
        Ok(())
    }
    fn reset(&mut self) {
        self.p_delay.reset();
        self.s_delay.reset();
        self.filters.iter_mut().for_each(GoodwinFilter::reset);
        self.extrapolate.iter_mut().for_each(Fifo::reset);
        self.last_raw = 0.0;
    }
}
