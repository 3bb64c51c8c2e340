//! Stability by Hill's method: a perturbation e^{λt} p(ωt) of the periodic motion, p a Fourier
//! series, turns the balance's Jacobian into the quadratic eigenproblem
//! (λ² Δ2 + λ Δ1 + J) q = 0, where J is the Jacobian in the perturbation's harmonics (the
//! friction torque's part by AFT, as if the perturbation were periodic: the usual quasi-static
//! reading of a hysteretic element), Δ1 holds the 2ω∂τ of the inertia and the oil's damping,
//! Δ2 the inertia. The basis holds every harmonic up to [`HILL_HARMONICS`] of both twists, even
//! ones too, so that instabilities that break the motion's symmetry show (for a half-wave
//! symmetric motion the odd and even ones decouple: two smaller problems), but no mean: the
//! means of φ1 and φ2 are neutral (the ring's angle is free and a Masing loop can sit anywhere)
//! and would only add exponents at zero. The ring's free angle still shows, exactly, as the
//! pair ±ikω of each harmonic k; those rows are split off before the eigenvalues are computed
//! (a quarter of the rows, see `without_ring_turns`).
//!
//! Sorting: each Floquet exponent appears with copies shifted by multiples of iω, accurate near
//! the middle of the basis and spurious near its edges (with the hysteretic element some of
//! those have positive real parts from twice the frequency on); the physically meaningful ones
//! are the four (two twists, second order) of smallest |Im λ|.

use nalgebra::{Complex, DMatrix, DVector};

