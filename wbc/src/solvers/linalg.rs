//! Small dense kernels of the solvers on row-major slices: Cholesky, triangular solves, `dot`,
//! `axpy`. Allocation-free; the matrices are the few-dozen-row KKT blocks of one tick.

// The kernels index rows and columns as the formulas do.
#![allow(clippy::needless_range_loop)]

/// Grows `v` to at least `n` entries (allocates only when it is shorter).
pub fn grow<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    if v.len() < n {
        v.resize(n, value);
    }
}

/// `aᵀb` over `min(len a, len b)` entries, summed in four interleaved partial sums
/// (`Σ_{i ≡ k mod 4}`, k = 0..3, then the tail) so that the compiler can keep them in one SIMD
/// register: a fixed order, so the result is deterministic, and rounding no worse than the
/// sequential sum's (each partial sum has a quarter of the terms).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ta, tb) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ta.iter().zip(tb) {
        tail += x * y;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// `y += α x`.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// In-place Cholesky `A = L Lᵀ` of a row-major n × n matrix (lower triangle read and written).
/// Fails on a pivot below `1e-13` of its diagonal entry (numerically singular).
pub fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let diag = a[j * n + j];
        let d = diag - dot(&a[j * n..j * n + j], &a[j * n..j * n + j]);
        if !(d > 1e-13 * diag.abs() && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        for i in j + 1..n {
            let s = a[i * n + j] - dot(&a[i * n..i * n + j], &a[j * n..j * n + j]);
            a[i * n + j] = s / ljj;
        }
    }
    true
}

/// In-place Cholesky of a positive *semi*definite row-major n × n matrix whose dependent rows
/// are to be ignored: a pivot below `rel_tol` of its diagonal entry (rounding can make it
/// negative) marks row j as a linear combination of the rows before it; its pivot becomes 1 and
/// its column below zero, so that the solve `L Lᵀ x = b` gives `x_j` = the part of `b_j` the
/// earlier rows do not explain (zero for a consistent right-hand side) and the other rows ignore
/// it. The caller checks the solution's residuals. Sets `dependent[j]` for each row so marked
/// (the others false), each row's pivot relative to its diagonal entry in `pivot_ratio`, and
/// returns their number, or `None` on a non-finite pivot.
pub fn cholesky_semidefinite(
    a: &mut [f64],
    n: usize,
    rel_tol: f64,
    dependent: &mut [bool],
    pivot_ratio: &mut [f64],
) -> Option<usize> {
    dependent[..n].fill(false);
    let mut count = 0;
    for j in 0..n {
        let diag = a[j * n + j];
        let d = diag - dot(&a[j * n..j * n + j], &a[j * n..j * n + j]);
        if !d.is_finite() {
            return None;
        }
        pivot_ratio[j] = d / diag.abs();
        if d <= rel_tol * diag.abs() {
            dependent[j] = true;
            count += 1;
            a[j * n + j] = 1.0;
            for i in j + 1..n {
                a[i * n + j] = 0.0;
            }
            continue;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        for i in j + 1..n {
            let s = a[i * n + j] - dot(&a[i * n..i * n + j], &a[j * n..j * n + j]);
            a[i * n + j] = s / ljj;
        }
    }
    Some(count)
}

/// Solves `L x = b` in place (L row-major lower).
pub fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s = dot(&l[i * n..i * n + i], &b[..i]);
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves `L x_j = b_j` in place for the `count` vectors `b_j = b[j n .. (j + 1) n]` (L row-major
/// lower): [`forward`] for each, computed row by row across the vectors, so that one division
/// per row serves them all and their independent recurrences overlap in the pipeline (one
/// vector's is a chain of dependent divisions).
pub fn forward_many(l: &[f64], n: usize, b: &mut [f64], count: usize) {
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let inv = 1.0 / l[i * n + i];
        for x in b[..count * n].chunks_exact_mut(n) {
            let s = dot(row, &x[..i]);
            x[i] = (x[i] - s) * inv;
        }
    }
}

/// Solves `Lᵀ x = b` in place (L row-major lower).
pub fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        b[i] /= l[i * n + i];
        let bi = b[i];
        axpy(-bi, &l[i * n..i * n + i], &mut b[..i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_spd_system() {
        let n = 5;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = 1.0 / (1.0 + i as f64 + j as f64) + if i == j { 1.0 } else { 0.0 };
            }
        }
        let full = a.clone();
        assert!(cholesky(&mut a, n));
        let mut x: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
        let b = x.clone();
        let mut many: Vec<f64> = x.iter().chain(&b).map(|v| 2.0 * v).collect();
        forward(&a, n, &mut x);
        forward_many(&a, n, &mut many, 2);
        for (k, xk) in x.iter().enumerate() {
            // Each vector's solve is the single solve's (2 b: twice its solution).
            assert!((many[k] - 2.0 * xk).abs() < 1e-12 * xk.abs().max(1.0));
            assert_eq!(many[k], many[n + k]);
        }
        backward(&a, n, &mut x);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| full[i * n + j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-12);
        }
        let mut singular = vec![1.0, 1.0, 1.0, 1.0];
        assert!(!cholesky(&mut singular, 2));
    }
}
