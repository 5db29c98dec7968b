//! Dense symmetric positive-definite algebra for the models: a blocked
//! Cholesky factorisation, the inverse of its triangular factor and the
//! inverse of the matrix, all built on `matrixmultiply`'s cache-blocked
//! `dgemm` (the kernel nalgebra itself uses), so the O(n³) work runs at
//! matrix-multiply speed instead of nalgebra's unblocked column loops.
//!
//! Matrices are nalgebra's column-major `DMatrix<f64>`; only the lower
//! triangle of a symmetric input is read. Every public routine checks the
//! shapes it is given with `assert!` (in release builds too), so a
//! mismatched call panics instead of reaching outside a buffer: the raw
//! pointers below only ever see blocks that those checks put in bounds.

use nalgebra::DMatrix;

use crate::services::magmap::error::MagmapError;

/// Block width of the blocked routines.
const NB: usize = 96;

/// Columns of the scratch buffer [`invert_lower_in_place`] needs.
pub const BLOCK: usize = NB;

/// A strided view into a column-major buffer (element (i, j) at
/// `ptr + i·rs + j·cs`); transposition is a swap of the strides.
#[derive(Clone, Copy)]
struct View {
    ptr: *mut f64,
    rows: usize,
    cols: usize,
    rs: isize,
    cs: isize,
}

impl View {
    /// The block `rows × cols` at (r0, c0) of `m`.
    fn of(m: &mut DMatrix<f64>, r0: usize, c0: usize, rows: usize, cols: usize) -> View {
        let ld = m.nrows();
        assert!(r0 + rows <= m.nrows() && c0 + cols <= m.ncols());
        // SAFETY: the offset is inside the buffer by the assertion above.
        let ptr = unsafe { m.as_mut_ptr().add(r0 + c0 * ld) };
        View {
            ptr,
            rows,
            cols,
            rs: 1,
            cs: ld as isize,
        }
    }

    /// A read-only block of `m`; only ever passed as a gemm source.
    fn of_ref(m: &DMatrix<f64>, r0: usize, c0: usize, rows: usize, cols: usize) -> View {
        let ld = m.nrows();
        assert!(r0 + rows <= m.nrows() && c0 + cols <= m.ncols());
        // SAFETY: in bounds by the assertion; the pointer is never written
        // through (sources of `gemm` are read only).
        let ptr = unsafe { m.as_ptr().add(r0 + c0 * ld) as *mut f64 };
        View {
            ptr,
            rows,
            cols,
            rs: 1,
            cs: ld as isize,
        }
    }

    /// The transpose, sharing the same storage.
    fn t(self) -> View {
        View {
            ptr: self.ptr,
            rows: self.cols,
            cols: self.rows,
            rs: self.cs,
            cs: self.rs,
        }
    }
}

/// c ← α·a·b + β·c. The caller guarantees that `c` overlaps neither `a` nor
/// `b` (all call sites below use disjoint blocks or separate buffers).
fn gemm(alpha: f64, a: View, b: View, beta: f64, c: View) {
    assert!(a.cols == b.rows && a.rows == c.rows && b.cols == c.cols);
    if c.rows == 0 || c.cols == 0 {
        return;
    }
    // SAFETY: the views lie inside live buffers, have the shapes asserted
    // above, and c does not alias a or b (see the doc comment).
    unsafe {
        matrixmultiply::dgemm(
            a.rows, a.cols, b.cols, alpha, a.ptr, a.rs, a.cs, b.ptr, b.rs, b.cs, beta, c.ptr, c.rs,
            c.cs,
        );
    }
}

