//! Every routine against straightforward reference computations (naive loops,
//! reconstructions) on seeded random matrices, for every argument combination
//! clarabel uses and the others the symbols accept. Leading dimensions are
//! padded and the padding / untouched triangles hold NaN sentinels, so a
//! routine that reads or writes outside its operand fails.

use faer_lapack::*;
use std::ffi::c_char;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Column-major dense matrix with leading dimension `ld` (padding = NaN).
#[derive(Clone)]
struct M {
    r: usize,
    c: usize,
    ld: usize,
    d: Vec<f64>,
}
impl M {
    fn rand(r: usize, c: usize, pad: usize, g: &mut Lcg) -> M {
        let ld = (r + pad).max(1);
        let mut d = vec![f64::NAN; ld * c.max(1)];
        for j in 0..c {
            for i in 0..r {
                d[i + j * ld] = g.next();
            }
        }
        M { r, c, ld, d }
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        self.d[i + j * self.ld]
    }
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.d[i + j * self.ld] = v;
    }
    fn t(&self) -> M {
        let mut o = M {
            r: self.c,
            c: self.r,
            ld: self.c.max(1),
            d: vec![0.0; self.c.max(1) * self.r.max(1)],
        };
        for i in 0..self.r {
            for j in 0..self.c {
                o.set(j, i, self.at(i, j));
            }
        }
        o
    }
    fn mul(&self, b: &M) -> M {
        let mut o = M {
            r: self.r,
            c: b.c,
            ld: self.r.max(1),
            d: vec![0.0; self.r.max(1) * b.c.max(1)],
        };
        for i in 0..self.r {
            for j in 0..b.c {
                let mut s = 0.0;
                for k in 0..self.c {
                    s += self.at(i, k) * b.at(k, j);
                }
                o.set(i, j, s);
            }
        }
        o
    }
    fn spd(n: usize, pad: usize, g: &mut Lcg) -> M {
        let x = M::rand(n, n, 0, g);
        let p = x.mul(&x.t());
        let mut o = M::rand(n, n, pad, g);
        for i in 0..n {
            for j in 0..n {
                o.set(i, j, p.at(i, j) + if i == j { n as f64 } else { 0.0 });
            }
        }
        o
    }
    fn sym(n: usize, pad: usize, g: &mut Lcg) -> M {
        let mut o = M::rand(n, n, pad, g);
        for i in 0..n {
            for j in 0..i {
                let v = o.at(i, j);
                o.set(j, i, v);
            }
        }
        o
    }
}

fn maxdiff(a: &M, b: &M) -> f64 {
    assert_eq!((a.r, a.c), (b.r, b.c));
    let mut m: f64 = 0.0;
    for i in 0..a.r {
        for j in 0..a.c {
            let d = (a.at(i, j) - b.at(i, j)).abs();
            m = if d.is_nan() { f64::INFINITY } else { m.max(d) };
        }
    }
    m
}

fn c(x: u8) -> c_char {
    x as c_char
}

fn op(a: &M, t: u8) -> M {
    if t == b'N' {
        a.clone()
    } else {
        a.t()
    }
}

