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
//! resonance) are evaluated on the computed curves ([`crate::study::claims`]), never assumed.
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
//!    With that factor the paper's route (shift, resolvent cubic by Cardano, Newton polish)
//!    agrees with the robust solver to 10⁻⁹ for γ ≤ 100, and breaks down by cancellation above
//!    γ ≈ 300 (`tests/closed_form.rs`).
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
//! - [`crate::numerics::continuation`]: pseudo-arclength in γ over any residual, shared by the balance solvers;
//!   jump regions give all their branches.
//! - [`time_domain`]: the equations of motion integrated from rest (or from a given motion) to a
//!   periodic steady state, the element with its memory: the reference the others are checked
//!   against, valid everywhere, including ratcheting.
//!
//! The one-harmonic solvers are approximations: their error against the simulation is measured
//! and reported (§13 gives the figures), not hidden. Every solution any solver reports
//! has passed its own residual check (‖F‖ ≤ 10⁻⁸ over the excitation); a point without one says
//! why.
//!
//! Accepted values: one table in `params.rs`, shared by the command line, state files, links and
//! the panel; anything else is refused with a message naming the key and its range.
//!
//! | key | symbol | meaning | unit | accepted | paper |
//! |---|---|---|---|---|---|
//! | `p` | p | unit pressure between the discs | N/m² | [10², 10⁸] | 6·10⁴ |
//! | `mu` | μ | friction coefficient | – | [10⁻³, 2] | 0.2 |
//! | `c` | C | viscous damping of the ring | N m s | [0, 10⁵] | 1 (assumed) |
//! | `m0` | M0 | amplitude of the engine torque | N m | [10⁻², 10⁶] | 100 |
//! | `mm` | Mm | mean engine torque | N m | [−10⁶, 10⁶] | 0 (assumed) |
//! | `r` | R | outer radius of the discs | m | [10⁻³, 2] | 0.08 |
//! | `h1` | h1 | thickness of the discs | m | [10⁻⁵, 0.5] | 0.003 |
//! | `h2` | h2 | thickness of the plunger | m | [10⁻⁵, 0.5] | 0.006 |
//! | `l` | l | length of the shaft | m | [10⁻⁴, 10] | 0.015 |
//! | `d` | d | diameter of the shaft | m | [10⁻⁴, 2] | 0.055 |
//! | `i1` | I1 | inertia of the plunger | kg m² | [10⁻⁶, 10⁴] | 0.35 |
//! | `i2` | I2 | inertia of the discs | kg m² | [10⁻⁶, 10⁴] | 0.09 |
//! | `i3` | I3 | inertia of the ring | kg m² | [10⁻⁶, 10⁴] | 0.002 |
//! | `g` | G | shear modulus | Pa | [10⁸, 10¹²] | 8·10¹⁰ (assumed) |
//! | γ | ω/ω0 | frequency ratio | – | [10⁻⁴, 10⁴], at most 10⁶ points | 0.05–5 |
//!
//! Besides, the set as a whole must give a static twist φst = M0/k of at most 0.01 rad (a model of
//! small elastic twists) and derived quantities that an f64 carries.
//!
//! # §11 How it is solved
//!
//! - Closed form (`closed_form.rs`): with X = √A1 the quartic 3.17 becomes
//!   X²[(ω²X − q)² + r²] = z², scaled to P(Y) = Y²[(Y − a)² + c²] − 1. P′'s positive zeros are
//!   known in closed form, so each of up to three positive roots sits alone in a monotone bracket;
//!   safeguarded Newton finds it to round-off from γ = 10⁻³ to 10³.
//! - Harmonic balance (`harmonic.rs`): Newton with an analytic Jacobian on the four
//!   first-harmonic equations in Cartesian unknowns, which are the fixed points of the averaged
//!   slow flow; its Jacobian's eigenvalues give stability. The capped backbone's describing
//!   function has a closed form too (checked against Gauss–Legendre quadrature split at the
//!   gross-slip kink).
//! - Continuation (`continuation.rs`): pseudo-arclength in γ from every solution at the low end;
//!   folds are where the tangent's γ part changes sign, so jump regions give all their branches.
//!   It is written once over a residual interface and serves both balances.
//! - Multi-harmonic balance (`mhb/`): the Fourier coefficients of φ1 and φ2 up to harmonic H (odd
//!   ones where Mm = 0 makes the motion half-wave symmetric; every one, plus the ring's drift rate
//!   and the loop's level or the discs' ratchet, where it does not), the Galerkin equations
//!   divided by the excitation, so that H = 1 is first-harmonic balance (equal to 10⁻⁹, tested).
//!   The friction torque is found by alternating frequency–time, but not on time samples: the
//!   reversals of φ1 are located on the motion itself (zeros of its derivative), the element with
//!   its memory (Masing branches, Madelung's rules for inner loops, gross slip) is played over the
//!   period from an anchor where its memory is known, and each smooth piece between reversals,
//!   rejoins and onsets of gross slip is integrated by Gauss–Legendre (for a half-wave symmetric
//!   motion only the half period from the maximum to the minimum: the other half mirrors it). So
//!   the loop's corners fall where they are (uniform sampling leaves a 6·10⁻⁵ error in the first
//!   harmonic at 2048 samples even for H = 1). The Jacobian is analytic, through the same pieces
//!   (the √ law's unbounded stiffness at a reversal meets a twist increment that vanishes as fast:
//!   one bounded quotient). Newton at each γ, with H chosen per point (`--mhb-tol`, the command
//!   line's docs); continuation traces the branches at three harmonics and each grid point is
//!   polished from its neighbour's solution (the parabola through the last three predicts it), 16
//!   points a chunk, a few chunks a core at a time. Stability by Hill's method: the eigenvalues of
//!   the quadratic Floquet eigenproblem built from the balance's Jacobian in a basis of 4 to 25
//!   harmonics (our own balanced Hessenberg QR, `numerics/eigen.rs`, after the ring's free turning, the
//!   exact pairs ±ikω, is split off by plane rotations: a quarter fewer rows), the physically
//!   meaningful exponents the four of smallest |Im λ|. A verdict other than stable is checked in
//!   the time domain: where the simulation started on the solution's first harmonics (at most 200
//!   periods of at most 5000 steps) settles on the same motion, within 2 %, the solution is stable
//!   (Hill's reading of the friction element can show instabilities no motion has; see §13);
//!   where it has not settled, "unstable" stands only if its gap to the motion grew by half from
//!   the run's first quarter, and the verdict is otherwise unknown (`null`). A
//!   point Newton cannot close says why (`"why"`) after a bounded number of tries: Newton stops
//!   where eight iterations do not lower the residual by a tenth, and two failures in a row end
//!   the choice of H.
//! - Time domain (`time_domain.rs`): Dormand–Prince 5(4) with dense output on the reduced
//!   equations, in variables scaled by φst and ωt. The friction element keeps its reversal points
//!   (`hysteresis.rs`, Masing branches with Madelung's rules); each reversal and each rejoin of an
//!   earlier branch is located on the interpolant and the step is cut there. A reversal counts
//!   once the velocity against the branch exceeds a dead band of 10⁻⁷ ω φst: below it the √ law's
//!   unbounded stiffness at a turning point makes the motion chatter. Results do not depend on the
//!   dead band (tested from 10⁻⁹ to 10⁻⁶). A run has settled when the first harmonics change by
//!   less than 10⁻⁶ a period and what is left of a geometric approach is as small, or, after 100
//!   periods, when they stay within a tenth of that around where the calm began (events located
//!   to round-off scatter the amplitudes by 10⁻⁸–10⁻⁷ a period, which used to keep such a run
//!   going to its limit).
//!
//! # §12 What the simulation shows
//!
//! The one-harmonic curves are only an approximation. With the paper's data the simulated a1
//! differs from the closed form by 34 % at γ = 0.5 (φ1 carries an 11 % third harmonic there), by
//! 3–4 % around the peak (γ = 0.8–1.0) and by 0.5 % at γ = 2; a2, the larger amplitude, is within
//! 3 % everywhere tested. In a jump region (a heavy ring in very viscous oil) the slow flow makes
//! the middle branch a saddle and the upper one lose stability through a Hopf point near its fold:
//! amplitude-modulated motion rather than a steady state there. The simulation, started on the
//! upper branch (`Start::Harmonic`), agrees in kind but not in place (I3 = 1 kg m², C = 1000 N m s,
//! jump region γ ≈ 0.39–0.82, the slow flow's Hopf point at γ ≈ 0.62): it stays on the branch,
//! within 2.5 %, down to γ = 0.56 (converging ever more slowly as γ falls: 250 periods at 0.62,
//! 1345 at 0.56), beats without settling at 0.54–0.55, and falls to the lower branch at 0.53 and
//! below. The averaged method puts the loss of stability about 0.07 too high in γ.
//!
//! # §13 How accurate the curves are
//!
//! Worst relative gap of a1 and a2 to the time-domain simulation (run to a periodic steady state)
//! over 40 log-spaced γ from 0.05 to 5, `printed` coupling, paper's data otherwise, by the number
//! of harmonics H (the last column: H chosen per point, `--mhb-tol 1e-3`):
//!
//! | H | 1 | 3 | 5 | 7 | 9 | 11 | 15 | per point |
//! |---|---|---|---|---|---|---|---|---|
//! | microslip (the paper's) | 25.4 % | 8.0 % | 4.2 % | 2.7 % | 1.5 % | 1.1 % | 0.66 % | 0.27 % |
//! | capped | 74 % | 39 % | 25 % | 17 % | 12 % | 8.8 % | 4.9 % | 0.17 % |
//!
//! H = 1 is the one-harmonic answer (the closed form, first-harmonic balance). Above γ ≈ 0.4 seven
//! harmonics are enough; below, the superharmonic resonances of the main peak (γr ≈ 0.955) at
//! γr/3, γr/5, … need a harmonic near γr/γ, so the H a point needs grows like 1/γ (33 at
//! γ = 0.05), and with the cap's sharp corners faster still (81, the most allowed, at γ = 0.05).
//! Where the discs both stick and slip, the first harmonic converges in H far more slowly than the
//! highest harmonics shrink (with p = 8·10⁴ N/m² at γ = 0.163, 23 harmonics whose highest carry
//! 10⁻³ of the first left a1 2.7 % below the simulation), so with the cap H also grows until the
//! first harmonic changes by less than 5·tol from two thirds as many harmonics and by less than
//! 20·tol from half as many (the error is not monotone in H, below, and one comparison alone can
//! fall where it crosses zero: with two thirds alone three points per coupling, of Fig. 3's
//! p = 8·10⁴ N/m² and Fig. 5's μ = 0.24 between γ = 0.08 and 0.29, were 1.0–1.3 % off). With
//! `housing` coupling the chosen H gives 0.27 % (microslip) and 0.25 % (capped). Over every curve
//! of every figure family (12 curves, 40 γ each, both couplings), the worst gap is 0.40 % with the
//! microslip law and 0.86 % with the cap, with an answer at every point (at p = 8·10⁴ N/m²,
//! γ = 0.056, Newton closes every step of four harmonics from 41 to 121 but not the jump from 45
//! to 67 that the harmonic choice takes; a step up that fails is now halved, from the last
//! solution that converged, and the point is 0.56 % off at 71 harmonics where it had no answer).
//! With the cap and a mean torque (Mm = 25 and 45 N m, ratcheting discs, γ 0.3–1.5) a1, a2 and
//! the drift per period agree with the simulation within 0.14 %, 0.04 % and 0.16 %; there
//! first-harmonic balance, which ignores Mm, gave an a2 2.3 times the simulation's (it now refuses
//! such points).
//!
//! Stability. In the jump region of §12, Hill's method puts the upper branch's loss of stability
//! between γ = 0.50 and 0.53; the simulation stays on the branch down to 0.56, beats without
//! settling at 0.54–0.55 and falls off at 0.53; the averaged slow flow says 0.62. Below the jump
//! region, though, Hill's method alone is wrong in that case: over its 12 family curves (40 γ
//! each), 72 points (all but three between γ ≈ 0.07 and 0.26; two at γ ≈ 4.4–5 with C = 1 N m s,
//! one at 0.47) were called unstable where the simulation from rest settles onto the same motion
//! within 2 %. There a pair of exponents near (+0.60 ± 0.92i)ω appears once the basis reaches the
//! resonant harmonic (15 at γ = 0.15) and does not move as the basis grows to 33 harmonics: Hill's
//! reading of the friction element (its torque's Jacobian taken as if the perturbation were
//! periodic) does not hold for that motion. With the check in the time domain (§11) one point is
//! left (γ = 0.47, whose lower branch the simulation from rest reaches only after 197 periods);
//! the verdicts in the jump region itself are unchanged. Where the simulation does not settle (35
//! points there, all with the heavy ring's slow decay: after 5000 periods it sits on the balance's
//! motion to four digits) Hill says stable. Over the figure families of the paper's data no
//! verdict contradicts the simulation. Far above the resonance (the paper's data at γ = 10³ and
//! 10⁴) Hill's method reads an exponent of +0.008 ω and +0.002 ω, yet the simulation started on
//! the motion keeps a1 within 2·10⁻⁴ over 800 periods while a lightly damped slow mode beats in
//! a2 (a gap of 6–8 % and 17–18 % that neither grows nor settles): the verdict there is `null`.
//!
//! The first harmonic's slow convergence with the cap is not monotone either. With
//! p = 8·10⁴ N/m² at γ = 0.080 (simulation a1 = 2.3249, the same to 5·10⁻⁵ with 8 times the
//! samples and a hundredth of the step tolerance) the balance gives 2.289, 2.300, 2.323, 2.333
//! and 2.339 for H = 31, 41, 51, 57 and 77: φ1 has five turns a half period in the simulation,
//! and the truncated series has seven to eleven for H = 13 to 45 (spurious small inner loops,
//! which the √ law's stiffness at a reversal magnifies) and five from H = 51 on, with its last
//! small loop larger than the simulation's. With Fig. 5's μ = 0.24 at γ = 0.294 the error is
//! +0.84 %, +1.26 %, +0.73 %, +0.14 % and +0.02 % at H = 9, 13, 15, 29 and 41: from two thirds as
//! many harmonics (9) the change at 13 is only 0.42 %, from half as many (7) it is 3.3 %. With
//! both checks the three points above take H = 29, 35 and 81 and are 0.14 %, 0.72 % and 0.50 %
//! off.
//!
//! How sure each multi-harmonic answer is. Every multi-harmonic answer carries an
//! `error_estimate` (`Mhb::error_estimate` says how it is made). Against the simulation at every
//! family point (12 curves × 40 log γ, `tests/mhb.rs`) it bounds the gap of a1 and a2 at
//!
//! | coupling, backbone | points | bounded | worst gap | median estimate |
//! |---|---|---|---|---|
//! | printed, microslip | 480 | 96.0 % | 0.40 % | 0.32 % |
//! | printed, capped | 480 | 97.1 % | 0.86 % | 0.36 % |
//! | housing, microslip | 480 | 96.0 % | 0.40 % | 0.32 % |
//! | housing, capped | 480 | 96.0 % | 0.86 % | 0.32 % |
//!
//! The first-harmonic solvers' answers in a sweep or a figure carry one too: the same motion
//! solved again by multi-harmonic balance with 7 harmonics, from the first harmonic, and twice
//! the change taken (`Mhb::first_harmonic_error`; a fraction of a millisecond a state, not made
//! for the states a band scan passes over). On the same points it bounds the first harmonic's
//! gap at 97.5 % (both couplings, √ law; median gap 1.7 %, median estimate 3.7 %) and 99.2 %
//! and 99.0 % (capped, printed and housing; median gap 4.1 % and 4.7 %, estimate 6.8 % and
//! 8.6 %). Where Newton closes at none of 7, 9 and 5 harmonics it gives `null`.
//!
//! # §14 Several engine orders at once
//!
//! An engine's torque is a sum of orders, M(α) = M0 Σ_j r_j cos(N_j α + ψ_j) (+ Mm) over the
//! crank angle α = Ω t ([`engine`]). At a constant speed, with every N_j a multiple of 0.5, the
//! orders share a base ν (the largest order each is a whole multiple of; 0.5 with half orders,
//! a period of two revolutions), and the steady motion is periodic in ν α. Multi-harmonic
//! balance solves it at ω = ν Ω with the excitation z r_j (cos ψ_j cos kτ − sin ψ_j sin kτ) on
//! harmonic k = N_j/ν ([`mhb::Mhb::with_orders`]); one order of amplitude M0 and phase 0 is the
//! paper's system exactly (the same residual and Jacobian bit for bit). Where a driven harmonic
//! is even the motion is not half-wave symmetric, so every harmonic and the mean unknowns are
//! kept even with Mm = 0: the loop's level σ is then set by the mean balance, and with the cap
//! a lopsided motion can make the discs ratchet with no mean torque at all (measured on the
//! engine preset under the four-cylinder's orders 2, 4, 6 and confirmed by the simulation). The
//! harmonic choice measures its tolerances against the weakest driven order's amplitude (at
//! least 3 % of the strongest's), so each order is resolved to the tolerance of itself.
//!
//! Beside it, each order alone (its own torque, the others off) by the single-order balance,
//! and the **linear estimate**: those motions added with their phases (each with its own
//! harmonics, so order 2's third harmonic lands on order 6). With a friction loop the two
//! differ: the loop is driven by the whole motion. Checked against the simulation run at a
//! constant speed under the same orders, order-tracked over whole periods of the base
//! (`time_domain::runup::held`): at 20 speeds from 1 000 to 6 000 rpm every order's a1 and a2
//! and the half peak-to-peak twist agree within 0.44 % (√ law) and 0.10 % (capped).
//! [`engine_steady`] sweeps the speeds. An order's torque may change with speed (a table of
//! [rpm, N m] points, [`engine::TorqueTable`]): each speed is then solved under the torques
//! there, each order alone at its own, and a run-up's excitation follows the table as the
//! speed ramps (checked against the simulation held at each speed, and a slow run-up against
//! the steady answers, within 1 %).

pub mod closed_form;
pub mod engine;
pub mod engine_steady;
pub mod friction;
pub mod grid;
pub mod harmonic;
pub mod hysteresis;
pub mod mhb;
pub mod params;
pub mod solver;
pub mod solver_api;
pub mod steady;
pub mod time_domain;

pub use params::{Backbone, Coupling, DamperParams, Derived, KEYS, Key};

/// Why the model cannot answer; every message names what the user can change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("unknown parameter '{0}' (known: p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g)")]
    UnknownKey(String),
    #[error("{key} = {} is outside its allowed range {range}", crate::format::short(*value))]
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

impl From<crate::numerics::NoSolution> for ModelError {
    fn from(e: crate::numerics::NoSolution) -> Self {
        ModelError::NoSolution(e.0)
    }
}
