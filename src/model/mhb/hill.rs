//! Stability by Hill's method: a perturbation e^{λt} p(ωt) of the periodic motion, p a Fourier
//! series, turns the balance's Jacobian into the quadratic eigenproblem
//! (λ² Δ2 + λ Δ1 + J) q = 0, where J is the Jacobian in the perturbation's harmonics (the
//! friction torque's part by AFT, as if the perturbation were periodic: the usual quasi-static
//! reading of a hysteretic element), Δ1 holds the 2ω∂τ of the inertia and the oil's damping,
//! Δ2 the inertia. The basis holds every harmonic up to [`HILL_HARMONICS`] of both twists, even
//! ones too, so that instabilities that break the motion's symmetry show (for a half-wave
//! symmetric motion the odd and even ones decouple: two smaller problems), but no mean: the
//! means of φ1 and φ2 are neutral (the ring's angle is free and a Masing loop can sit anywhere)
//! and would only add exponents at zero.
//!
//! Sorting: each Floquet exponent appears with copies shifted by multiples of iω, accurate near
//! the middle of the basis and spurious near its edges (with the hysteretic element some of
//! those have positive real parts from twice the frequency on); the physically meaningful ones
//! are the four (two twists, second order) of smallest |Im λ|.

use nalgebra::{Complex, DMatrix, DVector};

use super::aft::{self, Basis};
use super::{Layout, Mhb};

/// The fewest and the most harmonics of the perturbation basis (see [`stability`]); the
/// eigenproblem's cost grows as the cube of the basis. The fewest, 4, is three past the first
/// harmonic (measured: the same verdict as with 5 at each of 4800 points, every figure family,
/// both couplings and backbones and the jump region, 212 of them unstable).
pub const HILL_HARMONICS: (usize, usize) = (4, 25);

/// How near the imaginary axis, relative to ω, an exponent at a multiple of iω counts as a copy
/// of the neutral means (a genuine exponent that near zero is marginal anyway).
const NEUTRAL: f64 = 1e-4;

