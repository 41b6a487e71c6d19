//! SISO transfer functions: weights and filters written as num/den, and
//! their state-space realisations.
//!
//! # What it solves
//! `G(s) = num(s)/den(s)` (or `G(z)` with a sampling time), coefficients in
//! descending powers, enough to write weights such as `20/(s + 0.001)`,
//! `2000(s+100)(s+500)/(s+1e4)²` or `(860z − 860)/(1.02z − 0.98)` and realise
//! them ([`TransferFunction::to_ss`]), evaluate them ([`TransferFunction::eval`],
//! [`TransferFunction::freqresp`]), combine them (series / parallel products,
//! [`zpk`]) and build diagonal MIMO weights `W·I_n` ([`diag_weight`]).
//!
//! # Method
//! Realisation in controllable canonical form (MATLAB `tf2ss`): with the
//! denominator normalised to `sⁿ + a₁sⁿ⁻¹ + … + aₙ` and the numerator padded
//! to `b₀sⁿ + … + bₙ`: `A` has first row `−a`, ones on the subdiagonal,
//! `B = e₁`, `C = [b₁ − b₀a₁, …, bₙ − b₀aₙ]`, `D = b₀`. The state coordinates
//! are then scaled by powers of two of `ρ = |aₙ|^{1/n}` (the geometric mean
//! root modulus) — a diagonal similarity — so that the companion entries are
//! of comparable size (coefficients like 1e8 next to 1 otherwise make
//! `(sI − A)` needlessly ill-conditioned).
//! Evaluation by Horner's rule in s (|s| ≤ 1) or in 1/s (|s| > 1), which
//! avoids overflow and loss of accuracy at high frequency.
//!
//! # Numerical aspects
//! Coefficient representations of high-order polynomials are ill-conditioned
//! (Wilkinson); this module is meant for low-order weights and filters. For
//! high order, build state-space models directly and interconnect them.
//!
//! # Errors
//! [`Error::InvalidArgument`] (empty or zero denominator, an improper
//! function in `to_ss`), [`Error::NonFinite`], [`Error::InvalidSamplingTime`],
//! [`Error::DomainMismatch`] when combining functions of different domains.
//!
//! # References
//! T. Kailath, *Linear Systems*, 1980, §2.1 (controllable canonical form);
//! MATLAB `tf`, `tf2ss`, `zpk`, `freqresp`.

use crate::{Error, Result, StateSpace, TimeDomain};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// A SISO transfer function `num/den` in s (continuous) or z (discrete),
/// coefficients in descending powers, leading zeros stripped.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    /// Numerator coefficients, highest power first.
    pub num: Vec<f64>,
    /// Denominator coefficients, highest power first (leading entry ≠ 0).
    pub den: Vec<f64>,
    /// Time domain (continuous, or discrete with Ts).
    pub domain: TimeDomain,
}

fn strip(v: &[f64]) -> Vec<f64> {
    let first = v.iter().position(|&c| c != 0.0).unwrap_or(v.len());
    let s = v[first..].to_vec();
    if s.is_empty() {
        vec![0.0]
    } else {
        s
    }
}

/// A continuous transfer function `num(s)/den(s)` (MATLAB `tf(num, den)`).
///
/// ```
/// let w = statespace::tf(&[20.0], &[1.0, 0.001]).unwrap();
/// assert!((w.eval(0.0.into()).re - 20000.0).abs() < 1e-9);
/// ```
pub fn tf(num: &[f64], den: &[f64]) -> Result<TransferFunction> {
    TransferFunction::new(num, den, TimeDomain::Continuous)
}

/// A discrete transfer function `num(z)/den(z)` with sampling time `ts`.
pub fn tf_discrete(num: &[f64], den: &[f64], ts: f64) -> Result<TransferFunction> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(Error::InvalidSamplingTime(ts));
    }
    TransferFunction::new(num, den, TimeDomain::Discrete { ts })
}

