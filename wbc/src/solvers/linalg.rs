//! Small dense kernels of the solvers on row-major slices: Cholesky, triangular solves, `dot`,
//! `axpy`. Allocation-free; the matrices are the few-dozen-row KKT blocks of one tick.

// The kernels index rows and columns as the formulas do.
#![allow(clippy::needless_range_loop)]

use wide::{f64x4, CmpEq};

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

/// `[dot(a, b₀), …, dot(a, b₃)]`, each to the bit [`dot`]'s (the same four lanes summed in
/// the same order; `x y = y x` exactly), with a's loads shared by the four: the kernel of the
/// factorisations and [`forward_many`], whose products come four rows or vectors at a time.
/// Each `bₖ` must be at least as long as `a`.
#[inline(always)]
pub fn dot4(a: &[f64], b: [&[f64]; 4]) -> [f64; 4] {
    let n = a.len();
    let (b0, b1, b2, b3) = (
        b[0][..n].as_chunks::<4>(),
        b[1][..n].as_chunks::<4>(),
        b[2][..n].as_chunks::<4>(),
        b[3][..n].as_chunks::<4>(),
    );
    let (a4, a_tail) = a.as_chunks::<4>();
    // One four-lane register per sum (`wide::f64x4`: a multiply and an add per lane, as `dot`'s
    // scalar lanes; left to itself the compiler vectorises across the four sums instead, with a
    // transpose per chunk).
    let mut s = [f64x4::ZERO; 4];
    for ((((x, y0), y1), y2), y3) in a4.iter().zip(b0.0).zip(b1.0).zip(b2.0).zip(b3.0) {
        let x = f64x4::from(*x);
        s[0] += x * f64x4::from(*y0);
        s[1] += x * f64x4::from(*y1);
        s[2] += x * f64x4::from(*y2);
        s[3] += x * f64x4::from(*y3);
    }
    let [s0, s1, s2, s3] = s.map(|v| v.to_array());
    let finish = |acc: [f64; 4], tail: &[f64]| {
        let mut t = 0.0;
        for (x, y) in a_tail.iter().zip(tail) {
            t += x * y;
        }
        (acc[0] + acc[2]) + (acc[1] + acc[3]) + t
    };
    [
        finish(s0, b0.1),
        finish(s1, b1.1),
        finish(s2, b2.1),
        finish(s3, b3.1),
    ]
}

/// `y += α x`.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// Writes each row's envelope start into `first`: the index of the row's first nonzero entry at
/// or left of the diagonal, rounded down to a multiple of 4. A Cholesky factor keeps its
/// matrix's envelope (`L_ij = 0` exactly for `j` left of row i's first nonzero), so the
/// factorisation and the triangular solves skip the zeros left of it. Rounded down to [`dot`]'s
/// four lanes, the skipped terms are whole chunks of exact zeros: every sum is the one over the
/// whole row, to the bit (but for the sign of an exact zero). A dense row costs one comparison.
pub fn envelope(a: &[f64], n: usize, first: &mut [usize]) {
    for (i, f) in first[..n].iter_mut().enumerate() {
        let (chunks, _) = a[i * n..i * n + i].as_chunks::<4>();
        // The first nonzero's lane-rounded index is its chunk's start; one in the tail (or
        // none) rounds down to the tail's start, `i & !3`.
        *f = chunks
            .iter()
            .position(nonzero_chunk)
            .map_or(i & !3, |k| 4 * k);
    }
}

/// Whether a chunk of four holds an entry that is not an exact zero (NaN counts: it is not
/// equal to zero), in one vector comparison.
#[inline(always)]
fn nonzero_chunk(c: &[f64; 4]) -> bool {
    !f64x4::from(*c).cmp_eq(f64x4::ZERO).all()
}

/// The range of `v` outside which it is exactly zero, widened to [`dot`]'s lanes: the first
/// nonzero index rounded down to a multiple of 4 and one past the last rounded up to one (at most
/// `v.len()`); `(0, 0)` for a zero vector. A [`dot`] of two vectors over the intersection of
/// their spans (see [`span_dot`]) is their whole dot product to the bit: what it leaves out are
/// whole chunks of exact zeros, and the tail it keeps is the whole one's or zeros.
pub fn span(v: &[f64]) -> (usize, usize) {
    // Chunks of four from index 0: the lane-rounded ends of the nonzeros are the ends of the
    // first and the last chunk that holds one (the tail is a chunk of its own, ending at the
    // length).
    let (chunks, tail) = v.as_chunks::<4>();
    let tail_nonzero = tail.iter().any(|x| *x != 0.0);
    let Some(lo) = chunks.iter().position(nonzero_chunk) else {
        return if tail_nonzero {
            (4 * chunks.len(), v.len())
        } else {
            (0, 0)
        };
    };
    let hi = if tail_nonzero {
        v.len()
    } else {
        // Some chunk holds a nonzero (the first one found).
        4 * (chunks.len() - chunks.iter().rev().position(nonzero_chunk).unwrap_or(0))
    };
    (4 * lo, hi)
}