#[test]
fn dgemm_all_transposes_strides_and_betas() {
    let mut g = Lcg(1);
    for &ta in b"NTCn" {
        for &tb in b"NTct" {
            for &(m, n, k) in &[(3usize, 4usize, 5usize), (1, 1, 1), (6, 2, 3), (4, 4, 0)] {
                for &(alpha, beta) in &[(1.3, 0.0), (1.0, 1.0), (-0.4, 0.7), (0.0, 2.0)] {
                    let ua = ta.to_ascii_uppercase();
                    let ub = tb.to_ascii_uppercase();
                    let a = if ua == b'N' {
                        M::rand(m, k, 2, &mut g)
                    } else {
                        M::rand(k, m, 1, &mut g)
                    };
                    let b = if ub == b'N' {
                        M::rand(k, n, 3, &mut g)
                    } else {
                        M::rand(n, k, 0, &mut g)
                    };
                    let mut cm = M::rand(m, n, 2, &mut g);
                    if beta == 0.0 {
                        for j in 0..n {
                            for i in 0..m {
                                cm.set(i, j, f64::NAN);
                            }
                        }
                    }
                    let c0 = cm.clone();
                    let prod = op(&a, ua).mul(&op(&b, ub));
                    let (mi, ni, ki) = (m as i32, n as i32, k as i32);
                    let (lda, ldb, ldc) = (a.ld as i32, b.ld as i32, cm.ld as i32);
                    unsafe {
                        dgemm_(
                            &c(ta),
                            &c(tb),
                            &mi,
                            &ni,
                            &ki,
                            &alpha,
                            a.d.as_ptr(),
                            &lda,
                            b.d.as_ptr(),
                            &ldb,
                            &beta,
                            cm.d.as_mut_ptr(),
                            &ldc,
                        );
                    }
                    let mut want = c0.clone();
                    for i in 0..m {
                        for j in 0..n {
                            let old = if beta == 0.0 { 0.0 } else { beta * c0.at(i, j) };
                            want.set(i, j, alpha * prod.at(i, j) + old);
                        }
                    }
                    assert!(maxdiff(&cm, &want) < 1e-13, "dgemm {ta} {tb} {m}x{n}x{k}");
                    // padding untouched
                    for j in 0..n {
                        for i in m..cm.ld {
                            assert!(cm.d[i + j * cm.ld].is_nan());
                        }
                    }
                }
            }
        }
    }
}

fn strided(v: &[f64], inc: i32) -> Vec<f64> {
    // BLAS layout of a logical vector v with increment inc (others NaN).
    let len = v.len();
    let a = inc.unsigned_abs() as usize;
    let mut out = vec![f64::NAN; 1 + (len.max(1) - 1) * a];
    for (i, &x) in v.iter().enumerate() {
        let pos = if inc > 0 { i * a } else { (len - 1 - i) * a };
        out[pos] = x;
    }
    out
}
fn unstrided(s: &[f64], len: usize, inc: i32) -> Vec<f64> {
    let a = inc.unsigned_abs() as usize;
    (0..len)
        .map(|i| {
            if inc > 0 {
                s[i * a]
            } else {
                s[(len - 1 - i) * a]
            }
        })
        .collect()
}

#[test]
fn dgemv_transposes_and_increments() {
    let mut g = Lcg(2);
    for &t in b"NTC" {
        for &(m, n) in &[(4usize, 3usize), (1, 5), (5, 1)] {
            for &incx in &[1, 2, -1, -3] {
                for &incy in &[1, 3, -2] {
                    for &(alpha, beta) in &[(1.0, 0.0), (0.5, -1.5)] {
                        let a = M::rand(m, n, 2, &mut g);
                        let (lx, ly) = if t == b'N' { (n, m) } else { (m, n) };
                        let x: Vec<f64> = (0..lx).map(|_| g.next()).collect();
                        let y0: Vec<f64> = (0..ly)
                            .map(|_| if beta == 0.0 { f64::NAN } else { g.next() })
                            .collect();
                        let xs = strided(&x, incx);
                        let mut ys = strided(&y0, incy);
                        let (mi, ni, lda) = (m as i32, n as i32, a.ld as i32);
                        unsafe {
                            dgemv_(
                                &c(t),
                                &mi,
                                &ni,
                                &alpha,
                                a.d.as_ptr(),
                                &lda,
                                xs.as_ptr(),
                                &incx,
                                &beta,
                                ys.as_mut_ptr(),
                                &incy,
                            );
                        }
                        let y = unstrided(&ys, ly, incy);
                        let oa = op(&a, t);
                        for i in 0..ly {
                            let mut s = 0.0;
                            for k in 0..lx {
                                s += oa.at(i, k) * x[k];
                            }
                            let old = if beta == 0.0 { 0.0 } else { beta * y0[i] };
                            assert!(
                                (y[i] - (alpha * s + old)).abs() < 1e-13,
                                "dgemv {t} {incx} {incy}"
                            );
                        }
                    }
                }
            }
        }
    }
}

