//! Fortran-ABI BLAS/LAPACK symbols implemented in pure Rust on faer.
//!
//! # What it provides
//!
//! The double-precision subset of BLAS and LAPACK that clarabel's SDP support
//! (`clarabel/src/algebra/dense/blas/`) calls through the `blas-sys` /
//! `lapack-sys` declarations, with the same symbol names (trailing underscore,
//! every argument by pointer, no hidden string-length arguments) and the same
//! semantics as the reference implementation:
//!
//! | symbol | operation |
//! |---|---|
//! | [`dgemm_`] | C ← α op(A) op(B) + βC, op ∈ {N, T, C} |
//! | [`dgemv_`] | y ← α op(A) x + βy, any non-zero increments |
//! | [`dsymv_`] | y ← α A x + βy, A symmetric from one triangle |
//! | [`dsyrk_`] | C ← α op(A) op(A)ᵀ + βC, one triangle of C |
//! | [`dsyr2k_`] | C ← α(op(A) op(B)ᵀ + op(B) op(A)ᵀ) + βC, one triangle of C |
//! | [`dpotrf_`] | Cholesky A = LLᵀ or UᵀU |
//! | [`dpotrs_`] | solve with a Cholesky factor |
//! | [`dgesv_`] | LU with partial pivoting and solve, LAPACK `ipiv` |
//! | [`dsyevr_`] | symmetric eigendecomposition, range A / V / I |
//! | [`dgesdd_`] | SVD, jobz N / S / A |
//! | [`dgesvd_`] | SVD, jobu / jobvt N / S / A |
//!
//! (clarabel also declares the single-precision names for its `f32`
//! instantiation; binaries that solve in `f64` never reference them, and the
//! linker drops those code paths, so they are not provided.)
//!
//! ```
//! // C = A·B for 2×2 column-major matrices, through the Fortran-ABI symbol.
//! let (a, b) = ([1.0, 3.0, 2.0, 4.0], [5.0, 7.0, 6.0, 8.0]);
//! let mut c = [0.0; 4];
//! let (n, one, zero) = (2, 1.0, 0.0);
//! let t = b'N' as std::ffi::c_char;
//! unsafe {
//!     faer_lapack::dgemm_(&t, &t, &n, &n, &n, &one, a.as_ptr(), &n, b.as_ptr(), &n,
//!         &zero, c.as_mut_ptr(), &n);
//! }
//! assert_eq!(c, [19.0, 43.0, 22.0, 50.0]);
//! ```
//!
//! # Method
//!
//! Every matrix argument is viewed in place as a faer `MatRef`/`MatMut` with
//! row stride 1 and column stride `ld` (leading dimension), so strided
//! sub-matrices work as in LAPACK. Products go to `faer::linalg::matmul`,
//! triangular solves to `faer::linalg::triangular_solve`, LU to faer's
//! partial-pivoting kernel (run in place on the caller's storage), Cholesky,
//! the symmetric eigendecomposition and the SVD to faer's decompositions on a
//! copy of the referenced triangle/matrix. Everything runs sequentially
//! (`Par::Seq`): the matrices clarabel passes are the blocks of PSD cones, which
//! are small.
//!
//! # Numerical aspects
//!
//! The decompositions are faer's backward-stable algorithms; the eigenvalues of
//! [`dsyevr_`] are returned in ascending order and `abstol` is ignored (faer
//! always computes to full accuracy). Only the triangle named by `uplo` is read
//! and (for `?syrk`, `?syr2k`, `?potrf`) written, as LAPACK promises. When
//! `beta = 0` the output is not read, so it may hold NaN on entry.
//!
//! # Errors
//!
//! LAPACK routines report an illegal argument number `i` as `info = -i` and a
//! numerical failure as `info > 0` (`?potrf`: order of the first non-positive
//! leading minor; `?gesv`: index of the first exactly zero pivot; SVD and
//! eigen: non-convergence) exactly like the reference. Workspace queries
//! (`lwork = -1`, `liwork = -1`) return the reference implementation's
//! documented minimum sizes in `work[0]` / `iwork[0]`; the workspace itself is
//! not used. BLAS routines have no error argument: where the reference BLAS
//! would call `xerbla`, these return without touching any output.
//!
//! # References
//!
//! E. Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999 (argument
//! conventions); the reference BLAS (netlib) for the level-2/3 semantics.

#![deny(missing_docs)]
#![allow(clippy::missing_safety_doc)]

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_unit_lower_triangular_in_place,
    solve_upper_triangular_in_place,
};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use std::ffi::{c_char, c_int};
use std::ptr::NonNull;

// ---------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------

/// Reads a Fortran character argument, upper-cased.
///
/// SAFETY: `p` must point to a readable byte (all callers receive it from the
/// Fortran-ABI caller, which passes the address of a character).
unsafe fn ch(p: *const c_char) -> u8 {
    // SAFETY: see the function contract.
    unsafe { (*p as u8).to_ascii_uppercase() }
}

