//! The structural-friction element (model docs §3): backbones, Masing branches, the steady loop,
//! its describing function and the energy it dissipates.
//!
//! Along a steady loop φ1 = A1 cos θ the Masing increment is 2 f(A1 sin²(θ/2)), which for the √
//! law is linear in sin(θ/2): the loop is smooth in θ, so Gauss–Legendre in θ converges
//! exponentially. The capped law adds one kink, where A1 sin²(θ/2) = φs; it is a node boundary.

use std::f64::consts::PI;
use std::sync::OnceLock;

use super::params::{Backbone, DamperParams, Derived};

/// The friction element of one parameter set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// η3 [rad/(N m)²].
    pub eta3: f64,
    /// Full-slip torque Ms [N m].
    pub ms: f64,
    /// Twist where the √ law reaches Ms \[rad\].
    pub phi_s: f64,
    /// κ = 2√2/(3π√η3) [N m/√rad].
    pub kappa: f64,
    pub backbone: Backbone,
}

impl Friction {
    pub fn new(derived: &Derived, backbone: Backbone) -> Friction {
        Friction {
            eta3: derived.eta3,
            ms: derived.ms,
            phi_s: derived.phi_s,
            kappa: derived.kappa,
            backbone,
        }
    }

    pub fn of(params: &DamperParams, derived: &Derived) -> Friction {
        Friction::new(derived, params.backbone)
    }

    /// First-loading torque f(x) [N m] for a twist x \[rad\]; odd in x.
    pub fn backbone(&self, x: f64) -> f64 {
        let m = (x.abs() / (2.0 * self.eta3)).sqrt();
        let m = match self.backbone {
            Backbone::Microslip => m,
            Backbone::Capped => m.min(self.ms),
        };
        m.copysign(x)
    }

    /// x f'(x) for x ≥ 0: what the amplitude derivative of a branch needs, finite at x = 0.
    fn x_dbackbone(&self, x: f64) -> f64 {
        match self.backbone {
            Backbone::Capped if x >= self.phi_s => 0.0,
            _ => 0.5 * self.backbone(x),
        }
    }

    /// Masing branch through the reversal point (φr, Mr): ascending if `ascending`, else descending.
    pub fn branch(&self, phi: f64, phi_r: f64, m_r: f64, ascending: bool) -> f64 {
        if ascending {
            m_r + 2.0 * self.backbone((phi - phi_r) / 2.0)
        } else {
            m_r - 2.0 * self.backbone((phi_r - phi) / 2.0)
        }
    }

    /// Torque on the steady loop of amplitude A1 at twist φ, on the branch of the given direction.
    pub fn loop_torque(&self, a1: f64, phi: f64, ascending: bool) -> f64 {
        let peak = self.backbone(a1);
        if ascending {
            self.branch(phi, -a1, -peak, true)
        } else {
            self.branch(phi, a1, peak, false)
        }
    }

    /// The descending branch as a function of θ ∈ [0, π] (φ = A1 cos θ).
    fn descending_at(&self, a1: f64, theta: f64) -> f64 {
        let s = (0.5 * theta).sin();
        self.backbone(a1) - 2.0 * self.backbone(a1 * s * s)
    }

    /// ∂/∂A1 of `descending_at` at fixed θ.
    fn descending_da1_at(&self, a1: f64, theta: f64) -> f64 {
        let s = (0.5 * theta).sin();
        (self.x_dbackbone(a1) - 2.0 * self.x_dbackbone(a1 * s * s)) / a1
    }

    /// The closed loop of amplitude A1 as `n` points (φ, M) per branch, descending then ascending.
    pub fn loop_points(&self, a1: f64, n: usize) -> Vec<[f64; 2]> {
        let n = n.max(2);
        let mut pts = Vec::with_capacity(2 * n);
        for i in 0..n {
            let theta = PI * i as f64 / (n - 1) as f64;
            pts.push([a1 * theta.cos(), self.descending_at(a1, theta)]);
        }
        for i in 1..n {
            let theta = PI * i as f64 / (n - 1) as f64;
            pts.push([-a1 * theta.cos(), -self.descending_at(a1, theta)]);
        }
        pts
    }

    /// Peak torque of the steady loop of amplitude A1 [N m].
    pub fn torque_amplitude(&self, a1: f64) -> f64 {
        self.backbone(a1)
    }

    /// Whether the loop of amplitude A1 stays in microslip (its torque never reaches Ms).
    pub fn within_microslip(&self, a1: f64) -> bool {
        a1 <= self.phi_s
    }