/// Symmetric matrix whose triangle *not* named by `uplo` is NaN.
fn half(a: &M, upper: bool) -> M {
    let mut h = a.clone();
    for i in 0..a.r {
        for j in 0..a.c {
            if (upper && i > j) || (!upper && i < j) {
                h.set(i, j, f64::NAN);
            }
        }
    }
    h
}

#[test]
fn dsymv_reads_only_its_triangle() {
    let mut g = Lcg(3);
    for &u in b"ULl" {
        let up = u.eq_ignore_ascii_case(&b'U');
        for &n in &[1usize, 4, 7] {
            for &(incx, incy) in &[(1, 1), (2, -1), (-2, 3)] {
                for &(alpha, beta) in &[(1.0, 0.0), (-2.0, 0.5)] {
                    let s = M::sym(n, 1, &mut g);
                    let h = half(&s, up);
                    let x: Vec<f64> = (0..n).map(|_| g.next()).collect();
                    let y0: Vec<f64> = (0..n)
                        .map(|_| if beta == 0.0 { f64::NAN } else { g.next() })
                        .collect();
                    let xs = strided(&x, incx);
                    let mut ys = strided(&y0, incy);
                    let (ni, lda) = (n as i32, h.ld as i32);
                    unsafe {
                        dsymv_(
                            &c(u),
                            &ni,
                            &alpha,
                            h.d.as_ptr(),
                            &lda,
                            xs.as_ptr(),
                            &incx,
                            &beta,
                            ys.as_mut_ptr(),
                            &incy,
                        );
                    }
                    let y = unstrided(&ys, n, incy);
                    for i in 0..n {
                        let mut acc = 0.0;
                        for k in 0..n {
                            acc += s.at(i, k) * x[k];
                        }
                        let old = if beta == 0.0 { 0.0 } else { beta * y0[i] };
                        assert!((y[i] - (alpha * acc + old)).abs() < 1e-13);
                    }
                }
            }
        }
    }
}

fn check_triangle_update(out: &M, before: &M, want: &M, up: bool) {
    for i in 0..out.r {
        for j in 0..out.c {
            let inside = if up { i <= j } else { i >= j };
            if inside {
                assert!((out.at(i, j) - want.at(i, j)).abs() < 1e-12, "({i},{j})");
            } else {
                let (o, b) = (out.at(i, j), before.at(i, j));
                assert!(
                    o == b || (o.is_nan() && b.is_nan()),
                    "other triangle touched"
                );
            }
        }
    }
}

#[test]
fn dsyrk_every_uplo_trans() {
    let mut g = Lcg(4);
    for &u in b"UL" {
        for &t in b"NTC" {
            for &(n, k) in &[(4usize, 3usize), (1, 2), (5, 5), (3, 0)] {
                for &(alpha, beta) in &[(1.0, 0.0), (2.0, 1.0), (-0.5, 0.3)] {
                    let up = u == b'U';
                    let a = if t == b'N' {
                        M::rand(n, k, 1, &mut g)
                    } else {
                        M::rand(k, n, 2, &mut g)
                    };
                    let mut cm = M::rand(n, n, 1, &mut g);
                    if beta == 0.0 {
                        cm = half(&cm, !up); // our triangle NaN (must not be read)
                        for i in 0..n {
                            cm.set(i, i, f64::NAN);
                        }
                    }
                    let before = cm.clone();
                    let oa = op(&a, t);
                    let p = oa.mul(&oa.t());
                    let mut want = before.clone();
                    for i in 0..n {
                        for j in 0..n {
                            let old = if beta == 0.0 {
                                0.0
                            } else {
                                beta * before.at(i, j)
                            };
                            want.set(i, j, alpha * p.at(i, j) + old);
                        }
                    }
                    let (ni, ki, lda, ldc) = (n as i32, k as i32, a.ld as i32, cm.ld as i32);
                    unsafe {
                        dsyrk_(
                            &c(u),
                            &c(t),
                            &ni,
                            &ki,
                            &alpha,
                            a.d.as_ptr(),
                            &lda,
                            &beta,
                            cm.d.as_mut_ptr(),
                            &ldc,
                        );
                    }
                    check_triangle_update(&cm, &before, &want, up);
                }
            }
        }
    }
}

