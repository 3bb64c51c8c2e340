//! Dormand–Prince 5(4) with its 4th-order dense output (Hairer, Nørsett & Wanner, II.5/II.6):
//! one step at a time, so the caller can locate events on the interpolant and restart.

/// Dimension of the systems integrated here.
pub const N: usize = 4;
pub type State = [f64; N];

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights minus the embedded 4th-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// One step's result: the new state, its scaled error and what the interpolant needs.
#[derive(Clone, Copy, Debug)]
pub struct Step {
    pub t0: f64,
    pub h: f64,
    pub y1: State,
    /// Derivative at the step's end (first stage of the next step).
    pub f1: State,
    /// RMS error relative to atol + rtol |y|; ≤ 1 is acceptable.
    pub err: f64,
    cont: [State; 5],
}

impl Step {
    /// The state at t0 + θ h, θ ∈ [0, 1].
    pub fn at(&self, theta: f64) -> State {
        let [r1, r2, r3, r4, r5] = &self.cont;
        let t1 = 1.0 - theta;
        std::array::from_fn(|i| {
            r1[i] + theta * (r2[i] + t1 * (r3[i] + theta * (r4[i] + t1 * r5[i])))
        })
    }

    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }
}

/// One Dormand–Prince step from (t0, y0) with derivative f0 = f(t0, y0).
pub fn step(
    f: &impl Fn(f64, &State) -> State,
    t0: f64,
    y0: &State,
    f0: &State,
    h: f64,
    rtol: f64,
    atol: f64,
) -> Step {
    let mut k = [[0.0; N]; 7];
    k[0] = *f0;
    for s in 1..7 {
        let y: State =
            std::array::from_fn(|i| y0[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>());
        k[s] = f(t0 + C[s] * h, &y);
    }
    // stage 7 is evaluated at the 5th-order solution (FSAL)
    let y1: State =
        std::array::from_fn(|i| y0[i] + h * (0..6).map(|j| A[6][j] * k[j][i]).sum::<f64>());
    let mut sq = 0.0;
    for i in 0..N {
        let e = h * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
        let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
        sq += (e / sc).powi(2);
    }
    let r2: State = std::array::from_fn(|i| y1[i] - y0[i]);
    let r3: State = std::array::from_fn(|i| h * k[0][i] - r2[i]);
    let r4: State = std::array::from_fn(|i| r2[i] - h * k[6][i] - r3[i]);
    let r5: State = std::array::from_fn(|i| h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>());
    Step {
        t0,
        h,
        y1,
        f1: k[6],
        err: (sq / N as f64).sqrt(),
        cont: [*y0, r2, r3, r4, r5],
    }
}

/// The next step size after a step with scaled error `err` (order 5, safety 0.9).
pub fn next_h(h: f64, err: f64) -> f64 {
    let fac = if err == 0.0 {
        5.0
    } else {
        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
    };
    h * fac
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y as a 4-state system (two uncoupled oscillators), exact: cos t and sin t.
    fn oscillator(_t: f64, y: &State) -> State {
        [y[1], -y[0], y[3], -y[2]]
    }

    fn integrate_fixed(h: f64, t_end: f64) -> State {
        let mut y = [1.0, 0.0, 0.0, 1.0];
        let mut t = 0.0;
        let n = (t_end / h).round() as usize;
        for _ in 0..n {
            let f0 = oscillator(t, &y);
            y = step(&oscillator, t, &y, &f0, h, 1.0, 1.0).y1;
            t += h;
        }
        y
    }

    #[test]
    fn fifth_order_convergence() {
        let t_end = 2.0;
        let err = |h: f64| {
            let y = integrate_fixed(h, t_end);
            ((y[0] - t_end.cos()).powi(2) + (y[2] - t_end.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (err(0.1), err(0.05));
        let order = (e1 / e2).log2();
        assert!(
            (order - 5.0).abs() < 0.3,
            "observed order {order} ({e1:e}, {e2:e})"
        );
    }

    #[test]
    fn dense_output_is_fourth_order_accurate() {
        let y0 = [1.0, 0.0, 0.0, 1.0];
        let err = |h: f64| {
            let s = step(&oscillator, 0.0, &y0, &oscillator(0.0, &y0), h, 1.0, 1.0);
            let y = s.at(0.37);
            (y[0] - (0.37 * h).cos()).abs()
        };
        let order = (err(0.2) / err(0.1)).log2();
        // local error of a 4th-order interpolant is O(h⁵)
        assert!(order > 4.5, "observed local order {order}");
        let s = step(&oscillator, 0.0, &y0, &oscillator(0.0, &y0), 0.1, 1.0, 1.0);
        assert_eq!(s.at(0.0), y0);
        assert!((s.at(1.0)[0] - s.y1[0]).abs() < 1e-15);
    }
}
