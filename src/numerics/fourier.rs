//! Sines and cosines of the harmonics of one angle, for every Fourier sum in the model.

/// cos kτ and sin kτ for k = 0..=kmax by rotation, which is accurate enough for kmax in the
/// hundreds and far cheaper than a sine and cosine each.
pub fn trig(tau: f64, kmax: usize, cos: &mut Vec<f64>, sin: &mut Vec<f64>) {
    cos.resize(kmax + 1, 0.0);
    sin.resize(kmax + 1, 0.0);
    trig_into(tau, cos, sin);
}

/// [`trig`] into slices of equal length, k = 0..len: for buffers sized once, as the AFT's
/// quadrature loop keeps them.
pub fn trig_into(tau: f64, cos: &mut [f64], sin: &mut [f64]) {
    let (s1, c1) = tau.sin_cos();
    let (mut c, mut s) = (1.0, 0.0);
    for (k, (ck, sk)) in cos.iter_mut().zip(sin.iter_mut()).enumerate() {
        // re-anchor every 64 steps so round-off cannot accumulate (a part in 10¹⁴ at most)
        if k % 64 == 0 && k > 0 {
            (s, c) = (k as f64 * tau).sin_cos();
        }
        *ck = c;
        *sk = s;
        (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_matches_sin_and_cos() {
        let (mut c, mut s) = (Vec::new(), Vec::new());
        trig(1.234, 300, &mut c, &mut s);
        for k in [0, 1, 7, 15, 16, 17, 160, 300] {
            let (sk, ck) = (k as f64 * 1.234f64).sin_cos();
            assert!(
                (c[k] - ck).abs() < 1e-13 && (s[k] - sk).abs() < 1e-13,
                "{k}"
            );
        }
    }
}