#[test]
fn dsyr2k_every_uplo_trans() {
    let mut g = Lcg(5);
    for &u in b"UL" {
        for &t in b"NT" {
            for &(n, k) in &[(4usize, 3usize), (1, 1), (6, 2)] {
                for &(alpha, beta) in &[(1.0, 0.0), (0.7, -1.0)] {
                    let up = u == b'U';
                    let (a, b) = if t == b'N' {
                        (M::rand(n, k, 1, &mut g), M::rand(n, k, 2, &mut g))
                    } else {
                        (M::rand(k, n, 0, &mut g), M::rand(k, n, 3, &mut g))
                    };
                    let mut cm = M::rand(n, n, 2, &mut g);
                    if beta == 0.0 {
                        cm = half(&cm, !up);
                        for i in 0..n {
                            cm.set(i, i, f64::NAN);
                        }
                    }
                    let before = cm.clone();
                    let (oa, ob) = (op(&a, t), op(&b, t));
                    let p1 = oa.mul(&ob.t());
                    let p2 = ob.mul(&oa.t());
                    let mut want = before.clone();
                    for i in 0..n {
                        for j in 0..n {
                            let old = if beta == 0.0 {
                                0.0
                            } else {
                                beta * before.at(i, j)
                            };
                            want.set(i, j, alpha * (p1.at(i, j) + p2.at(i, j)) + old);
                        }
                    }
                    let (ni, ki, lda, ldb, ldc) =
                        (n as i32, k as i32, a.ld as i32, b.ld as i32, cm.ld as i32);
                    unsafe {
                        dsyr2k_(
                            &c(u),
                            &c(t),
                            &ni,
                            &ki,
                            &alpha,
                            a.d.as_ptr(),
                            &lda,
                            b.d.as_ptr(),
                            &ldb,
                            &beta,
                            cm.d.as_mut_ptr(),
                            &ldc,
                        );
                    }
                    check_triangle_update(&cm, &before, &want, up);
                }
            }
        }
    }
}

#[test]
fn dpotrf_dpotrs_both_triangles() {
    let mut g = Lcg(6);
    for &u in b"UL" {
        let up = u == b'U';
        for &n in &[1usize, 2, 4, 9] {
            let s = M::spd(n, 2, &mut g);
            let mut f = half(&s, up);
            let before = f.clone();
            let (ni, lda) = (n as i32, f.ld as i32);
            let mut info = 99;
            unsafe { dpotrf_(&c(u), &ni, f.d.as_mut_ptr(), &lda, &mut info) };
            assert_eq!(info, 0);
            // factor in its triangle, other triangle untouched
            let mut tri = M::rand(n, n, 0, &mut g);
            for i in 0..n {
                for j in 0..n {
                    let inside = if up { i <= j } else { i >= j };
                    tri.set(i, j, if inside { f.at(i, j) } else { 0.0 });
                    if !inside {
                        assert!(f.at(i, j).is_nan() && before.at(i, j).is_nan());
                    }
                }
            }
            let rec = if up {
                tri.t().mul(&tri)
            } else {
                tri.mul(&tri.t())
            };
            assert!(
                maxdiff(
                    &rec,
                    &M {
                        ld: s.ld,
                        ..s.clone()
                    }
                ) < 1e-12 * n as f64 * n as f64
            );
            for i in 0..n {
                assert!(tri.at(i, i) > 0.0);
            }
            // solve with 3 right-hand sides, padded ldb
            let x = M::rand(n, 3, 0, &mut g);
            let bm = s.mul(&x);
            let mut bp = M::rand(n, 3, 2, &mut g);
            for i in 0..n {
                for j in 0..3 {
                    bp.set(i, j, bm.at(i, j));
                }
            }
            let (nr, ldb) = (3i32, bp.ld as i32);
            unsafe {
                dpotrs_(
                    &c(u),
                    &ni,
                    &nr,
                    f.d.as_ptr(),
                    &lda,
                    bp.d.as_mut_ptr(),
                    &ldb,
                    &mut info,
                )
            };
            assert_eq!(info, 0);
            assert!(
                maxdiff(
                    &bp,
                    &M {
                        ld: x.ld,
                        ..x.clone()
                    }
                ) < 1e-10
            );
        }
        // not positive definite at order 3
        let mut a = M::spd(4, 0, &mut g);
        a.set(2, 2, -50.0);
        let mut info = 0;
        let (ni, lda) = (4i32, 4i32);
        unsafe { dpotrf_(&c(u), &ni, a.d.as_mut_ptr(), &lda, &mut info) };
        assert_eq!(info, 3);
    }
    let mut info = 0;
    let mut a = [1.0];
    unsafe { dpotrf_(&c(b'X'), &1, a.as_mut_ptr(), &1, &mut info) };
    assert_eq!(info, -1);
    unsafe { dpotrf_(&c(b'U'), &2, a.as_mut_ptr(), &1, &mut info) };
    assert_eq!(info, -4);
}