/// Polynomial with the given roots times `gain`, real coefficients; complex
/// roots must come in conjugate pairs.
fn poly_from_roots(what: &'static str, roots: &[Complex64], gain: f64) -> Result<Vec<f64>> {
    let mut c = vec![Complex64::new(gain, 0.0)];
    for r in roots {
        if !(r.re.is_finite() && r.im.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    let scale = c
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for z in &c {
        if z.im.abs() > 1e-10 * scale {
            return Err(Error::InvalidArgument {
                what,
                detail: "complex roots must come in conjugate pairs for a real transfer function"
                    .into(),
            });
        }
    }
    Ok(c.iter().map(|z| z.re).collect())
}

/// A transfer function from zeros, poles and gain:
/// `k·Π(s − zᵢ)/Π(s − pᵢ)` (MATLAB `zpk`).
///
/// ```
/// use num_complex::Complex64 as C;
/// use statespace::{zpk, TimeDomain};
/// let w = zpk(&[C::new(-100.0, 0.0), C::new(-500.0, 0.0)],
///             &[C::new(-1e4, 0.0), C::new(-1e4, 0.0)], 2000.0, TimeDomain::Continuous).unwrap();
/// assert_eq!(w.num, vec![2000.0, 1.2e6, 1e8]);
/// ```
pub fn zpk(
    zeros: &[Complex64],
    poles: &[Complex64],
    gain: f64,
    domain: TimeDomain,
) -> Result<TransferFunction> {
    if !gain.is_finite() {
        return Err(Error::NonFinite { what: "zpk gain" });
    }
    let num = poly_from_roots("zpk zeros", zeros, gain)?;
    let den = poly_from_roots("zpk poles", poles, 1.0)?;
    TransferFunction::new(&num, &den, domain)
}

fn conv(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut c = vec![0.0; n];
    for (i, x) in a.iter().enumerate() {
        c[n - a.len() + i] += x;
    }
    for (i, x) in b.iter().enumerate() {
        c[n - b.len() + i] += x;
    }
    c
}

/// Horner's rule for descending coefficients at `x`.
fn horner(c: &[f64], x: Complex64) -> Complex64 {
    c.iter()
        .fold(Complex64::new(0.0, 0.0), |acc, &ci| acc * x + ci)
}

impl TransferFunction {
    /// A transfer function in the given domain (checked: finite
    /// coefficients, non-zero denominator; leading zeros stripped).
    pub fn new(num: &[f64], den: &[f64], domain: TimeDomain) -> Result<Self> {
        if let TimeDomain::Discrete { ts } = domain {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(Error::InvalidSamplingTime(ts));
            }
        }
        if num.is_empty() || den.is_empty() {
            return Err(Error::InvalidArgument {
                what: "transfer function",
                detail: "numerator and denominator need at least one coefficient".into(),
            });
        }
        if !num.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFinite {
                what: "transfer function numerator",
            });
        }
        if !den.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFinite {
                what: "transfer function denominator",
            });
        }
        let den = strip(den);
        if den == [0.0] {
            return Err(Error::InvalidArgument {
                what: "transfer function denominator",
                detail: "the denominator is identically zero".into(),
            });
        }
        Ok(Self {
            num: strip(num),
            den,
            domain,
        })
    }

    /// The sampling time, `None` for continuous time.
    pub fn ts(&self) -> Option<f64> {
        self.domain.ts()
    }

    /// Whether deg num ≤ deg den (realisable as a state-space model).
    pub fn is_proper(&self) -> bool {
        self.num.len() <= self.den.len()
    }

    /// G(x) at a complex point (s for continuous, z for discrete).
    /// Returns an infinite or NaN value at a pole.
    pub fn eval(&self, x: Complex64) -> Complex64 {
        let dn = self.num.len() as i32 - 1;
        let dd = self.den.len() as i32 - 1;
        if x.norm() <= 1.0 {
            horner(&self.num, x) / horner(&self.den, x)
        } else {
            // num(x)/den(x) = x^{dn-dd} · rev_num(1/x) / rev_den(1/x)
            let y = x.inv();
            let rn: Vec<f64> = self.num.iter().rev().copied().collect();
            let rd: Vec<f64> = self.den.iter().rev().copied().collect();
            horner(&rn, y) / horner(&rd, y) * x.powi(dn - dd)
        }
    }

    /// Frequency response at the frequencies `w` (rad/s): G(jω), or
    /// G(e^{jωTs}) for discrete functions.
    pub fn freqresp(&self, w: &[f64]) -> Vec<Complex64> {
        w.iter()
            .map(|&wk| match self.domain {
                TimeDomain::Continuous => self.eval(Complex64::new(0.0, wk)),
                TimeDomain::Discrete { ts } => self.eval(Complex64::from_polar(1.0, wk * ts)),
            })
            .collect()
    }

    /// Realisation in (scaled) controllable canonical form; errors for an
    /// improper function.
    ///
    /// ```
    /// let w = statespace::tf_discrete(&[860.0, -860.0], &[1.02, -0.98], 0.002).unwrap();
    /// let g = w.to_ss().unwrap();
    /// assert_eq!((g.nstates(), g.ts()), (1, Some(0.002)));
    /// ```
    pub fn to_ss(&self) -> Result<StateSpace> {
        let num = strip(&self.num);
        let den = strip(&self.den);
        if den == [0.0] {
            return Err(Error::InvalidArgument {
                what: "transfer function denominator",
                detail: "the denominator is identically zero".into(),
            });
        }
        if num.len() > den.len() {
            return Err(Error::InvalidArgument {
                what: "transfer function",
                detail: format!(
                    "improper (numerator degree {} > denominator degree {}): no state-space \
                     realisation",
                    num.len() - 1,
                    den.len() - 1
                ),
            });
        }
        let n = den.len() - 1;
        let lead = den[0];
        let a: Vec<f64> = den.iter().map(|c| c / lead).collect();
        let mut b = vec![0.0; n + 1];
        for (i, c) in num.iter().enumerate() {
            b[n + 1 - num.len() + i] = c / lead;
        }
        let d0 = b[0];
        // Diagonal scaling x̃ᵢ = xᵢ / t_i with t_i = ρ^{n−1−i} (powers of two).
        let rho = if n > 0 && a[n] != 0.0 {
            let r = a[n].abs().powf(1.0 / n as f64);
            let kmax = (900 / n) as f64;
            2f64.powi(r.log2().round().clamp(-kmax, kmax) as i32)
        } else {
            1.0
        };
        let t: Vec<f64> = (0..n).map(|i| rho.powi((n - 1 - i) as i32)).collect();
        let mut am = DMatrix::zeros(n, n);
        for j in 0..n {
            am[(0, j)] = -a[j + 1] * t[j] / t[0];
        }
        for i in 1..n {
            am[(i, i - 1)] = t[i - 1] / t[i];
        }
        let mut bm = DMatrix::zeros(n, 1);
        if n > 0 {
            bm[(0, 0)] = 1.0 / t[0];
        }
        let cm = DMatrix::from_fn(1, n, |_, j| (b[j + 1] - d0 * a[j + 1]) * t[j]);
        StateSpace::with_domain(am, bm, cm, DMatrix::from_element(1, 1, d0), self.domain)
    }

    /// The product `self · other` (series connection).
    pub fn series(&self, other: &TransferFunction) -> Result<TransferFunction> {
        let domain = self.domain.common(&other.domain)?;
        TransferFunction::new(
            &conv(&self.num, &other.num),
            &conv(&self.den, &other.den),
            domain,
        )
    }

    /// The sum `self + other` (parallel connection); no cancellation of
    /// common factors.
    pub fn parallel(&self, other: &TransferFunction) -> Result<TransferFunction> {
        let domain = self.domain.common(&other.domain)?;
        let num = poly_add(&conv(&self.num, &other.den), &conv(&other.num, &self.den));
        TransferFunction::new(&num, &conv(&self.den, &other.den), domain)
    }

    /// `k · self`.
    pub fn scale(&self, k: f64) -> Result<TransferFunction> {
        let num: Vec<f64> = self.num.iter().map(|c| c * k).collect();
        TransferFunction::new(&num, &self.den, self.domain)
    }

    /// Poles (roots of the denominator), from the eigenvalues of the
    /// companion matrix.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        roots(&self.den)
    }

    /// Zeros (roots of the numerator).
    pub fn zeros(&self) -> Result<Vec<Complex64>> {
        roots(&self.num)
    }
}