/// The range `lo..hi` of a vector of length `n` widened to [`dot`]'s lanes: `lo` rounded down to
/// a multiple of 4, `hi` up to one (at most `n`). See [`span`].
pub fn lanes(lo: usize, hi: usize, n: usize) -> (usize, usize) {
    (lo & !3, ((hi + 3) & !3).min(n))
}

/// `aᵀb` over the intersection of their [`span`]s `sa` and `sb` (the same value as `dot(a, b)`).
pub fn span_dot(a: &[f64], sa: (usize, usize), b: &[f64], sb: (usize, usize)) -> f64 {
    let (lo, hi) = (sa.0.max(sb.0), sa.1.min(sb.1));
    if lo >= hi {
        return 0.0;
    }
    dot(&a[lo..hi], &b[lo..hi])
}

/// Row i of the Gram matrix of `x`'s rows (row-major, n entries each, `spans` their [`span`]s):
/// `out[j − js.start] = x_iᵀx_j` for j in `js`, each entry [`span_dot`]'s to the bit (but for the
/// sign of an exact zero). The products are taken four rows at a time by [`dot4`] over row i's
/// span, where every other row is either nonzero or an exact zero whose chunks add nothing; rows
/// whose spans miss row i's give 0 without a product. The Schur complement's `XᵀX` and its
/// fixed block are made of these rows.
pub fn gram_row(
    x: &[f64],
    n: usize,
    spans: &[(usize, usize)],
    i: usize,
    js: std::ops::Range<usize>,
    out: &mut [f64],
) {
    let (lo, hi) = spans[i];
    let start = js.start;
    let a = &x[i * n + lo..i * n + hi];
    let row = |j: usize| &x[j * n + lo..j * n + hi];
    let mut group = [0usize; 4];
    let mut k = 0;
    for j in js {
        let (l, h) = spans[j];
        if l.max(lo) >= h.min(hi) {
            out[j - start] = 0.0;
            continue;
        }
        group[k] = j;
        k += 1;
        if k == 4 {
            let s = dot4(a, group.map(row));
            for (g, v) in group.into_iter().zip(s) {
                out[g - start] = v;
            }
            k = 0;
        }
    }
    for &g in &group[..k] {
        out[g - start] = dot(a, row(g));
    }
}