#[test]
fn dgesv_solves_and_returns_lapack_pivots() {
    let mut g = Lcg(7);
    for &n in &[1usize, 3, 6, 10] {
        let a = M::rand(n, n, 3, &mut g);
        let x = M::rand(n, 2, 0, &mut g);
        let b = a.mul(&x);
        let mut f = a.clone();
        let mut bp = M::rand(n, 2, 1, &mut g);
        for i in 0..n {
            for j in 0..2 {
                bp.set(i, j, b.at(i, j));
            }
        }
        let mut ipiv = vec![0i32; n];
        let (ni, nr, lda, ldb) = (n as i32, 2i32, f.ld as i32, bp.ld as i32);
        let mut info = 9;
        unsafe {
            dgesv_(
                &ni,
                &nr,
                f.d.as_mut_ptr(),
                &lda,
                ipiv.as_mut_ptr(),
                bp.d.as_mut_ptr(),
                &ldb,
                &mut info,
            )
        };
        assert_eq!(info, 0);
        assert!(
            maxdiff(
                &bp,
                &M {
                    ld: x.ld,
                    ..x.clone()
                }
            ) < 1e-9
        );
        // A = P L U with P the product of the interchanges in ipiv
        let mut l = M::rand(n, n, 0, &mut g);
        let mut u = M::rand(n, n, 0, &mut g);
        for i in 0..n {
            for j in 0..n {
                l.set(
                    i,
                    j,
                    if i > j {
                        f.at(i, j)
                    } else if i == j {
                        1.0
                    } else {
                        0.0
                    },
                );
                u.set(i, j, if i <= j { f.at(i, j) } else { 0.0 });
                if i > j {
                    assert!(f.at(i, j).abs() <= 1.0 + 1e-15, "partial pivoting bounds L");
                }
            }
        }
        let mut pa = a.clone();
        for i in 0..n {
            let j = ipiv[i] as usize - 1;
            assert!(j >= i && j < n);
            for col in 0..n {
                let t = pa.at(i, col);
                pa.set(i, col, pa.at(j, col));
                pa.set(j, col, t);
            }
        }
        assert!(
            maxdiff(
                &l.mul(&u),
                &M {
                    ld: pa.ld,
                    ..pa.clone()
                }
            ) < 1e-12 * n as f64
        );
    }
    // exactly singular: zero column 2 → U(2,2) = 0 at the latest
    let mut a = M::rand(3, 3, 0, &mut g);
    for i in 0..3 {
        a.set(i, 1, 0.0);
    }
    let mut b = [1.0, 2.0, 3.0];
    let mut ipiv = [0i32; 3];
    let mut info = 0;
    unsafe {
        dgesv_(
            &3,
            &1,
            a.d.as_mut_ptr(),
            &3,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &3,
            &mut info,
        )
    };
    assert_eq!(info, 2);
}