fn roots(p: &[f64]) -> Result<Vec<Complex64>> {
    let p = strip(p);
    let n = p.len() - 1;
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut c = DMatrix::zeros(n, n);
    for j in 0..n {
        c[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        c[(i, i - 1)] = 1.0;
    }
    let bal = crate::expm::balance_diagonal(&c);
    crate::linalg::eigenvalues(&bal.a)
}

/// The diagonal MIMO weight `W·I_n` realised as n block-diagonal copies of
/// `w.to_ss()` (n inputs, n outputs).
///
/// ```
/// let w = statespace::tf(&[20.0], &[1.0, 0.001]).unwrap();
/// let g = statespace::diag_weight(&w, 3).unwrap();
/// assert_eq!((g.nstates(), g.ninputs(), g.noutputs()), (3, 3, 3));
/// ```
pub fn diag_weight(w: &TransferFunction, n: usize) -> Result<StateSpace> {
    let g = w.to_ss()?;
    let k = g.nstates();
    let (a, b, c, d) = (g.a(), g.b(), g.c(), g.d());
    let mut am = DMatrix::zeros(n * k, n * k);
    let mut bm = DMatrix::zeros(n * k, n);
    let mut cm = DMatrix::zeros(n, n * k);
    let mut dm = DMatrix::zeros(n, n);
    for i in 0..n {
        am.view_mut((i * k, i * k), (k, k)).copy_from(a);
        bm.view_mut((i * k, i), (k, 1)).copy_from(b);
        cm.view_mut((i, i * k), (1, k)).copy_from(c);
        dm[(i, i)] = d[(0, 0)];
    }
    StateSpace::with_domain(am, bm, cm, dm, w.domain)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_rejects() {
        let w = tf(&[0.0, 0.0, 1.0], &[0.0, 1.0, 2.0]).unwrap();
        assert_eq!(w.num, vec![1.0]);
        assert_eq!(w.den, vec![1.0, 2.0]);
        assert!(tf(&[1.0], &[0.0, 0.0]).is_err());
        assert!(tf(&[1.0], &[]).is_err());
        assert!(tf(&[f64::NAN], &[1.0]).is_err());
        assert!(tf_discrete(&[1.0], &[1.0], 0.0).is_err());
        assert!(tf(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap().to_ss().is_err());
    }

    #[test]
    fn static_gain_realisation() {
        let g = tf(&[3.0], &[2.0]).unwrap().to_ss().unwrap();
        assert_eq!(g.nstates(), 0);
        assert_eq!(g.d()[(0, 0)], 1.5);
    }

    #[test]
    fn arithmetic() {
        let a = tf(&[1.0], &[1.0, 1.0]).unwrap();
        let b = tf(&[2.0], &[1.0, 3.0]).unwrap();
        let p = a.series(&b).unwrap();
        let s = a.parallel(&b).unwrap();
        let x = Complex64::new(0.3, 1.7);
        assert!((p.eval(x) - a.eval(x) * b.eval(x)).norm() < 1e-14);
        assert!((s.eval(x) - a.eval(x) - b.eval(x)).norm() < 1e-14);
        let mut z = p.poles().unwrap();
        z.sort_by(|u, v| u.re.partial_cmp(&v.re).unwrap());
        assert!((z[0].re + 3.0).abs() < 1e-12 && (z[1].re + 1.0).abs() < 1e-12);
    }
}