/// In-place Cholesky `A = L Lᵀ` of a row-major n × n matrix (lower triangle read and written),
/// skipping the zeros left of each row's [`envelope`] (written into `first`, for the solves).
/// Fails on a pivot below `1e-13` of its diagonal entry (numerically singular).
pub fn cholesky(a: &mut [f64], n: usize, first: &mut [usize]) -> bool {
    envelope(a, n, first);
    for j in 0..n {
        let fj = first[j];
        let diag = a[j * n + j];
        let d = diag - dot(&a[j * n + fj..j * n + j], &a[j * n + fj..j * n + j]);
        if !(d > 1e-13 * diag.abs() && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        factor_column(a, n, j, first, ljj);
    }
    true
}

/// Column j of a Cholesky factor below its pivot `l_jj`, `L_ij = (A_ij − L_i L_jᵀ) / l_jj`
/// (times one reciprocal, as [`forward_many`]: a division per entry was the factorisation's
/// latency), the product over both rows' [`envelope`]s (a row whose envelope starts right of j
/// has `L_ij = 0`). Four rows whose envelopes start together take one [`dot4`] (every row of a
/// dense matrix does).
fn factor_column(a: &mut [f64], n: usize, j: usize, first: &[usize], ljj: f64) {
    let fj = first[j];
    let inv = 1.0 / ljj;
    let start = |i: usize| first[i].max(fj);
    let mut i = j + 1;
    while i < n {
        let f = start(i);
        if f > j {
            i += 1; // L_ij = 0: left of row i's envelope
            continue;
        }
        let (above, rows) = a.split_at_mut(i * n);
        let lj = &above[j * n + f..j * n + j];
        if i + 4 <= n && (1..4).all(|k| start(i + k) == f) {
            let row = |k: usize| &rows[k * n + f..k * n + j];
            let s = dot4(lj, [row(0), row(1), row(2), row(3)]);
            for (k, sk) in s.into_iter().enumerate() {
                rows[k * n + j] = (rows[k * n + j] - sk) * inv;
            }
            i += 4;
        } else {
            rows[j] = (rows[j] - dot(&rows[f..j], lj)) * inv;
            i += 1;
        }
    }
}

/// In-place Cholesky of a positive *semi*definite row-major n × n matrix whose dependent rows
/// are to be ignored: a pivot below `rel_tol` of its diagonal entry (rounding can make it
/// negative) marks row j as a linear combination of the rows before it; its pivot becomes 1 and
/// its column below zero, so that the solve `L Lᵀ x = b` gives `x_j` = the part of `b_j` the
/// earlier rows do not explain (zero for a consistent right-hand side) and the other rows ignore
/// it. The caller checks the solution's residuals. Sets `dependent[j]` for each row so marked
/// (the others false), each row's pivot relative to its diagonal entry in `pivot_ratio`, and
/// returns their number, or `None` on a non-finite pivot. Skips the zeros left of each row's
/// [`envelope`] (written into `first`), as [`cholesky`] does.
pub fn cholesky_semidefinite(
    a: &mut [f64],
    n: usize,
    rel_tol: f64,
    dependent: &mut [bool],
    pivot_ratio: &mut [f64],
    first: &mut [usize],
) -> Option<usize> {
    dependent[..n].fill(false);
    envelope(a, n, first);
    let mut count = 0;
    for j in 0..n {
        let fj = first[j];
        let diag = a[j * n + j];
        let d = diag - dot(&a[j * n + fj..j * n + j], &a[j * n + fj..j * n + j]);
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
        factor_column(a, n, j, first, ljj);
    }
    Some(count)
}

/// Solves `L x = b` in place (L row-major lower, `first` its rows' [`envelope`]).
pub fn forward(l: &[f64], n: usize, first: &[usize], b: &mut [f64]) {
    for i in 0..n {
        let f = first[i];
        let s = dot(&l[i * n + f..i * n + i], &b[f..i]);
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves `L x_j = b_j` in place for the `count` vectors `b_j = b[j n .. (j + 1) n]` (L row-major
/// lower, `first` its rows' [`envelope`]): [`forward`] for each, computed row by row across the vectors, so that one division
/// per row serves them all and their independent recurrences overlap in the pipeline (one
/// vector's is a chain of dependent divisions).
pub fn forward_many(l: &[f64], n: usize, first: &[usize], b: &mut [f64], count: usize) {
    for i in 0..n {
        let f = first[i];
        let row = &l[i * n + f..i * n + i];
        let inv = 1.0 / l[i * n + i];
        if row.iter().all(|v| *v == 0.0) {
            // A diagonal row (the envelope's lanes hold only zeros left of the pivot: the
            // posture level's Hessian): the sum is an exact zero, the result the same bits.
            for x in b[..count * n].chunks_exact_mut(n) {
                x[i] *= inv;
            }
            continue;
        }
        let mut four = b[..count * n].chunks_exact_mut(4 * n);
        for x in &mut four {
            let v = |k: usize| &x[k * n + f..k * n + i];
            let s = dot4(row, [v(0), v(1), v(2), v(3)]);
            for (k, sk) in s.into_iter().enumerate() {
                x[k * n + i] = (x[k * n + i] - sk) * inv;
            }
        }
        for x in four.into_remainder().chunks_exact_mut(n) {
            let s = dot(row, &x[f..i]);
            x[i] = (x[i] - s) * inv;
        }
    }
}

/// Solves `Lᵀ x = b` in place (L row-major lower, `first` its rows' [`envelope`]).
pub fn backward(l: &[f64], n: usize, first: &[usize], b: &mut [f64]) {
    for i in (0..n).rev() {
        b[i] /= l[i * n + i];
        let (bi, f) = (b[i], first[i]);
        axpy(-bi, &l[i * n + f..i * n + i], &mut b[f..i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A positive-definite row-major n × n matrix: the Hilbert matrix plus the identity.
    fn spd(n: usize) -> Vec<f64> {
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = 1.0 / (1.0 + (i + j) as f64) + if i == j { 1.0 } else { 0.0 };
            }
        }
        a
    }

    /// The dense factorisation and solves, every row from column 0 (the envelope's reference).
    fn dense_cholesky(a: &mut [f64], n: usize) {
        for j in 0..n {
            let d = a[j * n + j] - dot(&a[j * n..j * n + j], &a[j * n..j * n + j]);
            a[j * n + j] = d.sqrt();
            for i in j + 1..n {
                let s = a[i * n + j] - dot(&a[i * n..i * n + j], &a[j * n..j * n + j]);
                a[i * n + j] = s * (1.0 / a[j * n + j]);
            }
        }
    }

    #[test]
    fn cholesky_solves_a_spd_system() {
        let n = 5;
        let mut a = spd(n);
        let full = a.clone();
        let mut first = vec![0; n];
        assert!(cholesky(&mut a, n, &mut first));
        let mut x: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
        let b = x.clone();
        let mut many: Vec<f64> = x.iter().chain(&b).map(|v| 2.0 * v).collect();
        forward(&a, n, &first, &mut x);
        forward_many(&a, n, &first, &mut many, 2);
        for (k, xk) in x.iter().enumerate() {
            // Each vector's solve is the single solve's (2 b: twice its solution).
            assert!((many[k] - 2.0 * xk).abs() < 1e-12 * xk.abs().max(1.0));
            assert_eq!(many[k], many[n + k]);
        }
        backward(&a, n, &first, &mut x);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| full[i * n + j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-12);
        }
        let mut singular = vec![1.0, 1.0, 1.0, 1.0];
        assert!(!cholesky(&mut singular, 2, &mut first));
    }

    #[test]
    fn the_envelope_is_each_rows_first_nonzero_rounded_to_lanes() {
        // Every row of 0–12 entries left of the diagonal with its one nonzero (or a NaN) at each
        // place, and none: the definition, `position(≠ 0) or i`, rounded down to 4.
        for n in 1..14 {
            for at in 0..n {
                for v in [1.0, f64::NAN, -0.0] {
                    let mut a = vec![0.0; n * n];
                    for i in 0..n {
                        a[i * n + i] = 1.0;
                        if at < i {
                            a[i * n + at] = v;
                        }
                    }
                    let mut first = vec![usize::MAX; n];
                    envelope(&a, n, &mut first);
                    for i in 0..n {
                        let row = &a[i * n..i * n + i];
                        let want = row.iter().position(|x| *x != 0.0).unwrap_or(i) & !3;
                        assert_eq!(first[i], want, "n {n}, at {at}, row {i}, {v}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_envelope_skips_only_exact_zeros() {
        // A 23 × 23 matrix that is diagonal but for a dense 5 × 5 block at rows 3–7, an arrow
        // row 14 coupled to rows 9–13, and a dense last row (a level's Hessian: a posture
        // diagonal, a torso task's block, a CoM task's row): the factor and both solves with
        // the envelope equal the dense ones to the bit.
        let n = 23;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = 2.0 + i as f64;
        }
        let mut couple = |i: usize, j: usize, v: f64| {
            a[i * n + j] = v;
            a[j * n + i] = v;
        };
        for i in 3..8 {
            for j in 3..i {
                couple(i, j, 0.3 / (1 + i + j) as f64);
            }
        }
        for j in 9..14 {
            couple(14, j, 0.2);
        }
        for j in 0..n - 1 {
            couple(n - 1, j, 0.05 * (j as f64).sin());
        }
        let mut first = vec![0; n];
        envelope(&a, n, &mut first);
        assert_eq!(&first[..9], &[0, 0, 0, 0, 0, 0, 0, 0, 8]);
        assert_eq!((first[14], first[15], first[n - 1]), (8, 12, 0));
        let (mut l, mut reference) = (a.clone(), a.clone());
        assert!(cholesky(&mut l, n, &mut first));
        dense_cholesky(&mut reference, n);
        assert_eq!(l, reference);
        let zero = vec![0; n];
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let (mut x, mut y) = (b.clone(), b.clone());
        forward(&l, n, &first, &mut x);
        forward(&l, n, &zero, &mut y);
        assert_eq!(x, y);
        let mut many = [b.clone(), b.clone()].concat();
        let mut many_dense = many.clone();
        forward_many(&l, n, &first, &mut many, 2);
        forward_many(&l, n, &zero, &mut many_dense, 2);
        assert_eq!(many, many_dense);
        backward(&l, n, &first, &mut x);
        backward(&l, n, &zero, &mut y);
        assert_eq!(x, y);
    }

    #[test]
    fn dot4_is_four_dots_to_the_bit() {
        let v = |seed: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| (seed + i as f64 * 1.7).sin() * 1e3_f64.powf((i % 7) as f64 - 3.0))
                .collect()
        };
        for n in 0..14 {
            let a = v(0.3, n);
            let b: Vec<Vec<f64>> = (0..4).map(|k| v(1.1 + k as f64, n + k)).collect();
            let four = dot4(&a, [&b[0], &b[1], &b[2], &b[3]]);
            for k in 0..4 {
                assert_eq!(
                    four[k].to_bits(),
                    dot(&a, &b[k][..n]).to_bits(),
                    "n {n}, k {k}"
                );
            }
        }
    }

    #[test]
    fn forward_many_solves_each_vector_as_alone_to_the_bit() {
        // Groups of four take `dot4`, the rest `dot`: each vector's solution is the one it gets
        // solved by itself.
        let n = 9;
        let mut a = spd(n);
        let mut first = vec![0; n];
        assert!(cholesky(&mut a, n, &mut first));
        for count in [1, 4, 7] {
            let b: Vec<f64> = (0..count * n).map(|k| (k as f64 * 0.37).cos()).collect();
            let mut many = b.clone();
            forward_many(&a, n, &first, &mut many, count);
            for (x, y) in b.chunks_exact(n).zip(many.chunks_exact(n)) {
                let mut alone = x.to_vec();
                forward_many(&a, n, &first, &mut alone, 1);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&alone), bits(y), "count {count}");
            }
        }
    }

    #[test]
    fn a_gram_row_is_span_dot_s_to_the_bit() {
        // Rows of 23 entries with assorted spans (one empty), each Gram entry against span_dot.
        let (n, ranges) = (
            23,
            [(0, 23), (5, 9), (0, 0), (2, 20), (17, 22), (0, 4), (8, 23)],
        );
        let mut x = vec![0.0; ranges.len() * n];
        for (r, &(lo, hi)) in ranges.iter().enumerate() {
            for c in lo..hi {
                x[r * n + c] = ((r * n + c) as f64 * 0.71).sin() * 10f64.powi((c % 4) as i32 - 1);
            }
        }
        let spans: Vec<_> = x.chunks_exact(n).map(span).collect();
        for i in 0..ranges.len() {
            let mut out = vec![f64::NAN; ranges.len()];
            gram_row(&x, n, &spans, i, 0..ranges.len(), &mut out);
            for (j, v) in out.iter().enumerate() {
                let want = span_dot(
                    &x[i * n..(i + 1) * n],
                    spans[i],
                    &x[j * n..(j + 1) * n],
                    spans[j],
                );
                assert_eq!(v.abs().to_bits(), want.abs().to_bits(), "({i}, {j})");
            }
        }
    }

    #[test]
    fn a_span_dot_is_the_whole_dot_to_the_bit() {
        let v = |lo: usize, hi: usize, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    if (lo..hi).contains(&i) {
                        (i as f64 * 1.3).sin() * 1e3_f64.powf((i % 5) as f64 - 2.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        assert_eq!(span(&v(5, 9, 23)), (4, 12));
        assert_eq!(span(&v(0, 23, 23)), (0, 23));
        assert_eq!(span(&v(17, 22, 23)), (16, 23));
        assert_eq!(span(&[0.0; 7]), (0, 0));
        // The tail's nonzeros, a NaN (not an exact zero), a negative zero (one).
        assert_eq!(span(&[0.0, 0.0, 0.0, 0.0, 0.0, 2.0]), (4, 6));
        assert_eq!(
            span(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, f64::NAN]),
            (8, 9)
        );
        assert_eq!(
            span(&[0.0, 1.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0]),
            (0, 4)
        );
        assert_eq!(span(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0]), (0, 8));
        for len in 0..13 {
            for at in 0..len {
                let mut v = vec![0.0; len];
                v[at] = 1.0;
                assert_eq!(span(&v), lanes(at, at + 1, len), "len {len}, at {at}");
            }
        }
        for n in [7, 23, 24] {
            for (la, ha, lb, hb) in [(0, n, 0, n), (3, 6, 1, 5), (2, n, 0, n / 2), (1, 3, 5, 7)] {
                let (a, b) = (v(la, ha, n), v(lb, hb, n));
                let whole = dot(&a, &b);
                assert_eq!(
                    span_dot(&a, span(&a), &b, span(&b)).to_bits(),
                    whole.to_bits()
                );
            }
        }
    }
}
