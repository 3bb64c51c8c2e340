//! The physics of the damper: pure f64, no I/O, no GPU, no threads of its own.
//!
//! This page is the model as implemented: the equations, the corrections to the printed paper,
//! the assumptions, what each solver solves and where it is valid. Code cites its sections as
//! "model docs §N". Source: Z. Skup, "Structural friction and viscous damping in a frictional
//! torsion damper" (2001).
//!
//! # §1 The machine
//!
//! A frictional torsion damper on an engine shaft, three inertias: the plunger (housing) I1 on the
//! engine side, the friction discs I2 pressed against it by springs, and a ring I3 floating in
//! silicone oil. Between 1 and 2 acts structural friction (microslip of elastic discs under a
//! uniform pressure, Coulomb's law): the hysteretic torque M. The ring is damped by the oil
//! (linear, coefficient C). The engine torque is M0 cos ωt + Mm.
//!
//! # §2 Equations of motion
//!
//! As printed (eq. 2.1):
//!
//! ```text
//!     I1 φ11'' + M + C (φ22' − φ33') = M0 cos ωt + Mm
//!     I2 φ22'' − M                   = 0
//!     I3 φ33'' − C (φ22' − φ33')     = 0
//! ```
//!
//! In the relative twists φ1 = φ11 − φ22 (across the discs) and φ2 = φ22 − φ33 (across the oil),
//! with p1 = C/I1, n = C/I3, Iz = I1 I2/(I1 + I2), z = M0/I1, B = Mm/I1 (eq. 2.5, corrected: the
//! second line carries M/I2):
//!
//! ```text
//!     φ1'' + p1 φ2' + M/Iz − B = z cos ωt
//!     φ2'' + n  φ2' − M/I2     = 0
//! ```
//!
//! Coupling `printed` (the default) is this system: the oil torque acts between bodies 1 and 3
//! but depends on the velocity of 2 relative to 3. Coupling `housing` is the physically
//! consistent reading (the ring floats in the plunger's oil, torque C(φ11' − φ33') between 1 and
//! 3):
//!
//! ```text
//!     φ1'' + p1 (φ1' + φ2') + M/Iz − B = z cos ωt
//!     φ2'' + n  (φ1' + φ2') − M/I2     = 0
//! ```
//!
//! # §3 The friction torque: a Masing hysteresis
//!
//! With k1 = G h1, k2 = G h2, β = μ p R/6, κ1 = 2β(k1 + k2)/(k1 k2), ν = 3/(2π μ p R³),
//! η3 = κ1 ν²/6 (eq. 2.4), the first-loading curve (backbone) is, odd in x,
//!
//! ```text
//!     f(x) = √(x / 2η3),   x ≥ 0
//! ```
//!
//! Ms = 1/ν = 2π μ p R³/3 is the Coulomb torque of a disc in full slip; f reaches it at
//! φs = κ1/3. After a reversal of φ1' at (φr, Mr) the branch is Mr + 2 f((φ − φr)/2) going up,
//! Mr − 2 f((φr − φ)/2) going down (Masing's rule). The element remembers its reversal points:
//! a branch that reaches the reversal point it started from rejoins the branch that was
//! interrupted there, and the inner loop is forgotten (Madelung's rules). A steady loop of
//! amplitude A1 is eq. 2.3 with its two cancelling terms removed:
//! M = (1/√η3) sgn φ1' (√(A1 + φ1 sgn φ1') − √(A1/2)).
//!
//! Backbone `microslip` (the paper's) grows without bound. Backbone `capped` is
//! f(x) = min(√(x/2η3), Ms) with the same rules: gross slip at ±Ms. With the paper's data the
//! loop torque far exceeds Ms near resonance, so every solution reports whether it stays inside
//! microslip (torque amplitude ≤ Ms).
//!
//! # §4 First-harmonic steady state (the slowly-varying-parameter method)
//!
//! With φ1 = A1 cos θ1, θ1 = ωt − ϕ1, φ2 = A2 cos(θ1 − ϕ2), the first-harmonic parts of M are
//! Cm = 2κ√A1, Sm = −κ√A1 with κ = 2√2/(3π√η3), a torque coefficient (eq. 3.10). The four
//! steady-state equations (3.8, 3.9):
//!
//! ```text
//!     p1 ω A2 cos ϕ2 − Sm/Iz                = z sin ϕ1
//!     −A1 ω² + p1 ω A2 sin ϕ2 + Cm/Iz       = z cos ϕ1
//!     n ω A2 + (Sm cos ϕ2 − Cm sin ϕ2)/I2   = 0
//!     ω² A2  + (Cm cos ϕ2 + Sm sin ϕ2)/I2   = 0
//! ```
//!
//! The last two give sin ϕ2 = A2 h/√A1, cos ϕ2 = A2 g/√A1, A1 = w A2² with δ = κ/I2,
//! g = (nω − 2ω²)/5δ, h = (ω² + 2nω)/5δ, w = g² + h², and eliminating ϕ1 leaves the quartic
//! A2⁴ + b A2³ + e A2² + f = 0 (3.17, 3.18) with α = p1 ω, β1 = κ/Iz,
//! b = −2√w (αh + 2β1 w)/(w² ω²), e = [α² + 5wβ1² + 2αβ1(g + 2h)]/(w² ω⁴), f = −z²/(w² ω⁴).
//! f < 0, so at least one positive root exists, and there can be three: every positive root is
//! reported. The averaged equations before A' = ϕ' = 0 (the slow flow, eq. 3.6) decide the
//! stability of each state by the eigenvalues of their Jacobian.
//!
//! # §4a Energy per cycle
//!
//! Work per period T = 2π/ω of a steady state: the discs dissipate the loop area,
//! ∮ M dφ1 = π |Sm| A1 (microslip); the oil takes ∮ C (φ1' + φ2')² dt for `housing`,
//! π C ω (A1² + A2² + 2 A1 A2 cos ϕ2) in first harmonic, and ∮ C φ2' (φ1' + φ2') dt for
//! `printed`, π C ω (A2² + A1 A2 cos ϕ2), which can be negative: with the paper's data it is
//! for γ above about 1, the printed equations letting the oil feed energy in. Their sum is the
//! engine's work; the mean heat is the work times ω/2π.
//!
//! # §5 Non-dimensional outputs
//!
//! a_i = A_i/φst, φst = M0/k, k = π G d⁴/(32 l) (the shaft's stiffness, which enters this
//! scaling only), γ = ω/ω0, ω0 = √(k/Iz). The paper's Figs. 3–6 plot a1 and a2 against γ.
//!
//! # §6 Data
//!
//! The paper's: h1 = 0.003 m, h2 = 0.006 m, R = 0.08 m, l = 0.015 m, d = 0.055 m,
//! I1 = 0.35 kg m², I2 = 0.09 kg m², I3 = 0.002 kg m², M0 = 100 N m, μ = 0.20,
//! p = 0.6·10⁵ N/m². Assumed here (not given by the paper, marked as assumptions wherever shown):
//! G = 8.0·10¹⁰ Pa (steel), C = 1.0 N m s (the first value of Fig. 4), Mm = 0. The paper's
//! families: Fig. 3 p ∈ {0.8, 1.2, 1.5}·10⁵ N/m², Fig. 4 C ∈ {1.0, 1.3, 2.0} N m s, Fig. 5
//! μ ∈ {0.24, 0.34, 0.44}, Fig. 6 M0 ∈ {120, 200} N m. Its claims about them (amplitudes fall and
//! peaks move right as p, C, μ or M0 grow; a1 an order below a2; a fall towards zero after
//! resonance) are evaluated on the computed curves ([`claims`]), never assumed.
//!
//! # §7 Corrections to the printed paper
//!
//! 1. Eq. 2.5, second line: M/I2 (the paper's f2), not f1 = M/Iz.
//! 2. Eq. 2.3: two printed terms cancel; the loop is the Masing loop of §3.
//! 3. Eq. 3.11: κ = 2√2/(3π√η3) is a torque coefficient; the printed 1/Iz would count Iz twice.
//! 4. Eq. 3.15: δ = κ/I2 (eq. 3.9 divides by I2), not κ/Iz.
//! 5. Eq. 3.12: the term is ω² A1 (ω² A1 − 2αA2 sin ϕ2), not ω² A1² (…).
//! 6. "One from the ten roots": a quartic has four; every positive real root is reported.
//! 7. The list of symbols calls k both the shaft stiffness and G the shear modulus:
//!    k = π G d⁴/(32 l).
//! 8. (Found here.) Eq. 3.25 as printed is a root of the second factor of eq. 3.24, which has no
//!    real root for any of the paper's data; the first factor, which the text names, holds it.
//!
//! # §8 Independent checks (in the tests)
//!
//! The describing function by quadrature equals its closed form; every closed-form root satisfies
//! the four equations; first-harmonic balance reproduces the closed form; the simulation run to
//! steady state is close to harmonic balance (the gap is the one-harmonic error, reported);
//! μ and p enter only through μp; Mm leaves the microslip amplitudes unchanged; the loop area
//! equals π |Sm| A1; multi-harmonic balance agrees with the simulation.
//!
//! # §9 The mean engine torque Mm
//!
//! Summing the equations of motion, with Mm ≠ 0 the whole drivetrain accelerates on average at
//! ᾱ = Mm/(I1 + I2 + I3). In a steady state every body shares it, so the mean friction torque is
//! M̄ = I2 ᾱ = Mm I2/(I1 + I2 + I3) (both couplings), and the ring lags in its oil at a constant
//! mean slip rate (φ2' averages I3 ᾱ/C for `printed`): φ2 drifts, so its harmonics are taken from
//! the velocity. Masing loops keep their shape wherever they are centred, so with the microslip
//! backbone Mm moves the loop to M̄ and leaves the amplitudes unchanged. With the cap, a loop
//! centred at M̄ reaches ±Ms asymmetrically; where it reaches gross slip on one side more than
//! the other the discs ratchet: a net slip every period, φ1 drifting at a constant mean rate
//! while velocities and torque stay periodic. Where M̄ ≥ Ms the discs cannot carry the mean
//! torque and there is no steady state at all.
//!
//! # §10 The solvers and where each is valid
//!
//! - [`closed_form`]: the quartic of §4, every positive root, `printed` + `microslip` only
//!   (exact there for the first harmonic). Each root is checked in the four equations.
//! - [`harmonic`]: first-harmonic balance for both couplings and backbones (Newton on the four
//!   equations, the describing function in closed form for both backbones), with the slow flow's
//!   stability. It ignores Mm, which is right for `microslip` and for a capped loop that stays
//!   inside ±Ms around M̄; where a capped loop with a mean torque reaches gross slip it refuses
//!   the point (the discs ratchet) and names the solvers that can.
//! - [`mhb`]: multi-harmonic balance, both couplings and backbones, the mean torque included
//!   (the ring's drift, the loop's level, ratcheting discs): every harmonic up to H, the friction
//!   torque by the element played along the motion with its reversals located on it, H chosen
//!   per point to a tolerance (or fixed), stability by Hill's method (a verdict other than
//!   stable checked by a bounded simulation started on the motion). Valid wherever the motion
//!   is periodic (up to the drifts); it agrees with the simulation within a fraction of a
//!   percent where the one-harmonic solvers are off by up to 25 % (75 % with the cap). Where the
//!   mean friction torque reaches Ms it refuses the parameter set (no steady state).
//! - [`continuation`]: pseudo-arclength in γ over any residual, shared by the balance solvers;
//!   jump regions give all their branches.
//! - [`time_domain`]: the equations of motion integrated from rest (or from a given motion) to a
//!   periodic steady state, the element with its memory: the reference the others are checked
//!   against, valid everywhere, including ratcheting.
//!
//! The one-harmonic solvers are approximations: their error against the simulation is measured
//! and reported (the README gives the figures), not hidden. Every solution any solver reports
//! has passed its own residual check (‖F‖ ≤ 10⁻⁸ over the excitation); a point without one says
//! why.

