//! Eigenvalues of a real square matrix, with a bound on the work: balancing, Householder
//! reduction to Hessenberg form and the Francis double-shift QR iteration, eigenvalues only.
//!
//! The stability checks need every eigenvalue of matrices of up to a few hundred rows, many
//! times a sweep. nalgebra's eigenvalue-only routine iterates without limit (a NaN makes it
//! loop for ever), and its bounded Schur form also builds the Schur vectors, which these
//! checks never use and which cost more than half the time.

use nalgebra::{Complex, DMatrix};

/// QR sweeps allowed per eigenvalue before the iteration counts as not settling (LAPACK allows
/// 30; more costs nothing where it converges).
const SWEEPS_PER_EIGENVALUE: usize = 60;

/// Every eigenvalue of `a`, in no particular order; `None` where an entry is not finite or the
/// iteration does not settle within its budget.
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    if n != a.ncols() || !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    // row-major, so the QR sweep's row updates run along memory
    let mut h: Vec<f64> = (0..n * n).map(|i| a[(i / n, i % n)]).collect();
    balance(&mut h, n);
    hessenberg(&mut h, n);
    hqr(&mut h, n, SWEEPS_PER_EIGENVALUE * n.max(1))
}

/// Scales rows and columns by powers of two (exact) until each row and its column have about
/// the same norm: similar eigenvalues, better conditioned (Parlett and Reinsch).
fn balance(h: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let sq = RADIX * RADIX;
    for _ in 0..64 {
        let mut done = true;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += h[j * n + i].abs();
                    r += h[i * n + j].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut g, mut f, s) = (r / RADIX, 1.0, c + r);
            while c < g {
                f *= RADIX;
                c *= sq;
            }
            g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= sq;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                let inv = 1.0 / f;
                for j in 0..n {
                    h[i * n + j] *= inv;
                }
                for j in 0..n {
                    h[j * n + i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Householder reduction to upper Hessenberg form, in place (the similarity's vectors are not
/// kept).
fn hessenberg(h: &mut [f64], n: usize) {
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for m in 1..n.saturating_sub(1) {
        // the reflector that zeroes column m−1 below row m
        let scale: f64 = (m..n).map(|i| h[i * n + m - 1].abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut norm2 = 0.0;
        for i in m..n {
            v[i] = h[i * n + m - 1] / scale;
            norm2 += v[i] * v[i];
        }
        let g = if v[m] > 0.0 {
            -norm2.sqrt()
        } else {
            norm2.sqrt()
        };
        let beta = norm2 - v[m] * g;
        v[m] -= g;
        // H ← (I − v vᵀ/β) H (I − v vᵀ/β)
        // vᵀH row by row, along memory
        w[m - 1..].fill(0.0);
        for i in m..n {
            let row = &h[i * n + m - 1..(i + 1) * n];
            for (wj, &hij) in w[m - 1..].iter_mut().zip(row) {
                *wj += v[i] * hij;
            }
        }
        for i in m..n {
            let f = v[i] / beta;
            let row = &mut h[i * n + m - 1..(i + 1) * n];
            for (hij, &wj) in row.iter_mut().zip(&w[m - 1..]) {
                *hij -= f * wj;
            }
        }
        for i in 0..n {
            let row = &mut h[i * n..(i + 1) * n];
            let f: f64 = (m..n).map(|j| v[j] * row[j]).sum::<f64>() / beta;
            for j in m..n {
                row[j] -= f * v[j];
            }
        }
        h[m * n + m - 1] = scale * g;
        for i in (m + 1)..n {
            h[i * n + m - 1] = 0.0;
        }
    }
}

/// The eigenvalues of an upper Hessenberg matrix by the Francis double-shift QR iteration,
/// deflating from the bottom; at most `budget` sweeps in all.
fn hqr(a: &mut [f64], n: usize, budget: usize) -> Option<Vec<Complex<f64>>> {
    let ix = |i: usize, j: usize| i * n + j;
    let mut out = vec![Complex::new(0.0, 0.0); n];
    let norm: f64 = (0..n)
        .flat_map(|i| (i.saturating_sub(1)..n).map(move |j| (i, j)))
        .map(|(i, j)| a[ix(i, j)].abs())
        .sum();
    let mut sweeps = 0;
    // t: the shifts applied to the diagonal so far (exceptional shifts)
    let mut t = 0.0;
    let mut nn = n as isize - 1;
    while nn >= 0 {
        let e = nn as usize;
        let mut its = 0;
        loop {
            // a negligible subdiagonal entry splits the active block at l
            let mut l = e;
            while l >= 1 {
                let mut s = a[ix(l - 1, l - 1)].abs() + a[ix(l, l)].abs();
                if s == 0.0 {
                    s = norm;
                }
                if a[ix(l, l - 1)].abs() + s == s {
                    a[ix(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let x = a[ix(e, e)];
            if l == e {
                out[e] = Complex::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let y = a[ix(e - 1, e - 1)];
            let w = a[ix(e, e - 1)] * a[ix(e - 1, e)];
            if l == e - 1 {
                // a 2×2 block: a real pair or a complex-conjugate one
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                let x = x + t;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    let hi = x + z;
                    let lo = if z != 0.0 { x - w / z } else { hi };
                    out[e - 1] = Complex::new(hi, 0.0);
                    out[e] = Complex::new(lo, 0.0);
                } else {
                    out[e - 1] = Complex::new(x + p, -z);
                    out[e] = Complex::new(x + p, z);
                }
                nn -= 2;
                break;
            }
            if sweeps >= budget {
                return None;
            }
            let (mut x, mut y, mut w) = (x, y, w);
            if its == 10 || its == 20 {
                // an exceptional shift breaks a cycle
                t += x;
                for i in 0..=e {
                    a[ix(i, i)] -= x;
                }
                let s = a[ix(e, e - 1)].abs() + a[ix(e - 1, e - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            sweeps += 1;
            // the double shift's first column, from two consecutive small subdiagonal entries
            let (mut p, mut q, mut r);
            let mut m = e - 2;
            loop {
                let z = a[ix(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[ix(m + 1, m)] + a[ix(m, m + 1)];
                q = a[ix(m + 1, m + 1)] - z - rr - ss;
                r = a[ix(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[ix(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[ix(m - 1, m - 1)].abs() + z.abs() + a[ix(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=e {
                a[ix(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[ix(i, i - 3)] = 0.0;
                }
            }
            // the double QR sweep on rows and columns m..=e of the block l..=e
            for k in m..e {
                let mut scale = 1.0;
                if k != m {
                    p = a[ix(k, k - 1)];
                    q = a[ix(k + 1, k - 1)];
                    r = if k != e - 1 { a[ix(k + 2, k - 1)] } else { 0.0 };
                    scale = p.abs() + q.abs() + r.abs();
                    if scale != 0.0 {
                        p /= scale;
                        q /= scale;
                        r /= scale;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s == 0.0 {
                    continue;
                }
                if k == m {
                    if l != m {
                        a[ix(k, k - 1)] = -a[ix(k, k - 1)];
                    }
                } else {
                    a[ix(k, k - 1)] = -s * scale;
                }
                p += s;
                let (xx, yy, zz) = (p / s, q / s, r / s);
                q /= p;
                r /= p;
                let three = k != e - 1;
                // rows k, k+1 (and k+2), columns k..=e: slices, so no index is checked per entry
                let (upper, lower) = a.split_at_mut((k + 1) * n);
                let row_k = &mut upper[k * n + k..=k * n + e];
                let (next, after) = lower.split_at_mut(n);
                let row_k1 = &mut next[k..=e];
                if three {
                    let row_k2 = &mut after[k..=e];
                    for ((a0, a1), a2) in row_k.iter_mut().zip(row_k1.iter_mut()).zip(row_k2) {
                        let pp = *a0 + q * *a1 + r * *a2;
                        *a2 -= pp * zz;
                        *a1 -= pp * yy;
                        *a0 -= pp * xx;
                    }
                } else {
                    for (a0, a1) in row_k.iter_mut().zip(row_k1.iter_mut()) {
                        let pp = *a0 + q * *a1;
                        *a1 -= pp * yy;
                        *a0 -= pp * xx;
                    }
                }
                let last = e.min(k + 3);
                let width = if three { 3 } else { 2 };
                for i in l..=last {
                    let c = &mut a[i * n + k..i * n + k + width];
                    let mut pp = xx * c[0] + yy * c[1];
                    if three {
                        pp += zz * c[2];
                        c[2] -= pp * r;
                    }
                    c[1] -= pp * q;
                    c[0] -= pp;
                }
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sorted for comparison: by real part, then imaginary.
    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    #[test]
    fn the_roots_of_a_polynomial_from_its_companion_matrix() {
        // (x − 1)(x − 2)(x − 3)(x² + 2x + 5): roots 1, 2, 3, −1 ± 2i
        let roots = [
            Complex::new(-1.0, -2.0),
            Complex::new(-1.0, 2.0),
            Complex::new(1.0, 0.0),
            Complex::new(2.0, 0.0),
            Complex::new(3.0, 0.0),
        ];
        // coefficients of the monic polynomial from its roots
        let mut c = vec![Complex::new(1.0, 0.0)];
        for r in roots {
            let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i] += ci;
                next[i + 1] -= ci * r;
            }
            c = next;
        }
        let n = roots.len();
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[j + 1].re
            } else if j + 1 == i {
                1.0
            } else {
                0.0
            }
        });
        let got = sorted(eigenvalues(&a).unwrap());
        for (g, w) in got.iter().zip(roots) {
            assert!((g - w).norm() < 1e-10, "{got:?}");
        }
    }

    #[test]
    fn the_same_eigenvalues_as_the_schur_form_and_scaling_does_not_matter() {
        // a fixed pseudo-random sequence; the reference is nalgebra's Schur form of the plain
        // matrix, ours is also asked of it scaled D A D⁻¹ over twelve decades (similar, so the
        // same eigenvalues, but hard without balancing)
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [3, 7, 16, 40, 90] {
            let scale: Vec<f64> = (0..n)
                .map(|i| 10f64.powf(12.0 * i as f64 / n as f64))
                .collect();
            let a = DMatrix::from_fn(n, n, |_, _| next());
            let scaled = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * scale[i] / scale[j]);
            let theirs = sorted(
                nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100_000)
                    .unwrap()
                    .complex_eigenvalues()
                    .iter()
                    .copied()
                    .collect(),
            );
            let size = theirs.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for (what, m) in [("plain", &a), ("scaled", &scaled)] {
                let ours = sorted(eigenvalues(m).unwrap());
                assert_eq!(ours.len(), n);
                // every eigenvalue of one is an eigenvalue of the other
                for z in &ours {
                    let d = theirs
                        .iter()
                        .map(|w| (z - w).norm())
                        .fold(f64::MAX, f64::min);
                    assert!(
                        d < 1e-9 * size,
                        "n = {n} {what}: {z} is not theirs ({d:.1e})"
                    );
                }
                for w in &theirs {
                    let d = ours.iter().map(|z| (z - w).norm()).fold(f64::MAX, f64::min);
                    assert!(d < 1e-9 * size, "n = {n} {what}: {w} is not ours ({d:.1e})");
                }
                // the trace is kept
                let tr: f64 = ours.iter().map(|z| z.re).sum();
                assert!((tr - a.trace()).abs() < 1e-10 * size * n as f64, "n = {n}");
            }
        }
    }

    #[test]
    fn nan_and_infinity_are_refused_and_odd_shapes_answered() {
        let mut a = DMatrix::<f64>::identity(4, 4);
        a[(1, 2)] = f64::NAN;
        assert!(eigenvalues(&a).is_none());
        a[(1, 2)] = f64::INFINITY;
        assert!(eigenvalues(&a).is_none());
        assert_eq!(eigenvalues(&DMatrix::zeros(0, 0)), Some(vec![]));
        assert_eq!(
            eigenvalues(&DMatrix::from_element(1, 1, -3.0)),
            Some(vec![Complex::new(-3.0, 0.0)])
        );
        assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_none());
        // the zero matrix and a rotation (a pure imaginary pair)
        assert_eq!(eigenvalues(&DMatrix::zeros(5, 5)).unwrap().len(), 5);
        let r = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
        let e = sorted(eigenvalues(&r).unwrap());
        assert!((e[0] - Complex::new(0.0, -1.0)).norm() < 1e-15);
        assert!((e[1] - Complex::new(0.0, 1.0)).norm() < 1e-15);
    }
}