use super::aft::{self, Basis};
use super::{Layout, LinearTerms, Mhb};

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
    let mut all: Vec<Complex<f64>> = Vec::new();
    for (m, turns) in sectors(mhb, lay, u, omega, harmonics)? {
        all.extend(crate::numerics::eigen::eigenvalues(&without_ring_turns(
            m, &turns,
        ))?);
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

/// The first-order matrices of the eigenproblem, one a symmetry sector, each with where the
/// ring's coefficients sit in it; `None` where an entry is not finite.
fn sectors(
    mhb: &Mhb,
    lay: &Layout,
    u: &DVector<f64>,
    omega: f64,
    harmonics: usize,
) -> Option<Vec<(DMatrix<f64>, Vec<RingTurn>)>> {
    let d = &mhb.derived;
    let h = lay.highest().min(harmonics);
    // every harmonic up to h, no mean: the perturbation need not be half-wave symmetric
    let hill = Layout {
        ks: (1..=h).collect(),
        mean: false,
    };
    let ks = &hill.ks;
    let nk = ks.len();
    let n = hill.dim();
    let (x1, regime) = mhb.motion_of(lay, u);
    let basis: Vec<Basis> = ks
        .iter()
        .flat_map(|&k| [Basis::Cos(k), Basis::Sin(k)])
        .collect();
    let t = aft::torque(&mhb.friction, d.phi_st, &x1, regime, ks, &basis, false);
    let (s, z, hh) = (d.phi_st, d.z, mhb.housing());
    let i2 = mhb.params.i2;
    let mut j: DMatrix<f64> = DMatrix::zeros(n, n);
    let mut c1: DMatrix<f64> = DMatrix::zeros(n, n);
    // the balance's own linear terms: J's part at the motion's harmonics
    let lin = LinearTerms::at(mhb, omega);
    for (i, &k) in ks.iter().enumerate() {
        lin.add_to(&mut j, k as f64, hill.at(0, i), hill.at(1, i));
    }
    let damping = [d.p1, d.n];
    // the torque acts on twist 1's rows as +M/Iz, on twist 2's as −M/I2
    let torque_on = [1.0 / d.iz, -1.0 / i2];
    for row_twist in 0..2 {
        let damp = damping[row_twist];
        for (i, &k) in ks.iter().enumerate() {
            let kf = k as f64;
            let row = hill.at(row_twist, i);
            // the oil's damping of the perturbation's rate, of φ2 and, housing, φ1
            for (col_twist, weight) in [(1, 1.0), (0, hh)] {
                let col = hill.at(col_twist, i);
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
        let odd = |i: usize| ks[(i % (2 * nk)) / 2] % 2 == 1;
        let pick = |want: bool| {
            (0..2 * n)
                .filter(|&i| odd(i % n) == want)
                .collect::<Vec<usize>>()
        };
        vec![pick(true), pick(false)]
    } else {
        vec![(0..2 * n).collect()]
    };
    let sectors = sectors.into_iter().filter(|i| !i.is_empty()).map(|idx| {
        let sub = DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
        // the ring's turning pairs of each harmonic in this sector, in its own indices (`idx`
        // ascends)
        let local = |g: usize| idx.binary_search(&g).ok();
        let turns: Vec<RingTurn> = ks
            .iter()
            .enumerate()
            .filter_map(|(i, &k)| {
                let q = hill.at(1, i);
                Some(RingTurn {
                    qc: local(q)?,
                    qs: local(q + 1)?,
                    pc: local(n + q)?,
                    ps: local(n + q + 1)?,
                    rate: k as f64 * omega,
                })
            })
            .collect();
        (sub, turns)
    });
    Some(sectors.collect())
}

/// Where the ring's harmonic-k coefficients sit in a sector's first-order matrix (cos and sin,
/// displacement q and rate p), and kω [1/s].
struct RingTurn {
    qc: usize,
    qs: usize,
    pc: usize,
    ps: usize,
    rate: f64,
}

/// The matrix less the exponents of the ring turning as a whole. Nothing holds the ring's angle
/// (its oil acts on its rate, the friction on φ1 alone), so a constant turn of φ2 is a motion:
/// in the perturbation's basis, its harmonic-k coefficients turning at kω, the exponents ±ikω
/// exactly, for every k. They span the invariant plane (e_qc + kω e_ps, e_qs − kω e_pc), which
/// two plane rotations turn into the coordinates qc and qs; those rows and columns then split
/// off, and the rest holds every other exponent. The pair is discarded as neutral anyway, and
/// without it the eigenproblem has three quarters of the rows: (3/4)³ of the work. A harmonic
/// whose plane is not invariant to round-off (never seen) keeps its rows.
fn without_ring_turns(mut m: DMatrix<f64>, turns: &[RingTurn]) -> DMatrix<f64> {
    // the similarity Gᵀ M G with G rotating e_a into c e_a + s e_b
    let rotate = |m: &mut DMatrix<f64>, a: usize, b: usize, c: f64, s: f64| {
        for r in 0..m.nrows() {
            let (x, y) = (m[(r, a)], m[(r, b)]);
            m[(r, a)] = c * x + s * y;
            m[(r, b)] = -s * x + c * y;
        }
        for col in 0..m.ncols() {
            let (x, y) = (m[(a, col)], m[(b, col)]);
            m[(a, col)] = c * x + s * y;
            m[(b, col)] = -s * x + c * y;
        }
    };
    let scale = m.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    let mut dropped = vec![false; m.nrows()];
    for t in turns {
        let norm = t.rate.hypot(1.0);
        rotate(&mut m, t.qc, t.ps, 1.0 / norm, t.rate / norm);
        rotate(&mut m, t.qs, t.pc, 1.0 / norm, -t.rate / norm);
        let plane = [t.qc, t.qs];
        let invariant = (0..m.nrows())
            .filter(|r| !plane.contains(r))
            .all(|r| plane.iter().all(|&c| m[(r, c)].abs() <= 1e-12 * scale));
        if invariant {
            dropped[t.qc] = true;
            dropped[t.qs] = true;
        }
    }
    let keep: Vec<usize> = (0..m.nrows()).filter(|&i| !dropped[i]).collect();
    DMatrix::from_fn(keep.len(), keep.len(), |r, c| m[(keep[r], keep[c])])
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mhb::MhbSettings;
    use crate::model::params::{Backbone, Coupling, DamperParams};
    use crate::numerics::eigen::eigenvalues;

    #[test]
    fn the_ring_s_turning_pairs_split_off_and_leave_every_other_exponent() {
        let paper = DamperParams::default();
        let housing = DamperParams {
            coupling: Coupling::Housing,
            ..paper
        };
        let ratcheting = DamperParams {
            backbone: Backbone::Capped,
            mm: 25.0,
            ..paper
        };
        // two symmetry sectors (no mean torque), and one with the mean torque
        for (p, gamma) in [
            (&paper, 0.5),
            (&paper, 0.08),
            (&housing, 0.9),
            (&ratcheting, 0.6),
        ] {
            let mhb = Mhb::new(p, MhbSettings::default()).unwrap();
            let (_, found) = mhb.solve_at(gamma);
            let s = &found[0];
            let omega = gamma * mhb.derived.omega0;
            let all = sectors(&mhb, &s.lay, &s.u, omega, 9).unwrap();
            assert_eq!(all.len(), if mhb.symmetric { 2 } else { 1 });
            for (m, turns) in all {
                let full = eigenvalues(&m).unwrap();
                let reduced = eigenvalues(&without_ring_turns(m.clone(), &turns)).unwrap();
                // every plane split off
                assert!(!turns.is_empty());
                assert_eq!(reduced.len(), full.len() - 2 * turns.len(), "γ = {gamma}");
                let scale = full.iter().map(|e| e.norm()).fold(0.0, f64::max);
                // each exponent left is one of the whole matrix's...
                let mut matched = vec![false; full.len()];
                for e in &reduced {
                    let (j, d) = full
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| !matched[*j])
                        .map(|(j, f)| (j, (f - e).norm()))
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                        .unwrap();
                    assert!(d < 1e-9 * scale, "γ = {gamma}: {e} is {d:.1e} off");
                    matched[j] = true;
                }
                // ...and those split off are the ring's turns, ±ikω
                for (f, _) in full.iter().zip(&matched).filter(|(_, m)| !**m) {
                    let d = turns
                        .iter()
                        .map(|t| f.re.hypot(f.im.abs() - t.rate))
                        .fold(f64::MAX, f64::min);
                    assert!(d < 1e-9 * scale, "γ = {gamma}: {f} is no ring turn");
                }
            }
        }
    }
}