    /// θ in (0, π] where a branch of the loop A1 reaches a Masing increment of 2Ms; π if it never does.
    fn slip_angle(&self, a1: f64) -> f64 {
        if a1 <= self.phi_s {
            PI
        } else {
            2.0 * (self.phi_s / a1).sqrt().asin()
        }
    }

    /// Share of the period in which the loop of amplitude A1 is in gross slip (its Masing increment
    /// beyond 2Ms); 0 inside the microslip range.
    pub fn gross_slip_share(&self, a1: f64) -> f64 {
        1.0 - self.slip_angle(a1) / PI
    }

    /// First-harmonic parts (Cm, Sm) [N m] of the steady loop of amplitude A1, in closed form.
    pub fn describing(&self, a1: f64) -> (f64, f64) {
        self.describing_with_derivative(a1).0
    }

    /// (dCm/dA1, dSm/dA1), for Newton's Jacobian.
    pub fn describing_derivative(&self, a1: f64) -> (f64, f64) {
        self.describing_with_derivative(a1).1
    }

    /// ((Cm, Sm), (dCm/dA1, dSm/dA1)) in closed form for either backbone.
    ///
    /// Past φs the capped loop is Ms − 2F sin(θ/2) up to the kink θk, sin(θk/2) = √(φs/A1), and
    /// −Ms after it (F = √(A1/2η3)); integrating that against cos θ and sin θ needs no trigonometry
    /// beyond sin(θk/2). M is continuous at θk, so the kink's motion adds nothing to d/dA1.
    pub fn describing_with_derivative(&self, a1: f64) -> ((f64, f64), (f64, f64)) {
        if self.backbone == Backbone::Microslip || a1 <= self.phi_s {
            let (cm, sm) = self.describing_closed_form(a1);
            return ((cm, sm), (0.5 * cm / a1, 0.5 * sm / a1));
        }
        let f = (a1 / (2.0 * self.eta3)).sqrt();
        let s = (self.phi_s / a1).sqrt();
        let c = (1.0 - s * s).sqrt();
        let (sin_k, cos_k) = (2.0 * s * c, 1.0 - 2.0 * s * s);
        let cos3 = (4.0 * c * c - 3.0) * c;
        let sin3 = (3.0 - 4.0 * s * s) * s;
        // ∫₀^θk sin(θ/2) cos θ dθ and ∫₀^θk sin(θ/2) sin θ dθ
        let i_c = -cos3 / 3.0 + c - 2.0 / 3.0;
        let i_s = s - sin3 / 3.0;
        let k = 2.0 / PI;
        let cm = k * (2.0 * self.ms * sin_k - 2.0 * f * i_c);
        let sm = k * (-2.0 * self.ms * cos_k - 2.0 * f * i_s);
        ((cm, sm), (-k * f * i_c / a1, -k * f * i_s / a1))
    }

    /// Cm = 2κ√A1, Sm = −κ√A1: the √ law's loop (valid for the capped law inside microslip).
    pub fn describing_closed_form(&self, a1: f64) -> (f64, f64) {
        let r = self.kappa * a1.sqrt();
        (2.0 * r, -r)
    }

    /// (dCm/dA1, dSm/dA1) by quadrature of ∂M/∂A1 along the loop, for any backbone.
    pub fn describing_derivative_quadrature(&self, a1: f64) -> (f64, f64) {
        self.quadrature(a1, |f, a, t| f.descending_da1_at(a, t))
    }

    /// Cm, Sm by Gauss–Legendre quadrature of the loop, for any backbone.
    pub fn describing_quadrature(&self, a1: f64) -> (f64, f64) {
        self.quadrature(a1, |f, a, t| f.descending_at(a, t))
    }

    /// (2/π) ∫₀^π g(θ) (cos θ, sin θ) dθ, split at the gross-slip kink: the ascending half of a
    /// symmetric loop mirrors the descending one, so it doubles the half-period integral.
    fn quadrature(&self, a1: f64, g: impl Fn(&Friction, f64, f64) -> f64) -> (f64, f64) {
        let kink = match self.backbone {
            Backbone::Capped => self.slip_angle(a1),
            Backbone::Microslip => PI,
        };
        let (mut c, mut s) = (0.0, 0.0);
        for (lo, hi) in [(0.0, kink), (kink, PI)] {
            if hi - lo <= 0.0 {
                continue;
            }
            let (mid, half) = (0.5 * (hi + lo), 0.5 * (hi - lo));
            for &(x, w) in gauss_legendre() {
                let t = mid + half * x;
                let v = g(self, a1, t) * w * half;
                c += v * t.cos();
                s += v * t.sin();
            }
        }
        (2.0 * c / PI, 2.0 * s / PI)
    }