/// The meaningful Floquet exponents of the solution `u` (layout `lay`) at ω [1/s]; `None`
/// where the eigenproblem does not settle within its budget.
pub fn exponents(
    mhb: &Mhb,
    lay: &Layout,
    u: &DVector<f64>,
    omega: f64,
    harmonics: usize,
) -> Option<Vec<Complex<f64>>> {
    let d = &mhb.derived;
    let h = lay.highest().min(harmonics);
    let ks: Vec<usize> = (1..=h).collect();
    let nk = ks.len();
    // per twist: (cos, sin) of each harmonic
    let per = 2 * nk;
    let n = 2 * per;
    let (x1, regime) = mhb.motion_of(lay, u);
    let basis: Vec<Basis> = ks
        .iter()
        .flat_map(|&k| [Basis::Cos(k), Basis::Sin(k)])
        .collect();
    let t = aft::torque(&mhb.friction, d.phi_st, &x1, regime, &ks, &basis, false);
    let (s, z, hh) = (d.phi_st, d.z, mhb.housing());
    let (w, v) = (omega * omega * s, omega * s);
    let i2 = mhb.params.i2;
    let at = |twist: usize, i: usize| twist * per + 2 * i;
    let mut j: DMatrix<f64> = DMatrix::zeros(n, n);
    let mut c1: DMatrix<f64> = DMatrix::zeros(n, n);
    let damping = [d.p1, d.n];
    // the torque acts on twist 1's rows as +M/Iz, on twist 2's as −M/I2
    let torque_on = [1.0 / d.iz, -1.0 / i2];
    for row_twist in 0..2 {
        let damp = damping[row_twist];
        for (i, &k) in ks.iter().enumerate() {
            let kf = k as f64;
            let row = at(row_twist, i);
            j[(row, row)] -= w * kf * kf / z;
            j[(row + 1, row + 1)] -= w * kf * kf / z;
            // the velocity's harmonic k, (k s, −k c), of φ2 and, housing, φ1
            for (col_twist, weight) in [(1, 1.0), (0, hh)] {
                let col = at(col_twist, i);
                j[(row, col + 1)] += damp * v * kf * weight / z;
                j[(row + 1, col)] -= damp * v * kf * weight / z;
                c1[(row, col)] += damp * s * weight / z;
                c1[(row + 1, col + 1)] += damp * s * weight / z;
            }
            // 2λω p_τ of the inertia
            c1[(row, row + 1)] += 2.0 * omega * s * kf / z;
            c1[(row + 1, row)] -= 2.0 * omega * s * kf / z;
            for col in 0..2 * nk {
                j[(row, col)] += torque_on[row_twist] * t.d_cos[i][col] / z;
                j[(row + 1, col)] += torque_on[row_twist] * t.d_sin[i][col] / z;
            }
        }
    }
    // λ² (φst/z) q + λ Δ1 q + J q = 0, as a first-order problem of twice the size
    let inv = z / s;
    let mut a: DMatrix<f64> = DMatrix::zeros(2 * n, 2 * n);
    for r in 0..n {
        a[(r, n + r)] = 1.0;
        for c in 0..n {
            a[(n + r, c)] = -inv * j[(r, c)];
            a[(n + r, n + c)] = -inv * c1[(r, c)];
        }
    }
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    // A half-wave symmetric motion does not couple odd-harmonic perturbations with even ones:
    // two smaller problems
    let sectors: Vec<Vec<usize>> = if mhb.symmetric {
        let odd = |i: usize| ks[(i % per) / 2] % 2 == 1;
        let pick = |want: bool| {
            (0..2 * n)
                .filter(|&i| odd(i % n) == want)
                .collect::<Vec<usize>>()
        };
        vec![pick(true), pick(false)]
    } else {
        vec![(0..2 * n).collect()]
    };
    let mut all: Vec<Complex<f64>> = Vec::new();
    for idx in sectors.into_iter().filter(|i| !i.is_empty()) {
        let sub = DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
        all.extend(crate::model::eigen::eigenvalues(&sub)?);
    }
    // the neutral means, which the basis holds only as their copies at multiples of iω: on
    // the imaginary axis there to within the QR iteration's accuracy on them (about
    // 1e-6 ω near the middle of the basis, 1e-4 ω at its edge)
    let neutral = |e: &Complex<f64>| {
        let k = (e.im / omega).round();
        e.re.abs() <= NEUTRAL * omega && (e.im - k * omega).abs() <= NEUTRAL * omega
    };
    let mut rest: Vec<Complex<f64>> = all.into_iter().filter(|e| !neutral(e)).collect();
    rest.sort_by(|a, b| {
        a.im.abs()
            .total_cmp(&b.im.abs())
            .then(b.re.total_cmp(&a.re))
    });
    rest.truncate(4);
    Some(rest)
}

/// Stable where every meaningful Floquet exponent has a negative real part (beyond round-off,
/// relative to ω); `None` where that cannot be decided. The basis first reaches three past the
/// harmonic the loop's secant stiffness makes resonant (at least [`HILL_HARMONICS`].0); a
/// verdict other than stable is checked again with twice as many, and so on up to the motion's
/// own harmonics (at most [`HILL_HARMONICS`].1): the stiffness of discs that barely slip is far
/// above the secant's, and a basis short of it shows spurious exponents (seen: +0.005 ω with 7
/// harmonics where 13 and more agree on −0.2 ω).
pub fn stability(
    mhb: &Mhb,
    lay: &Layout,
    u: &DVector<f64>,
    omega: f64,
    resonant: usize,
) -> Option<bool> {
    let small = (resonant + 3).max(HILL_HARMONICS.0);
    let large = lay.highest().clamp(HILL_HARMONICS.0, HILL_HARMONICS.1);
    // doubling on the way: the eigenproblem's cost is the cube of the basis, and a basis that
    // reaches the stiffness of the discs already agrees with the largest
    let mut h = small.min(large);
    loop {
        let v = verdict(mhb, lay, u, omega, h);
        if v == Some(true) || h >= large {
            return v;
        }
        h = (2 * h).min(large);
    }
}

fn verdict(mhb: &Mhb, lay: &Layout, u: &DVector<f64>, omega: f64, h: usize) -> Option<bool> {
    let ex = exponents(mhb, lay, u, omega, h)?;
    if ex.is_empty() {
        return None;
    }
    let max_re = ex.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
    let tol = 1e-9 * omega;
    if max_re < -tol {
        Some(true)
    } else if max_re > tol {
        Some(false)
    } else {
        None
    }
}