/// Reads an integer argument passed by reference.
///
/// SAFETY: `p` must point to a readable `c_int`.
unsafe fn int(p: *const c_int) -> i64 {
    // SAFETY: see the function contract.
    unsafe { *p as i64 }
}

/// Reads a double argument passed by reference.
///
/// SAFETY: `p` must point to a readable `f64`.
unsafe fn dbl(p: *const f64) -> f64 {
    // SAFETY: see the function contract.
    unsafe { *p }
}

/// Column-major view of an `nrows × ncols` matrix with leading dimension `ld`.
///
/// SAFETY: when both dimensions are positive, `p` must point to
/// `ld·(ncols − 1) + nrows` readable doubles that stay valid and unmodified for
/// `'a`, and `ld ≥ nrows`. When a dimension is zero nothing is read and `p`
/// may be anything (including null).
unsafe fn view<'a>(p: *const f64, nrows: usize, ncols: usize, ld: usize) -> MatRef<'a, f64> {
    let p = if nrows == 0 || ncols == 0 || p.is_null() {
        NonNull::<f64>::dangling().as_ptr() as *const f64
    } else {
        p
    };
    // SAFETY: by the function contract every (i, j) with i < nrows, j < ncols
    // addresses p + i + j·ld inside the caller's array.
    unsafe { MatRef::from_raw_parts(p, nrows, ncols, 1, ld as isize) }
}

/// Mutable column-major view; see [`view`].
///
/// SAFETY: as for [`view`], and the memory must be writable and not aliased by
/// any other live reference for `'a`.
unsafe fn view_mut<'a>(p: *mut f64, nrows: usize, ncols: usize, ld: usize) -> MatMut<'a, f64> {
    let p = if nrows == 0 || ncols == 0 || p.is_null() {
        NonNull::<f64>::dangling().as_ptr()
    } else {
        p
    };
    // SAFETY: see the function contract.
    unsafe { MatMut::from_raw_parts_mut(p, nrows, ncols, 1, ld as isize) }
}

/// View of a BLAS vector of `len` elements with increment `inc` (≠ 0) as an
/// `len × 1` matrix. A negative increment walks the array backwards, as the
/// reference BLAS does: element `i` is at `p + (len − 1 − i)·|inc|`.
///
/// SAFETY: `p` must point to `1 + (len − 1)·|inc|` readable doubles valid for
/// `'a` (nothing is read when `len = 0`).
unsafe fn vec_view<'a>(p: *const f64, len: usize, inc: isize) -> MatRef<'a, f64> {
    if len == 0 || p.is_null() {
        // SAFETY: an empty view never dereferences its pointer.
        return unsafe { view(p, 0, 1, 1) };
    }
    // SAFETY: the start offset (len − 1)·|inc| is inside the caller's array by
    // the contract, and so is every start + i·inc for i < len.
    unsafe {
        let start = if inc < 0 {
            p.offset((len as isize - 1) * -inc)
        } else {
            p
        };
        MatRef::from_raw_parts(start, len, 1, inc, len as isize)
    }
}

/// Mutable vector view; see [`vec_view`].
///
/// SAFETY: as for [`vec_view`], writable and unaliased.
unsafe fn vec_view_mut<'a>(p: *mut f64, len: usize, inc: isize) -> MatMut<'a, f64> {
    if len == 0 || p.is_null() {
        // SAFETY: an empty view never dereferences its pointer.
        return unsafe { view_mut(p, 0, 1, 1) };
    }
    // SAFETY: see `vec_view`.
    unsafe {
        let start = if inc < 0 {
            p.offset((len as isize - 1) * -inc)
        } else {
            p
        };
        MatMut::from_raw_parts_mut(start, len, 1, inc, len as isize)
    }
}

/// `y ← β·y`, with `β = 0` writing zeros without reading (BLAS semantics).
fn scale(mut y: MatMut<'_, f64>, beta: f64) {
    if beta == 1.0 {
        return;
    }
    for j in 0..y.ncols() {
        for i in 0..y.nrows() {
            let v = if beta == 0.0 { 0.0 } else { beta * y[(i, j)] };
            y[(i, j)] = v;
        }
    }
}

/// Whether `(i, j)` lies in the triangle `uplo` (diagonal included).
fn in_triangle(upper: bool, i: usize, j: usize) -> bool {
    if upper {
        i <= j
    } else {
        i >= j
    }
}

/// `y ← tmp + β·y` on the triangle `uplo` only.
fn axpby_triangle(mut y: MatMut<'_, f64>, tmp: MatRef<'_, f64>, beta: f64, upper: bool) {
    let n = y.nrows();
    for j in 0..n {
        for i in 0..n {
            if in_triangle(upper, i, j) {
                let v = if beta == 0.0 {
                    tmp[(i, j)]
                } else {
                    tmp[(i, j)] + beta * y[(i, j)]
                };
                y[(i, j)] = v;
            }
        }
    }
}