#[test]
fn dsyevr_jobs_ranges_uplos() {
    let mut g = Lcg(8);
    for &jobz in b"NV" {
        for &range in b"AVI" {
            for &u in b"UL" {
                for &n in &[1usize, 4, 8] {
                    let s = M::sym(n, 1, &mut g);
                    let mut a = half(&s, u == b'U');
                    let mut w = vec![f64::NAN; n];
                    let mut z = vec![f64::NAN; (n + 1) * n];
                    let mut isuppz = vec![0i32; 2 * n];
                    let mut m = -1;
                    let mut info = 9;
                    let (ni, lda, ldz) = (n as i32, a.ld as i32, (n + 1) as i32);
                    let (vl, vu) = (-0.5, 0.8);
                    let (il, iu) = (1i32.min(n as i32), (n as i32 + 1) / 2);
                    let abstol = -1.0;
                    // workspace query
                    let mut wq = [0.0];
                    let mut iwq = [0i32];
                    unsafe {
                        dsyevr_(
                            &c(jobz),
                            &c(range),
                            &c(u),
                            &ni,
                            a.d.as_mut_ptr(),
                            &lda,
                            &vl,
                            &vu,
                            &il,
                            &iu,
                            &abstol,
                            &mut m,
                            w.as_mut_ptr(),
                            z.as_mut_ptr(),
                            &ldz,
                            isuppz.as_mut_ptr(),
                            wq.as_mut_ptr(),
                            &-1,
                            iwq.as_mut_ptr(),
                            &-1,
                            &mut info,
                        );
                    }
                    assert_eq!(info, 0);
                    assert_eq!(wq[0] as usize, (26 * n).max(1));
                    assert_eq!(iwq[0] as usize, (10 * n).max(1));
                    let mut work = vec![0.0; wq[0] as usize];
                    let mut iwork = vec![0i32; iwq[0] as usize];
                    let (lw, liw) = (work.len() as i32, iwork.len() as i32);
                    unsafe {
                        dsyevr_(
                            &c(jobz),
                            &c(range),
                            &c(u),
                            &ni,
                            a.d.as_mut_ptr(),
                            &lda,
                            &vl,
                            &vu,
                            &il,
                            &iu,
                            &abstol,
                            &mut m,
                            w.as_mut_ptr(),
                            z.as_mut_ptr(),
                            &ldz,
                            isuppz.as_mut_ptr(),
                            work.as_mut_ptr(),
                            &lw,
                            iwork.as_mut_ptr(),
                            &liw,
                            &mut info,
                        );
                    }
                    assert_eq!(info, 0);
                    // reference eigenvalues: Jacobi-free check via the full set
                    // computed with range A / jobz V on a fresh copy.
                    let m = m as usize;
                    match range {
                        b'A' => assert_eq!(m, n),
                        b'I' => assert_eq!(m, (iu - il + 1) as usize),
                        _ => {
                            for &x in &w[..m] {
                                assert!(x > vl && x <= vu);
                            }
                        }
                    }
                    for i in 1..m {
                        assert!(w[i - 1] <= w[i]);
                    }
                    // trace / eigenvalue sum check for the full set
                    if range == b'A' {
                        let tr: f64 = (0..n).map(|i| s.at(i, i)).sum();
                        let sum: f64 = w.iter().sum();
                        assert!((tr - sum).abs() < 1e-12 * n as f64);
                        let fro: f64 = (0..n)
                            .flat_map(|i| (0..n).map(move |j| (i, j)))
                            .map(|(i, j)| s.at(i, j).powi(2))
                            .sum();
                        let sq: f64 = w.iter().map(|x| x * x).sum();
                        assert!((fro - sq).abs() < 1e-11 * n as f64);
                    }
                    if jobz == b'V' {
                        let ld = n + 1;
                        for r in 0..m {
                            // A z = λ z and ‖z‖ = 1
                            let zr: Vec<f64> = (0..n).map(|i| z[i + r * ld]).collect();
                            let nrm: f64 = zr.iter().map(|x| x * x).sum::<f64>().sqrt();
                            assert!((nrm - 1.0).abs() < 1e-12);
                            for i in 0..n {
                                let az: f64 = (0..n).map(|k| s.at(i, k) * zr[k]).sum();
                                assert!((az - w[r] * zr[i]).abs() < 1e-11);
                            }
                            for q in 0..r {
                                let dot: f64 = (0..n).map(|i| z[i + q * ld] * zr[i]).sum();
                                assert!(dot.abs() < 1e-11);
                            }
                            assert!(isuppz[2 * r] >= 1 && isuppz[2 * r + 1] as usize <= n);
                            assert!(z[n + r * ld].is_nan(), "padding row written");
                        }
                    }
                }
            }
        }
    }
    // illegal arguments
    let mut a = [1.0];
    let (mut m, mut info) = (0, 0);
    let (mut w, mut z, mut is, mut wk, mut iw) = ([0.0], [0.0], [0i32; 2], [0.0; 26], [0i32; 10]);
    unsafe {
        dsyevr_(
            &c(b'V'),
            &c(b'V'),
            &c(b'U'),
            &1,
            a.as_mut_ptr(),
            &1,
            &1.0,
            &0.0,
            &1,
            &1,
            &0.0,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &1,
            is.as_mut_ptr(),
            wk.as_mut_ptr(),
            &26,
            iw.as_mut_ptr(),
            &10,
            &mut info,
        );
    }
    assert_eq!(info, -8);
    unsafe {
        dsyevr_(
            &c(b'V'),
            &c(b'A'),
            &c(b'U'),
            &1,
            a.as_mut_ptr(),
            &1,
            &0.0,
            &0.0,
            &0,
            &0,
            &0.0,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &1,
            is.as_mut_ptr(),
            wk.as_mut_ptr(),
            &2,
            iw.as_mut_ptr(),
            &10,
            &mut info,
        );
    }
    assert_eq!(info, -18);
}