pub mod band_scan;
pub mod batches;
pub mod claims;
pub mod closed_form;
pub mod continuation;
pub mod eigen;
pub mod fourier;
pub mod friction;
pub mod grid;
pub mod harmonic;
pub mod hysteresis;
pub mod map;
pub mod mhb;
pub mod objective;
pub mod ode;
pub mod optimize;
pub mod params;
pub mod search;
pub mod shards;
pub mod solver;
pub mod steady;
pub mod sweep;
pub mod time_domain;

pub use params::{Backbone, Coupling, DamperParams, Derived, KEYS, Key};

/// A number as a user reads it: plain where that is short, else in scientific notation (an f64's
/// `Display` writes 1e300 with 301 digits).
pub fn short(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `msg` with every decimal number of more than 20 characters (a parser's echo of 1e300 has
/// 301) rewritten as [`short`] writes it, so a message stays one readable line.
pub fn tidy_numbers(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        let mut end = tail
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(tail.len());
        // a fraction belongs to the number
        if tail[end..].starts_with('.') {
            let frac = &tail[end + 1..];
            let digits = frac
                .find(|c: char| !c.is_ascii_digit())
                .unwrap_or(frac.len());
            if digits > 0 {
                end += 1 + digits;
            }
        }
        let number = &tail[..end];
        match number.parse::<f64>() {
            Ok(v) if number.len() > 20 => out.push_str(&short(v)),
            _ => out.push_str(number),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// A computed number in a message: four significant digits.
pub fn approx(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if (1e-3..1e6).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let t = format!("{v:.decimals$}");
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    } else {
        format!("{v:.3e}")
    }
}

/// Why the model cannot answer; every message names what the user can change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("unknown parameter '{0}' (known: p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g)")]
    UnknownKey(String),
    #[error("{key} = {} is outside its allowed range {range}", short(*value))]
    OutOfRange {
        key: &'static str,
        value: f64,
        range: String,
    },
    #[error("{0}")]
    Malformed(String),
    #[error("unknown {what} '{value}' (allowed: {allowed})")]
    UnknownVariant {
        what: &'static str,
        value: String,
        allowed: &'static str,
    },
    #[error("{0}")]
    Degenerate(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    NoSolution(String),
    /// The parameters describe a damper without any steady state (told from them alone).
    #[error("{0}")]
    NoSteadyState(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_in_messages_are_shortened_and_the_rest_kept() {
        let huge = format!("{}", 1.5e300);
        assert_eq!(huge.len(), 301);
        let tiny = format!("{}", -3.25e-81);
        assert_eq!(
            tidy_numbers(&format!("value `{huge}` and `{tiny}`, expected usize")),
            "value `1.5e300` and `-3.25e-81`, expected usize"
        );
        // ordinary numbers, versions and dates are left alone
        for plain in [
            "line 3, column 14",
            "0.6 10⁵ N/m² at γ = 0.955",
            "v1.2.3",
            "2024-05-27",
            "",
        ] {
            assert_eq!(tidy_numbers(plain), plain);
        }
        assert_eq!(
            tidy_numbers("12345678901234567890123"),
            "1.2345678901234568e22"
        );
    }
}