/// Full symmetric matrix from the triangle `uplo` of `a`.
fn symmetric_from_triangle(a: MatRef<'_, f64>, upper: bool) -> Mat<f64> {
    let n = a.nrows();
    Mat::from_fn(n, n, |i, j| {
        let (r, c) = if in_triangle(upper, i, j) {
            (i, j)
        } else {
            (j, i)
        };
        a[(r, c)]
    })
}

/// Parses a transpose argument: `Some(false)` for N, `Some(true)` for T or C.
fn trans_flag(c: u8) -> Option<bool> {
    match c {
        b'N' => Some(false),
        b'T' | b'C' => Some(true),
        _ => None,
    }
}

/// Parses `uplo`: `Some(true)` for U, `Some(false)` for L.
fn uplo_flag(c: u8) -> Option<bool> {
    match c {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// Converts a dimension that has been checked to be non-negative.
fn us(x: i64) -> usize {
    x.max(0) as usize
}

/// Writes a workspace size into `work[0]` (as LAPACK returns it, a double).
///
/// SAFETY: `work` must point to at least one writable double.
unsafe fn set_work(work: *mut f64, size: usize) {
    if !work.is_null() {
        // SAFETY: see the function contract.
        unsafe { *work = size as f64 };
    }
}

// ---------------------------------------------------------------------------
// BLAS level 2 and 3
// ---------------------------------------------------------------------------

/// `dgemm`: C ← α·op(A)·op(B) + β·C, with op(X) = X (`'N'`) or Xᵀ (`'T'`, `'C'`).
///
/// C is m×n (leading dimension `ldc`), op(A) m×k, op(B) k×n.
///
/// # Safety
/// Every pointer must be valid for the Fortran argument it stands for: the
/// arrays must hold the elements addressed by the dimensions and leading
/// dimensions, C must not overlap A or B.
#[no_mangle]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (ta, tb, m, n, k, alpha, lda, ldb, beta, ldc) = unsafe {
        (
            trans_flag(ch(transa)),
            trans_flag(ch(transb)),
            int(m),
            int(n),
            int(k),
            dbl(alpha),
            int(lda),
            int(ldb),
            dbl(beta),
            int(ldc),
        )
    };
    let (Some(ta), Some(tb)) = (ta, tb) else {
        return;
    };
    let (rows_a, rows_b) = (if ta { k } else { m }, if tb { n } else { k });
    if m < 0 || n < 0 || k < 0 || lda < rows_a.max(1) || ldb < rows_b.max(1) || ldc < m.max(1) {
        return;
    }
    let (m, n, k) = (us(m), us(n), us(k));
    // SAFETY: C is m×n with leading dimension ldc ≥ m (checked above).
    let cv = unsafe { view_mut(c, m, n, us(ldc)) };
    if m == 0 || n == 0 {
        return;
    }
    if alpha == 0.0 || k == 0 {
        scale(cv, beta);
        return;
    }
    // SAFETY: A is stored rows_a × cols_a with lda ≥ rows_a, B likewise.
    let (av, bv) = unsafe {
        (
            if ta {
                view(a, k, m, us(lda)).transpose()
            } else {
                view(a, m, k, us(lda))
            },
            if tb {
                view(b, n, k, us(ldb)).transpose()
            } else {
                view(b, k, n, us(ldb))
            },
        )
    };
    if beta == 0.0 {
        matmul(cv, Accum::Replace, av, bv, alpha, Par::Seq);
    } else {
        let mut cv = cv;
        scale(cv.rb_mut(), beta);
        matmul(cv, Accum::Add, av, bv, alpha, Par::Seq);
    }
}

/// `dgemv`: y ← α·op(A)·x + β·y for an m×n matrix A.
///
/// # Safety
/// As for [`dgemm_`]; `x` and `y` must hold the elements addressed by their
/// lengths and increments, y must not overlap A or x.
#[no_mangle]
pub unsafe extern "C" fn dgemv_(
    trans: *const c_char,
    m: *const c_int,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (t, m, n, alpha, lda, incx, beta, incy) = unsafe {
        (
            trans_flag(ch(trans)),
            int(m),
            int(n),
            dbl(alpha),
            int(lda),
            int(incx),
            dbl(beta),
            int(incy),
        )
    };
    let Some(t) = t else { return };
    if m < 0 || n < 0 || lda < m.max(1) || incx == 0 || incy == 0 {
        return;
    }
    let (m, n) = (us(m), us(n));
    let (lx, ly) = if t { (m, n) } else { (n, m) };
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: y holds ly elements with increment incy.
    let mut yv = unsafe { vec_view_mut(y, ly, incy as isize) };
    scale(yv.rb_mut(), beta);
    if alpha == 0.0 {
        return;
    }
    // SAFETY: A is m×n with lda ≥ m; x holds lx elements with increment incx.
    let (av, xv) = unsafe { (view(a, m, n, us(lda)), vec_view(x, lx, incx as isize)) };
    let av = if t { av.transpose() } else { av };
    matmul(yv, Accum::Add, av, xv, alpha, Par::Seq);
}

