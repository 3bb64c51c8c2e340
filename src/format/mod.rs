//! Every number the program shows a person, written one way: in messages ([`short`],
//! [`approx`], [`tidy_numbers`]), and in labels and readouts ([`sig`], [`tidy`], [`si`],
//! [`change_pct`]), and the engineering units they are shown in ([`units`]). A leaf: it imports
//! nothing of the crate, so every layer, the model included, may use it.

pub mod units;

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

/// `v` with `digits` significant digits, without an exponent for everyday magnitudes.
pub fn sig(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..7).contains(&mag) {
        return format!("{:.*e}", digits.saturating_sub(1), v);
    }
    let mut decimals = (digits as i32 - 1 - mag).max(0) as usize;
    // rounding up to the next power of ten (0.99999 → 1.000) leaves one digit too many
    let rounded: f64 = format!("{v:.decimals$}").parse().unwrap_or(v);
    if rounded.abs() >= 10f64.powi(mag + 1) {
        decimals = decimals.saturating_sub(1);
    }
    format!("{v:.decimals$}")
}

/// The shortest way to write `v` with at least `min_digits` significant digits that reads back
/// as `v` within a part in 10⁹: the paper's 0.6·10⁵ N/m², scaled to 10⁵ N/m², is "0.60", not
/// "0.6000000000000001".
pub fn tidy(v: f64, min_digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    for digits in min_digits..=15 {
        let s = sig(v, digits);
        if s.parse::<f64>()
            .is_ok_and(|b| (b - v).abs() <= 1e-9 * v.abs())
        {
            return s;
        }
    }
    format!("{v}")
}

/// An energy or a power with an SI prefix and three significant digits: "138 µJ", "1.90 W".
pub fn si(v: f64, unit: &str) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v} {unit}");
    }
    const PREFIXES: [(f64, &str); 7] = [
        (1e9, "G"),
        (1e6, "M"),
        (1e3, "k"),
        (1.0, ""),
        (1e-3, "m"),
        (1e-6, "µ"),
        (1e-9, "n"),
    ];
    let a = v.abs();
    let (scale, prefix) = PREFIXES
        .iter()
        .copied()
        .find(|(s, _)| a >= *s * 0.9995)
        .unwrap_or((1e-9, "n"));
    format!("{} {prefix}{unit}", sig(v / scale, 3))
}

/// The change from `old` to `new` in per cent, "+12.0 %"; `None` where it has none (`old` zero
/// or either not finite).
pub fn change_pct(old: f64, new: f64) -> Option<String> {
    let d = 100.0 * (new - old) / old;
    d.is_finite().then(|| format!("{d:+.1} %"))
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
    #[test]
    fn numbers_read_as_written() {
        assert_eq!(tidy(0.6e5 * 1e-5, 2), "0.60");
        assert_eq!(tidy(0.2, 2), "0.20");
        assert_eq!(tidy(0.123456, 2), "0.123456");
        assert_eq!(tidy(100.0, 2), "100");
        assert_eq!(tidy(80.0, 2), "80");
        assert_eq!(si(1.378e-4, "J"), "138 µJ");
        assert_eq!(si(0.0021, "W"), "2.10 mW");
        assert_eq!(si(-3.2, "W"), "-3.20 W");
        assert_eq!(si(999.99, "W"), "1.00 kW");
        assert_eq!(sig(1234.4, 3), "1234");
    }
}