fn check_svd(
    a: &M,
    s: &[f64],
    u: Option<(&[f64], usize, usize)>,
    vt: Option<(&[f64], usize, usize)>,
) {
    let (m, n) = (a.r, a.c);
    let mn = m.min(n);
    for i in 1..mn {
        assert!(s[i - 1] >= s[i] && s[i] >= 0.0);
    }
    let fro: f64 = (0..m)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| a.at(i, j).powi(2))
        .sum();
    let sq: f64 = s[..mn].iter().map(|x| x * x).sum();
    assert!((fro - sq).abs() < 1e-11 * fro.max(1.0));
    if let (Some((ud, ldu, ucols)), Some((vd, ldv, vrows))) = (u, vt) {
        // A = U[:, :mn] diag(s) Vt[:mn, :]
        for i in 0..m {
            for j in 0..n {
                let r: f64 = (0..mn)
                    .map(|k| ud[i + k * ldu] * s[k] * vd[k + j * ldv])
                    .sum();
                assert!((r - a.at(i, j)).abs() < 1e-11);
            }
        }
        for p in 0..ucols {
            for q in 0..ucols {
                let d: f64 = (0..m).map(|i| ud[i + p * ldu] * ud[i + q * ldu]).sum();
                assert!((d - if p == q { 1.0 } else { 0.0 }).abs() < 1e-11);
            }
        }
        for p in 0..vrows {
            for q in 0..vrows {
                let d: f64 = (0..n).map(|j| vd[p + j * ldv] * vd[q + j * ldv]).sum();
                assert!((d - if p == q { 1.0 } else { 0.0 }).abs() < 1e-11);
            }
        }
    }
}