/// `dsymv`: y ← α·A·x + β·y, A symmetric n×n given by its triangle `uplo`.
///
/// # Safety
/// As for [`dgemv_`].
#[no_mangle]
pub unsafe extern "C" fn dsymv_(
    uplo: *const c_char,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (up, n, alpha, lda, incx, beta, incy) = unsafe {
        (
            uplo_flag(ch(uplo)),
            int(n),
            dbl(alpha),
            int(lda),
            int(incx),
            dbl(beta),
            int(incy),
        )
    };
    let Some(up) = up else { return };
    if n < 0 || lda < n.max(1) || incx == 0 || incy == 0 {
        return;
    }
    let n = us(n);
    if n == 0 {
        return;
    }
    // SAFETY: y holds n elements with increment incy.
    let mut yv = unsafe { vec_view_mut(y, n, incy as isize) };
    scale(yv.rb_mut(), beta);
    if alpha == 0.0 {
        return;
    }
    // SAFETY: A is n×n with lda ≥ n (only the triangle is read); x holds n
    // elements with increment incx.
    let (av, xv) = unsafe { (view(a, n, n, us(lda)), vec_view(x, n, incx as isize)) };
    let full = symmetric_from_triangle(av, up);
    matmul(yv, Accum::Add, full.as_ref(), xv, alpha, Par::Seq);
}

/// `dsyrk`: C ← α·op(A)·op(A)ᵀ + β·C on the triangle `uplo` of the n×n C;
/// op(A) = A (n×k, `'N'`) or Aᵀ (A k×n, `'T'`/`'C'`).
///
/// # Safety
/// As for [`dgemm_`].
#[no_mangle]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (up, t, n, k, alpha, lda, beta, ldc) = unsafe {
        (
            uplo_flag(ch(uplo)),
            trans_flag(ch(trans)),
            int(n),
            int(k),
            dbl(alpha),
            int(lda),
            dbl(beta),
            int(ldc),
        )
    };
    let (Some(up), Some(t)) = (up, t) else {
        return;
    };
    let rows_a = if t { k } else { n };
    if n < 0 || k < 0 || lda < rows_a.max(1) || ldc < n.max(1) {
        return;
    }
    let (n, k) = (us(n), us(k));
    if n == 0 {
        return;
    }
    // SAFETY: C is n×n with ldc ≥ n.
    let cv = unsafe { view_mut(c, n, n, us(ldc)) };
    let mut tmp = Mat::<f64>::zeros(n, n);
    if alpha != 0.0 && k > 0 {
        // SAFETY: A is rows_a × cols_a with lda ≥ rows_a.
        let av = unsafe {
            if t {
                view(a, k, n, us(lda)).transpose()
            } else {
                view(a, n, k, us(lda))
            }
        };
        matmul(
            tmp.as_mut(),
            Accum::Replace,
            av,
            av.transpose(),
            alpha,
            Par::Seq,
        );
    }
    axpby_triangle(cv, tmp.as_ref(), beta, up);
}

/// `dsyr2k`: C ← α·(op(A)·op(B)ᵀ + op(B)·op(A)ᵀ) + β·C on the triangle `uplo`
/// of the n×n C; op(X) = X (n×k, `'N'`) or Xᵀ (X k×n, `'T'`/`'C'`).
///
/// # Safety
/// As for [`dgemm_`].
#[no_mangle]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (up, t, n, k, alpha, lda, ldb, beta, ldc) = unsafe {
        (
            uplo_flag(ch(uplo)),
            trans_flag(ch(trans)),
            int(n),
            int(k),
            dbl(alpha),
            int(lda),
            int(ldb),
            dbl(beta),
            int(ldc),
        )
    };
    let (Some(up), Some(t)) = (up, t) else {
        return;
    };
    let rows = if t { k } else { n };
    if n < 0 || k < 0 || lda < rows.max(1) || ldb < rows.max(1) || ldc < n.max(1) {
        return;
    }
    let (n, k) = (us(n), us(k));
    if n == 0 {
        return;
    }
    // SAFETY: C is n×n with ldc ≥ n.
    let cv = unsafe { view_mut(c, n, n, us(ldc)) };
    let mut tmp = Mat::<f64>::zeros(n, n);
    if alpha != 0.0 && k > 0 {
        // SAFETY: A and B are rows × cols with leading dimensions ≥ rows.
        let (av, bv) = unsafe {
            if t {
                (
                    view(a, k, n, us(lda)).transpose(),
                    view(b, k, n, us(ldb)).transpose(),
                )
            } else {
                (view(a, n, k, us(lda)), view(b, n, k, us(ldb)))
            }
        };
        matmul(
            tmp.as_mut(),
            Accum::Replace,
            av,
            bv.transpose(),
            alpha,
            Par::Seq,
        );
        matmul(
            tmp.as_mut(),
            Accum::Add,
            bv,
            av.transpose(),
            alpha,
            Par::Seq,
        );
    }
    axpby_triangle(cv, tmp.as_ref(), beta, up);
}