    /// Work dissipated in one steady cycle of amplitude A1, the loop area ∮ M dφ1 = −π A1 Sm \[J\].
    pub fn energy_per_cycle(&self, a1: f64) -> f64 {
        -PI * a1 * self.describing(a1).1
    }
}

/// Nodes and weights of 24-point Gauss–Legendre on [−1, 1].
pub fn gauss_legendre() -> &'static [(f64, f64)] {
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre_rule(24))
}

/// Gauss–Legendre rule of n points by Newton on Pₙ from Chebyshev-like starts.
pub fn gauss_legendre_rule(n: usize) -> Vec<(f64, f64)> {
    let mut rule = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    rule
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let rule = gauss_legendre_rule(24);
        let sum: f64 = rule.iter().map(|&(_, w)| w).sum();
        assert!((sum - 2.0).abs() < 1e-14);
        // degree 46 is within 2n − 1
        let m: f64 = rule.iter().map(|&(x, w)| w * x.powi(46)).sum();
        assert!((m - 2.0 / 47.0).abs() < 1e-14, "{m}");
    }

    /// The drawn loop runs from (A, f(A)) down to (−A, −f(A)) and back, every point on its
    /// branch by the √ law written out (f(x) = √(x/2η3)), φ = A cos θ at even steps of θ.
    #[test]
    fn the_loop_s_points_close_the_loop_on_its_branches() {
        let d = DamperParams::default().derived().unwrap();
        let f = Friction::new(&d, Backbone::Microslip);
        let sqrt_law = |x: f64| (x.abs() / (2.0 * f.eta3)).sqrt().copysign(x);
        let (a, n) = (2e-5, 9);
        let pts = f.loop_points(a, n);
        assert_eq!(pts.len(), 2 * n - 1);
        let peak = sqrt_law(a);
        let close = |p: [f64; 2], q: [f64; 2]| {
            (p[0] - q[0]).abs() <= 1e-12 * a && (p[1] - q[1]).abs() <= 1e-12 * peak
        };
        assert!(close(pts[0], [a, peak]), "{:?}", pts[0]);
        assert!(close(pts[n - 1], [-a, -peak]), "{:?}", pts[n - 1]);
        assert!(close(pts[2 * n - 2], [a, peak]), "{:?}", pts[2 * n - 2]);
        for (i, p) in pts.iter().enumerate() {
            let (k, down) = if i < n { (i, true) } else { (i - n + 1, false) };
            let theta = PI * k as f64 / (n - 1) as f64;
            let phi = (if down { a } else { -a }) * theta.cos();
            // Masing: M = ±(f(A) − 2 f((A ∓ φ)/2)) on the branch down from A or up from −A
            let m = if down {
                peak - 2.0 * sqrt_law((a - phi) / 2.0)
            } else {
                -peak + 2.0 * sqrt_law((phi + a) / 2.0)
            };
            assert!(close(*p, [phi, m]), "{i}: {p:?} vs {:?}", [phi, m]);
        }
    }

    /// The gross-slip share is the part of the period (uniform in θ = ωt) in which the capped
    /// loop's torque sits at −Ms on the way down: counted here along the loop itself.
    #[test]
    fn the_gross_slip_share_is_the_time_the_capped_loop_sits_at_ms() {
        let d = DamperParams::default().derived().unwrap();
        let f = Friction::new(&d, Backbone::Capped);
        let n = 200_000;
        for ratio in [0.5, 1.0, 1.7, 4.0, 30.0] {
            let a = ratio * f.phi_s;
            let pinned = (0..n)
                .filter(|&i| {
                    let theta = PI * (i as f64 + 0.5) / n as f64;
                    let m = f.loop_torque(a, a * theta.cos(), false);
                    m <= -f.ms * (1.0 - 1e-12)
                })
                .count();
            let counted = pinned as f64 / n as f64;
            let share = f.gross_slip_share(a);
            assert!(
                (share - counted).abs() < 1e-4,
                "A1 = {ratio} φs: {share} vs {counted} counted"
            );
            assert_eq!(f.within_microslip(a), ratio <= 1.0);
        }
    }

    #[test]
    fn masing_branch_from_rest_is_the_backbone_scaled() {
        let d = DamperParams::default().derived().unwrap();
        let f = Friction::new(&d, Backbone::Microslip);
        // a descending branch from (A, f(A)) reaches −f(A) at −A: the loop closes
        let a = 2e-5;
        let m = f.loop_torque(a, -a, false);
        assert!((m + f.backbone(a)).abs() < 1e-12 * f.backbone(a));
        let m = f.loop_torque(a, a, true);
        assert!((m - f.backbone(a)).abs() < 1e-12 * f.backbone(a));
    }
}