#[test]
fn dgesdd_and_dgesvd_all_jobs_shapes() {
    let mut g = Lcg(9);
    for &(m, n) in &[(5usize, 3usize), (3, 5), (4, 4), (1, 3), (6, 1)] {
        let mn = m.min(n);
        for driver in 0..2 {
            for &job in b"NSA" {
                let a = M::rand(m, n, 2, &mut g);
                let mut f = a.clone();
                let ucols = match job {
                    b'A' => m,
                    b'S' => mn,
                    _ => 0,
                };
                let vrows = match job {
                    b'A' => n,
                    b'S' => mn,
                    _ => 0,
                };
                let ldu = m + 1;
                let ldv = vrows.max(1) + 2;
                let mut u = vec![f64::NAN; ldu * m.max(1)];
                let mut vt = vec![f64::NAN; ldv * n.max(1)];
                let mut s = vec![f64::NAN; mn];
                let mut iwork = vec![0i32; 8 * mn];
                let mut info = 9;
                let (mi, ni, lda, ldui, ldvi) =
                    (m as i32, n as i32, f.ld as i32, ldu as i32, ldv as i32);
                let mut q = [0.0];
                unsafe {
                    if driver == 0 {
                        dgesdd_(
                            &c(job),
                            &mi,
                            &ni,
                            f.d.as_mut_ptr(),
                            &lda,
                            s.as_mut_ptr(),
                            u.as_mut_ptr(),
                            &ldui,
                            vt.as_mut_ptr(),
                            &ldvi,
                            q.as_mut_ptr(),
                            &-1,
                            iwork.as_mut_ptr(),
                            &mut info,
                        );
                    } else {
                        dgesvd_(
                            &c(job),
                            &c(job),
                            &mi,
                            &ni,
                            f.d.as_mut_ptr(),
                            &lda,
                            s.as_mut_ptr(),
                            u.as_mut_ptr(),
                            &ldui,
                            vt.as_mut_ptr(),
                            &ldvi,
                            q.as_mut_ptr(),
                            &-1,
                            &mut info,
                        );
                    }
                }
                assert_eq!(info, 0);
                assert!(q[0] >= 1.0);
                let mut work = vec![0.0; q[0] as usize];
                let lw = work.len() as i32;
                unsafe {
                    if driver == 0 {
                        dgesdd_(
                            &c(job),
                            &mi,
                            &ni,
                            f.d.as_mut_ptr(),
                            &lda,
                            s.as_mut_ptr(),
                            u.as_mut_ptr(),
                            &ldui,
                            vt.as_mut_ptr(),
                            &ldvi,
                            work.as_mut_ptr(),
                            &lw,
                            iwork.as_mut_ptr(),
                            &mut info,
                        );
                    } else {
                        dgesvd_(
                            &c(job),
                            &c(job),
                            &mi,
                            &ni,
                            f.d.as_mut_ptr(),
                            &lda,
                            s.as_mut_ptr(),
                            u.as_mut_ptr(),
                            &ldui,
                            vt.as_mut_ptr(),
                            &ldvi,
                            work.as_mut_ptr(),
                            &lw,
                            &mut info,
                        );
                    }
                }
                assert_eq!(info, 0);
                if job == b'N' {
                    check_svd(&a, &s, None, None);
                    assert!(u.iter().all(|x| x.is_nan()) && vt.iter().all(|x| x.is_nan()));
                } else {
                    check_svd(&a, &s, Some((&u, ldu, ucols)), Some((&vt, ldv, vrows)));
                    for k in 0..ucols {
                        assert!(u[m + k * ldu].is_nan(), "U padding written");
                    }
                }
            }
        }
    }
    // mixed jobs of dgesvd: U only / Vt only
    let a = M::rand(4, 3, 0, &mut g);
    let mut f = a.clone();
    let (mut s, mut u, mut vt, mut w) = (
        vec![0.0; 3],
        vec![0.0; 16],
        vec![f64::NAN; 9],
        vec![0.0; 64],
    );
    let mut info = 0;
    unsafe {
        dgesvd_(
            &c(b'A'),
            &c(b'N'),
            &4,
            &3,
            f.d.as_mut_ptr(),
            &4,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &4,
            vt.as_mut_ptr(),
            &1,
            w.as_mut_ptr(),
            &64,
            &mut info,
        );
    }
    assert_eq!(info, 0);
    assert!(vt.iter().all(|x| x.is_nan()));
    // Uᵀ A has rows of norm s_k
    for k in 0..3 {
        let r: f64 = (0..3)
            .map(|j| {
                (0..4)
                    .map(|i| u[i + k * 4] * a.at(i, j))
                    .sum::<f64>()
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt();
        assert!((r - s[k]).abs() < 1e-12);
    }
    unsafe {
        dgesdd_(
            &c(b'O'),
            &4,
            &3,
            f.d.as_mut_ptr(),
            &4,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &4,
            vt.as_mut_ptr(),
            &3,
            w.as_mut_ptr(),
            &64,
            [0i32; 24].as_mut_ptr(),
            &mut info,
        );
    }
    assert_eq!(info, -1);
}