// ---------------------------------------------------------------------------
// LAPACK
// ---------------------------------------------------------------------------

/// `dpotrf`: Cholesky factorisation of the symmetric positive definite n×n A,
/// A = UᵀU (`uplo = 'U'`, U in the upper triangle) or A = LLᵀ (`'L'`). Only the
/// named triangle is read and overwritten. `info = i > 0`: the leading minor of
/// order i is not positive definite (A is then left unchanged).
///
/// # Safety
/// As for [`dgemm_`]; `info` must be writable.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (up, n, lda) = unsafe { (uplo_flag(ch(uplo)), int(n), int(lda)) };
    let code = (|| {
        let Some(up) = up else { return -1 };
        if n < 0 {
            return -2;
        }
        if lda < n.max(1) {
            return -4;
        }
        let n = us(n);
        if n == 0 {
            return 0;
        }
        // SAFETY: A is n×n with lda ≥ n.
        let mut av = unsafe { view_mut(a, n, n, us(lda)) };
        // Work on the lower triangle of a copy: for 'U' that is the transpose
        // of the stored upper triangle (A symmetric), and L = Uᵀ.
        let mut l = Mat::from_fn(n, n, |i, j| {
            if i >= j {
                if up {
                    av[(j, i)]
                } else {
                    av[(i, j)]
                }
            } else {
                0.0
            }
        });
        match cholesky_lower(l.as_mut()) {
            Ok(()) => {
                for j in 0..n {
                    for i in j..n {
                        if up {
                            av[(j, i)] = l[(i, j)];
                        } else {
                            av[(i, j)] = l[(i, j)];
                        }
                    }
                }
                0
            }
            Err(order) => order as c_int,
        }
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}

/// In-place Cholesky of the lower triangle of `l`; `Err(order)` (1-based) of
/// the first non-positive leading minor.
fn cholesky_lower(l: MatMut<'_, f64>) -> Result<(), usize> {
    use faer::linalg::cholesky::llt::factor::{
        cholesky_in_place, cholesky_in_place_scratch, LltError,
    };
    let n = l.nrows();
    let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    let stack = MemStack::new(&mut mem);
    match cholesky_in_place(l, Default::default(), Par::Seq, stack, Default::default()) {
        Ok(_) => Ok(()),
        Err(LltError::NonPositivePivot { index }) => Err(index + 1),
    }
}

/// `dpotrs`: solves A·X = B with the Cholesky factor computed by [`dpotrf_`]
/// (same `uplo`); B (n×nrhs) is overwritten by X.
///
/// # Safety
/// As for [`dgemm_`]; `info` must be writable.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (up, n, nrhs, lda, ldb) =
        unsafe { (uplo_flag(ch(uplo)), int(n), int(nrhs), int(lda), int(ldb)) };
    let code = (|| {
        let Some(up) = up else { return -1 };
        if n < 0 {
            return -2;
        }
        if nrhs < 0 {
            return -3;
        }
        if lda < n.max(1) {
            return -5;
        }
        if ldb < n.max(1) {
            return -7;
        }
        let (n, nrhs) = (us(n), us(nrhs));
        if n == 0 || nrhs == 0 {
            return 0;
        }
        // SAFETY: A is n×n with lda ≥ n, B is n×nrhs with ldb ≥ n, distinct.
        let (av, mut bv) = unsafe { (view(a, n, n, us(lda)), view_mut(b, n, nrhs, us(ldb))) };
        // Copy the factor's triangle into a clean lower-triangular L (L = Uᵀ
        // for 'U'), so the other triangle is never read.
        let l = Mat::from_fn(n, n, |i, j| {
            if i >= j {
                if up {
                    av[(j, i)]
                } else {
                    av[(i, j)]
                }
            } else {
                0.0
            }
        });
        solve_lower_triangular_in_place(l.as_ref(), bv.rb_mut(), Par::Seq);
        solve_upper_triangular_in_place(l.as_ref().transpose(), bv, Par::Seq);
        0
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}

/// `dgesv`: solves A·X = B by LU factorisation with partial pivoting,
/// A = P·L·U. On exit A holds L (unit diagonal, not stored) and U, `ipiv[i]`
/// (1-based) the row interchanged with row i, B the solution. `info = i > 0`:
/// U(i, i) is exactly zero, no solution computed.
///
/// # Safety
/// As for [`dgemm_`]; `ipiv` must hold n writable integers, `info` writable.
#[no_mangle]
pub unsafe extern "C" fn dgesv_(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (n, nrhs, lda, ldb) = unsafe { (int(n), int(nrhs), int(lda), int(ldb)) };
    let code = (|| {
        if n < 0 {
            return -1;
        }
        if nrhs < 0 {
            return -2;
        }
        if lda < n.max(1) {
            return -4;
        }
        if ldb < n.max(1) {
            return -7;
        }
        let (n, nrhs) = (us(n), us(nrhs));
        if n == 0 {
            return 0;
        }
        // SAFETY: A is n×n (lda ≥ n), B n×nrhs (ldb ≥ n), ipiv n integers; the
        // three arrays are distinct by the LAPACK contract.
        let (mut av, mut bv, piv) = unsafe {
            (
                view_mut(a, n, n, us(lda)),
                view_mut(b, n, nrhs, us(ldb)),
                std::slice::from_raw_parts_mut(ipiv, n),
            )
        };
        let mut fwd = vec![0usize; n];
        let mut inv = vec![0usize; n];
        let mut mem = MemBuffer::new(lu_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
            Default::default(),
        ));
        let stack = MemStack::new(&mut mem);
        let _ = lu_in_place(
            av.rb_mut(),
            &mut fwd,
            &mut inv,
            Par::Seq,
            stack,
            Default::default(),
        );
        // Express the permutation as LAPACK's sequence of row interchanges:
        // after step i, position i holds original row fwd[i].
        let mut cur: Vec<usize> = (0..n).collect();
        let mut pos: Vec<usize> = (0..n).collect();
        for i in 0..n {
            let j = pos[fwd[i]];
            piv[i] = (j + 1) as c_int;
            let (ri, rj) = (cur[i], cur[j]);
            cur.swap(i, j);
            pos[ri] = j;
            pos[rj] = i;
        }
        if let Some(i) = (0..n).find(|&i| av[(i, i)] == 0.0) {
            return (i + 1) as c_int;
        }
        for i in 0..n {
            let j = piv[i] as usize - 1;
            if j != i {
                for c in 0..nrhs {
                    let t = bv[(i, c)];
                    bv[(i, c)] = bv[(j, c)];
                    bv[(j, c)] = t;
                }
            }
        }
        solve_unit_lower_triangular_in_place(av.rb(), bv.rb_mut(), Par::Seq);
        solve_upper_triangular_in_place(av.rb(), bv, Par::Seq);
        0
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}

/// `dsyevr`: eigenvalues (ascending) and optionally eigenvectors of the
/// symmetric n×n A given by its triangle `uplo`.
///
/// `jobz`: `'N'` values only, `'V'` values and vectors (Z n×m, `isuppz` the
/// 1-based first/last non-zero row of each vector). `range`: `'A'` all, `'V'`
/// those in the half-open interval (vl, vu], `'I'` the il-th to iu-th (1-based).
/// `m` returns how many were found. `abstol` is ignored. A is destroyed.
/// `lwork = -1` or `liwork = -1` is a workspace query (26n doubles, 10n ints).
///
/// # Safety
/// As for [`dgemm_`]; `w` must hold n doubles, `z` (if `jobz = 'V'`) ldz·m
/// doubles, `isuppz` 2·max(1, m) integers, `work` / `iwork` at least one element.
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    _abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (jobz, range, up, n, lda, ldz, lwork, liwork) = unsafe {
        (
            ch(jobz),
            ch(range),
            uplo_flag(ch(uplo)),
            int(n),
            int(lda),
            int(ldz),
            int(lwork),
            int(liwork),
        )
    };
    let code = (|| {
        let wantz = match jobz {
            b'V' => true,
            b'N' => false,
            _ => return -1,
        };
        if !matches!(range, b'A' | b'V' | b'I') {
            return -2;
        }
        let Some(up) = up else { return -3 };
        if n < 0 {
            return -4;
        }
        if lda < n.max(1) {
            return -6;
        }
        // SAFETY: vl, vu, il, iu are readable by the function contract.
        let (vl, vu, il, iu) = unsafe { (dbl(vl), dbl(vu), int(il), int(iu)) };
        if range == b'V' && n > 0 && vu <= vl {
            return -8;
        }
        if range == b'I' {
            if il < 1 || il > n.max(1) {
                return -9;
            }
            if iu < n.min(il) || iu > n {
                return -10;
            }
        }
        if ldz < 1 || (wantz && ldz < n) {
            return -15;
        }
        let (minw, miniw) = ((26 * n).max(1), (10 * n).max(1));
        if lwork == -1 || liwork == -1 {
            // SAFETY: work and iwork have at least one element.
            unsafe {
                set_work(work, us(minw));
                if !iwork.is_null() {
                    *iwork = miniw as c_int;
                }
            }
            return 0;
        }
        if lwork < minw {
            return -18;
        }
        if liwork < miniw {
            return -20;
        }
        let n = us(n);
        if n == 0 {
            // SAFETY: m is writable.
            unsafe { *m = 0 };
            return 0;
        }
        // SAFETY: A is n×n with lda ≥ n.
        let av = unsafe { view(a, n, n, us(lda)) };
        let full = symmetric_from_triangle(av, up);
        let (vals, vecs) = if wantz {
            match full.as_ref().self_adjoint_eigen(Side::Lower) {
                Ok(e) => {
                    let s = e.S().column_vector();
                    let vals: Vec<f64> = (0..n).map(|i| s[i]).collect();
                    (vals, Some(e.U().to_owned()))
                }
                Err(_) => return 1,
            }
        } else {
            match full.as_ref().self_adjoint_eigenvalues(Side::Lower) {
                Ok(v) => (v, None),
                Err(_) => return 1,
            }
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&p, &q| vals[p].total_cmp(&vals[q]));
        let selected: Vec<usize> = match range {
            b'A' => order,
            b'V' => order
                .into_iter()
                .filter(|&p| vals[p] > vl && vals[p] <= vu)
                .collect(),
            _ => order[us(il - 1)..us(iu)].to_vec(),
        };
        let cnt = selected.len();
        // SAFETY: m is writable, w holds n ≥ cnt doubles.
        unsafe {
            *m = cnt as c_int;
            for (r, &p) in selected.iter().enumerate() {
                *w.add(r) = vals[p];
            }
        }
        if let Some(u) = vecs {
            // SAFETY: Z is n×cnt with ldz ≥ n; isuppz holds 2·cnt integers.
            let mut zv = unsafe { view_mut(z, n, cnt, us(ldz)) };
            for (r, &p) in selected.iter().enumerate() {
                let mut first = n;
                let mut last = 0;
                for i in 0..n {
                    let v = u[(i, p)];
                    zv[(i, r)] = v;
                    if v != 0.0 {
                        first = first.min(i);
                        last = i;
                    }
                }
                if first == n {
                    first = 0;
                }
                if !isuppz.is_null() {
                    // SAFETY: see above.
                    unsafe {
                        *isuppz.add(2 * r) = (first + 1) as c_int;
                        *isuppz.add(2 * r + 1) = (last + 1) as c_int;
                    }
                }
            }
        }
        0
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}

/// Which singular vectors an SVD driver must produce.
#[derive(Clone, Copy, PartialEq, Eq)]
enum VecJob {
    None,
    Thin,
    All,
}

fn vec_job(c: u8) -> Option<VecJob> {
    match c {
        b'N' => Some(VecJob::None),
        b'S' => Some(VecJob::Thin),
        b'A' => Some(VecJob::All),
        _ => None,
    }
}

/// Shared SVD kernel: A (m×n) = U·diag(s)·Vᵀ, s descending. Writes s, and U
/// (m×m or m×min) and Vᵀ (n×n or min×n) as the jobs ask. Returns LAPACK `info`.
///
/// SAFETY: pointers as for the drivers below, dimensions checked by the caller.
unsafe fn svd_kernel(
    m: usize,
    n: usize,
    a: *const f64,
    lda: usize,
    s: *mut f64,
    ju: VecJob,
    u: *mut f64,
    ldu: usize,
    jv: VecJob,
    vt: *mut f64,
    ldvt: usize,
) -> c_int {
    let mn = m.min(n);
    if mn == 0 {
        return 0;
    }
    // SAFETY: A is m×n with lda ≥ m.
    let av = unsafe { view(a, m, n, lda) };
    let need_vectors = ju != VecJob::None || jv != VecJob::None;
    if !need_vectors {
        let Ok(sv) = av.singular_values() else {
            return 1;
        };
        let mut sv = sv;
        sv.sort_by(|p, q| q.total_cmp(p));
        for (i, &x) in sv.iter().enumerate().take(mn) {
            // SAFETY: s holds min(m, n) doubles.
            unsafe { *s.add(i) = x };
        }
        return 0;
    }
    let full = ju == VecJob::All || jv == VecJob::All;
    let dec = if full { av.svd() } else { av.thin_svd() };
    let Ok(dec) = dec else { return 1 };
    let sd = dec.S().column_vector();
    let mut order: Vec<usize> = (0..mn).collect();
    order.sort_by(|&p, &q| sd[q].total_cmp(&sd[p]));
    let (uf, vf) = (dec.U(), dec.V());
    for (r, &p) in order.iter().enumerate() {
        // SAFETY: s holds min(m, n) doubles.
        unsafe { *s.add(r) = sd[p] };
    }
    // Column k of U / V: the sorted singular triplets first, then (full SVD)
    // the remaining basis columns of the orthogonal complement.
    let col_map = |k: usize| if k < mn { order[k] } else { k };
    match ju {
        VecJob::None => {}
        VecJob::Thin | VecJob::All => {
            let cols = if ju == VecJob::All { m } else { mn };
            // SAFETY: U is m×cols with ldu ≥ m.
            let mut uv = unsafe { view_mut(u, m, cols, ldu) };
            for k in 0..cols {
                let src = col_map(k);
                for i in 0..m {
                    uv[(i, k)] = uf[(i, src)];
                }
            }
        }
    }
    match jv {
        VecJob::None => {}
        VecJob::Thin | VecJob::All => {
            let rows = if jv == VecJob::All { n } else { mn };
            // SAFETY: Vᵀ is rows×n with ldvt ≥ rows.
            let mut vv = unsafe { view_mut(vt, rows, n, ldvt) };
            for k in 0..rows {
                let src = col_map(k);
                for j in 0..n {
                    vv[(k, j)] = vf[(j, src)];
                }
            }
        }
    }
    0
}

/// `dgesdd`: singular value decomposition A = U·Σ·Vᵀ of the m×n A (the
/// divide-and-conquer driver's interface). `jobz`: `'N'` values only, `'S'`
/// the first min(m, n) columns of U and rows of Vᵀ, `'A'` all of U (m×m) and
/// Vᵀ (n×n). (`'O'`, overwriting A, is not supported: `info = -1`.) A is
/// destroyed. `lwork = -1` is a workspace query; `iwork` is not used.
///
/// # Safety
/// As for [`dgemm_`]; `s` must hold min(m, n) doubles, U / Vᵀ the elements the
/// job addresses, `work` at least one double, `info` writable.
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    _iwork: *mut c_int,
    info: *mut c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (job, m, n, lda, ldu, ldvt, lwork) = unsafe {
        (
            vec_job(ch(jobz)),
            int(m),
            int(n),
            int(lda),
            int(ldu),
            int(ldvt),
            int(lwork),
        )
    };
    let code = (|| {
        let Some(job) = job else { return -1 };
        if m < 0 {
            return -2;
        }
        if n < 0 {
            return -3;
        }
        if lda < m.max(1) {
            return -5;
        }
        let (mn, mx) = (m.min(n), m.max(n));
        if ldu < 1 || (job != VecJob::None && ldu < m) {
            return -8;
        }
        let vt_rows = match job {
            VecJob::All => n,
            VecJob::Thin => mn,
            VecJob::None => 0,
        };
        if ldvt < 1 || ldvt < vt_rows {
            return -10;
        }
        let minw = match job {
            VecJob::None => 3 * mn + mx.max(7 * mn),
            VecJob::Thin => 4 * mn * mn + 7 * mn,
            VecJob::All => 4 * mn * mn + 6 * mn + mx,
        }
        .max(1);
        if lwork == -1 {
            // SAFETY: work has at least one element.
            unsafe { set_work(work, us(minw)) };
            return 0;
        }
        if lwork < minw {
            return -12;
        }
        // SAFETY: dimensions checked above; pointers per the contract.
        unsafe {
            svd_kernel(
                us(m),
                us(n),
                a,
                us(lda),
                s,
                job,
                u,
                us(ldu),
                job,
                vt,
                us(ldvt),
            )
        }
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}

/// `dgesvd`: singular value decomposition A = U·Σ·Vᵀ of the m×n A (the QR
/// driver's interface). `jobu` / `jobvt`: `'N'`, `'S'` (min(m, n) vectors) or
/// `'A'` (all); `'O'` (overwrite A) is not supported (`info = -1` / `-2`). A is
/// destroyed. `lwork = -1` is a workspace query.
///
/// # Safety
/// As for [`dgesdd_`].
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    // SAFETY: scalar arguments are valid pointers by the function contract.
    let (ju, jv, m, n, lda, ldu, ldvt, lwork) = unsafe {
        (
            vec_job(ch(jobu)),
            vec_job(ch(jobvt)),
            int(m),
            int(n),
            int(lda),
            int(ldu),
            int(ldvt),
            int(lwork),
        )
    };
    let code = (|| {
        let Some(ju) = ju else { return -1 };
        let Some(jv) = jv else { return -2 };
        if m < 0 {
            return -3;
        }
        if n < 0 {
            return -4;
        }
        if lda < m.max(1) {
            return -6;
        }
        let (mn, mx) = (m.min(n), m.max(n));
        if ldu < 1 || (ju != VecJob::None && ldu < m) {
            return -9;
        }
        let vt_rows = match jv {
            VecJob::All => n,
            VecJob::Thin => mn,
            VecJob::None => 0,
        };
        if ldvt < 1 || ldvt < vt_rows {
            return -11;
        }
        let minw = (3 * mn + mx).max(5 * mn).max(1);
        if lwork == -1 {
            // SAFETY: work has at least one element.
            unsafe { set_work(work, us(minw)) };
            return 0;
        }
        if lwork < minw {
            return -13;
        }
        // SAFETY: dimensions checked above; pointers per the contract.
        unsafe {
            svd_kernel(
                us(m),
                us(n),
                a,
                us(lda),
                s,
                ju,
                u,
                us(ldu),
                jv,
                vt,
                us(ldvt),
            )
        }
    })();
    // SAFETY: info is writable by the function contract.
    unsafe { *info = code };
}