/// Unblocked Cholesky of the `b × b` diagonal block at (c, c), lower, in
/// place. Returns the global index of a failing pivot.
fn chol_diag(a: &mut DMatrix<f64>, c: usize, b: usize) -> Result<(), usize> {
    for j in c..c + b {
        let mut d = a[(j, j)];
        for k in c..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(j);
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..c + b {
            let mut s = a[(i, j)];
            for k in c..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// Blocked right-looking Cholesky: on success the lower triangle of `a`
/// holds L with A = L Lᵀ and the strict upper triangle is zeroed. On failure
/// `a` is destroyed and the failing pivot's index is returned. `tmp` is
/// scratch of at least `n × BLOCK`.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, tmp: &mut DMatrix<f64>) -> Result<(), usize> {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "cholesky: a must be square");
    assert!(
        tmp.nrows() >= n && tmp.ncols() >= NB,
        "tmp must be at least n × BLOCK"
    );
    let mut dinv = DMatrix::zeros(NB, NB);
    for c in (0..n).step_by(NB) {
        let b = NB.min(n - c);
        chol_diag(a, c, b)?;
        let r0 = c + b;
        if r0 == n {
            break;
        }
        let r = n - r0;
        // Panel: X = P · L_cc⁻ᵀ through the small inverse and one gemm.
        let mut d = dinv.view_mut((0, 0), (b, b));
        inv_lower_small_into(a, c, b, &mut d);
        for j in 0..b {
            for i in 0..r {
                tmp[(i, j)] = a[(r0 + i, c + j)];
            }
        }
        let dv = View::of_ref(&dinv, 0, 0, b, b).t();
        gemm(
            1.0,
            View::of_ref(tmp, 0, 0, r, b),
            dv,
            0.0,
            View::of(a, r0, c, r, b),
        );
        // Trailing lower update, block column by block column.
        for s in (r0..n).step_by(NB) {
            let bs = NB.min(n - s);
            let lhs = View::of(a, s, c, n - s, b);
            let rhs = View::of(a, s, c, bs, b).t();
            gemm(-1.0, lhs, rhs, 1.0, View::of(a, s, s, n - s, bs));
        }
    }
    for j in 1..n {
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(0);
    }
    Ok(())
}

/// Inverts the lower-triangular `b × b` block at (c, c) of `l` into `out`
/// (the upper part of `out` is zeroed).
fn inv_lower_small_into(
    l: &DMatrix<f64>,
    c: usize,
    b: usize,
    out: &mut nalgebra::DMatrixViewMut<f64>,
) {
    out.fill(0.0);
    for j in 0..b {
        out[(j, j)] = 1.0 / l[(c + j, c + j)];
        for i in j + 1..b {
            let mut s = 0.0;
            for k in j..i {
                s += l[(c + i, c + k)] * out[(k, j)];
            }
            out[(i, j)] = -s / l[(c + i, c + i)];
        }
    }
}

/// Replaces the lower-triangular `l` (strict upper triangle zero) by its
/// inverse, blocked as in LAPACK's `dtrtri` (lower, backwards over blocks).
/// `tmp` is scratch space of at least `n × BLOCK`.
pub fn invert_lower_in_place(l: &mut DMatrix<f64>, tmp: &mut DMatrix<f64>) {
    let n = l.nrows();
    assert_eq!(l.ncols(), n, "invert_lower: l must be square");
    if n == 0 {
        return;
    }
    assert!(
        tmp.nrows() >= n && tmp.ncols() >= NB,
        "tmp must be at least n × BLOCK"
    );
    let starts: Vec<usize> = (0..n).step_by(NB).collect();
    for &j in starts.iter().rev() {
        let jb = NB.min(n - j);
        let mut d = DMatrix::zeros(jb, jb);
        inv_lower_small_into(l, j, jb, &mut d.view_mut((0, 0), (jb, jb)));
        let r0 = j + jb;
        if r0 < n {
            let r = n - r0;
            // Y = T X with T = l[r0.., r0..] (already inverted, lower), X =
            // l[r0.., j..j+jb]; block row q of Y only needs T's columns up
            // to the end of block q.
            for q in (0..r).step_by(NB) {
                let qb = NB.min(r - q);
                let t = View::of(l, r0 + q, r0, qb, q + qb);
                let x = View::of(l, r0, j, q + qb, jb);
                gemm(1.0, t, x, 0.0, View::of(tmp, q, 0, qb, jb));
            }
            // X = −Y · D⁻¹.
            let dv = View::of(&mut d, 0, 0, jb, jb);
            let y = View::of(tmp, 0, 0, r, jb);
            gemm(-1.0, y, dv, 0.0, View::of(l, r0, j, r, jb));
        }
        for jj in 0..jb {
            for ii in jj..jb {
                l[(j + ii, j + jj)] = d[(ii, jj)];
            }
        }
    }
}

/// W = Xᵀ X for a lower-triangular X (strict upper zero): with X = L⁻¹ this
/// is A⁻¹. Writes the full symmetric result into `w` (n × n).
pub fn inverse_from_inv_factor(x: &DMatrix<f64>, w: &mut DMatrix<f64>) {
    let n = x.nrows();
    assert_eq!(x.ncols(), n, "inverse_from_inv_factor: x must be square");
    assert_eq!(
        w.shape(),
        (n, n),
        "inverse_from_inv_factor: w must be n × n"
    );
    for s in (0..n).step_by(NB) {
        let bs = NB.min(n - s);
        // Block (i-block at q, j-block at s), q ≥ s: Σ_{k ≥ q} X_kiᵀ X_kj.
        for q in (s..n).step_by(NB) {
            let qb = NB.min(n - q);
            let lhs = View::of_ref(x, q, q, n - q, qb).t();
            let rhs = View::of_ref(x, q, s, n - q, bs);
            gemm(1.0, lhs, rhs, 0.0, View::of(w, q, s, qb, bs));
        }
    }
    for j in 1..n {
        for i in 0..j {
            w[(i, j)] = w[(j, i)];
        }
    }
}

/// c ← α·a·bᵀ + β·c (a: p × k, b: q × k, c: p × q); `c` is a separate buffer.
pub fn gemm_nt(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    let (p, k) = a.shape();
    let q = b.nrows();
    assert_eq!(b.ncols(), k, "gemm_nt: a and b must share k columns");
    assert_eq!(c.shape(), (p, q), "gemm_nt: c must be p × q");
    let (av, bv) = (View::of_ref(a, 0, 0, p, k), View::of_ref(b, 0, 0, q, k).t());
    gemm(alpha, av, bv, beta, View::of(c, 0, 0, p, q));
}

/// c ← α·a·b + β·c (a: p × k, b: k × q, c: p × q); `c` is a separate buffer.
pub fn gemm_nn(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    let (p, k) = a.shape();
    let q = b.ncols();
    assert_eq!(b.nrows(), k, "gemm_nn: b must have k rows");
    assert_eq!(c.shape(), (p, q), "gemm_nn: c must be p × q");
    let (av, bv) = (View::of_ref(a, 0, 0, p, k), View::of_ref(b, 0, 0, k, q));
    gemm(alpha, av, bv, beta, View::of(c, 0, 0, p, q));
}

/// c ← α·aᵀ·b + β·c (a: k × p, b: k × q, c: p × q); `c` is a separate buffer.
pub fn gemm_tn(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    let (k, p) = a.shape();
    let q = b.ncols();
    assert_eq!(b.nrows(), k, "gemm_tn: a and b must share k rows");
    assert_eq!(c.shape(), (p, q), "gemm_tn: c must be p × q");
    let (av, bv) = (View::of_ref(a, 0, 0, k, p).t(), View::of_ref(b, 0, 0, k, q));
    gemm(alpha, av, bv, beta, View::of(c, 0, 0, p, q));
}

/// Solves L x = b in place for a lower-triangular L.
pub fn solve_lower(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    assert!(
        l.ncols() == n && b.len() == n,
        "solve_lower: l n × n, b of n"
    );
    for j in 0..n {
        let x = b[j] / l[(j, j)];
        b[j] = x;
        if x != 0.0 {
            let col = l.column(j);
            for i in j + 1..n {
                b[i] -= col[i] * x;
            }
        }
    }
}

/// Solves Lᵀ x = b in place for a lower-triangular L.
pub fn solve_lower_t(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    assert!(
        l.ncols() == n && b.len() == n,
        "solve_lower_t: l n × n, b of n"
    );
    for j in (0..n).rev() {
        let col = l.column(j);
        let mut s = b[j];
        for i in j + 1..n {
            s -= col[i] * b[i];
        }
        b[j] = s / l[(j, j)];
    }
}

/// Factorises a symmetric matrix that `fill` writes into `a` (lower triangle
/// used; `tmp` is scratch of at least n × BLOCK), retrying with a diagonal jitter of 1e-10, 1e-9, … up to 1e-3 times
/// the mean diagonal when the factorisation fails. Returns the jitter that
/// was added (0 when none was needed).
pub fn cholesky_jitter(
    a: &mut DMatrix<f64>,
    tmp: &mut DMatrix<f64>,
    mut fill: impl FnMut(&mut DMatrix<f64>),
) -> Result<f64, MagmapError> {
    fill(a);
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)].abs()).sum::<f64>() / n.max(1) as f64;
    let scale = if scale > 0.0 && scale.is_finite() {
        scale
    } else {
        1.0
    };
    if cholesky_in_place(a, tmp).is_ok() {
        return Ok(0.0);
    }
    let mut jitter = 1e-10 * scale;
    while jitter <= 1e-3 * scale * 1.0001 {
        fill(a);
        for i in 0..n {
            a[(i, i)] += jitter;
        }
        if cholesky_in_place(a, tmp).is_ok() {
            return Ok(jitter);
        }
        jitter *= 10.0;
    }
    Err(MagmapError::NotPositiveDefinite {
        jitter: jitter / 10.0,
    })
}
