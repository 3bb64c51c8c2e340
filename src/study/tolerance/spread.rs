//! A parameter's scatter: a distribution about its nominal value, truncated to the key's
//! accepted range, and its inverse CDF, which turns a point of the unit cube into a design.

use statrs::distribution::{ContinuousCDF, LogNormal, Normal};

use crate::format::short;
use crate::model::ModelError;
use crate::model::params::{DamperParams, Key, KeyInfo};

/// The distribution's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// σ absolute or relative to the nominal value.
    Normal,
    /// ± a half-width, absolute or relative.
    Uniform,
    /// ln x normal about ln(nominal) with σ given as a fraction (10 % and 0.1 alike): the
    /// nominal value is the median.
    LogNormal,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::Normal => "normal",
            Shape::Uniform => "uniform",
            Shape::LogNormal => "lognormal",
        }
    }
}

/// A width in the key's unit, or a fraction of the nominal value (written with `%`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Width {
    Absolute(f64),
    Relative(f64),
}

/// One key's scatter: `mu=uniform:25%`, `p=normal:5%`, `h1=uniform:0.05e-3`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub key: Key,
    pub shape: Shape,
    pub width: Width,
}

/// Most keys with a spread: every key once.
pub const MAX_SPREADS: usize = crate::model::KEYS.len();

impl Spread {
    /// Parses `KEY=SHAPE:WIDTH[%]`.
    pub fn parse(text: &str) -> Result<Spread, ModelError> {
        let bad = |why: &str| {
            ModelError::Malformed(format!(
                "spread '{text}' {why}: write KEY=SHAPE:WIDTH, SHAPE normal, uniform or \
                 lognormal, WIDTH a number or a percentage (mu=uniform:25%, h1=uniform:0.05e-3)"
            ))
        };
        let (key, rest) = text.split_once('=').ok_or_else(|| bad("has no '='"))?;
        let key = Key::parse(key.trim())?;
        let (shape, width) = rest.split_once(':').ok_or_else(|| bad("has no ':'"))?;
        let shape = match shape.trim() {
            "normal" => Shape::Normal,
            "uniform" => Shape::Uniform,
            "lognormal" => Shape::LogNormal,
            _ => return Err(bad("has an unknown shape")),
        };
        let width = width.trim();
        let (number, relative) = match width.strip_suffix('%') {
            Some(n) => (n.trim(), true),
            None => (width, false),
        };
        let w: f64 = number
            .parse()
            .map_err(|_| bad("has no number for its width"))?;
        let w = if relative { w / 100.0 } else { w };
        if !(w.is_finite() && w >= 0.0) {
            return Err(bad("needs a width of zero or more"));
        }
        let width = match (relative, shape) {
            (true, _) | (false, Shape::LogNormal) => Width::Relative(w),
            (false, _) => Width::Absolute(w),
        };
        Ok(Spread { key, shape, width })
    }

    /// Parses several, refusing a key named twice.
    pub fn parse_all<S: AsRef<str>>(texts: &[S]) -> Result<Vec<Spread>, ModelError> {
        let mut out: Vec<Spread> = Vec::with_capacity(texts.len());
        for t in texts {
            let s = Spread::parse(t.as_ref())?;
            if out.iter().any(|o| o.key == s.key) {
                return Err(ModelError::Malformed(format!(
                    "{} has two spreads: give each key one",
                    s.key.name()
                )));
            }
            out.push(s);
        }
        Ok(out)
    }

    /// The canonical text, as files write it: `mu=uniform:25%`.
    pub fn text(&self) -> String {
        let w = match self.width {
            Width::Relative(f) => format!("{}%", short_exact(f * 100.0)),
            Width::Absolute(a) => short_exact(a),
        };
        format!("{}={}:{w}", self.key.name(), self.shape.name())
    }

    /// The distribution about `base`'s value of the key, truncated to its accepted range.
    pub fn marginal(&self, base: &DamperParams) -> Result<Marginal, ModelError> {
        let info = self.key.info();
        let nominal = base.get(self.key);
        let name = info.name;
        if self.shape == Shape::LogNormal && nominal <= 0.0 {
            return Err(ModelError::Malformed(format!(
                "{name} = {}: a lognormal spread needs a positive nominal value",
                short(nominal)
            )));
        }
        let width = match self.width {
            Width::Absolute(a) => a,
            Width::Relative(f) => f * nominal.abs(),
        };
        if width == 0.0 {
            return Ok(Marginal::fixed(nominal));
        }
        let (lo, hi) = (info.min, info.max);
        let kind = match self.shape {
            Shape::Uniform => Kind::Uniform {
                a: (nominal - width).max(lo),
                b: (nominal + width).min(hi),
            },
            Shape::Normal => Kind::Normal(Normal::new(nominal, width).map_err(|e| {
                ModelError::Malformed(format!("{name}: no normal distribution of σ {width}: {e}"))
            })?),
            Shape::LogNormal => {
                let sigma = match self.width {
                    Width::Relative(f) | Width::Absolute(f) => f,
                };
                Kind::LogNormal(LogNormal::new(nominal.ln(), sigma).map_err(|e| {
                    ModelError::Malformed(format!("{name}: no lognormal of σ {sigma}: {e}"))
                })?)
            }
        };
        Ok(Marginal::truncated(kind, info))
    }
}

/// Shortest text that reads back to the same f64.
fn short_exact(x: f64) -> String {
    format!("{x}")
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Fixed(f64),
    Uniform { a: f64, b: f64 },
    Normal(Normal),
    LogNormal(LogNormal),
}

/// A key's distribution, truncated to its accepted range: [`Marginal::quantile`] maps a
/// uniform u in (0, 1) to a value inside the range, so low-discrepancy points stay well spread.
#[derive(Clone, Copy, Debug)]
pub struct Marginal {
    kind: Kind,
    /// The CDF at the range's ends: the quantile function is taken on [f_lo, f_hi].
    f_lo: f64,
    f_hi: f64,
    lo: f64,
    lo_exclusive: bool,
    hi: f64,
}

impl Marginal {
    fn fixed(v: f64) -> Marginal {
        Marginal {
            kind: Kind::Fixed(v),
            f_lo: 0.0,
            f_hi: 1.0,
            lo: v,
            lo_exclusive: false,
            hi: v,
        }
    }

    fn truncated(kind: Kind, info: &KeyInfo) -> Marginal {
        let (f_lo, f_hi) = match kind {
            Kind::Normal(d) => (d.cdf(info.min), d.cdf(info.max)),
            Kind::LogNormal(d) => (d.cdf(info.min), d.cdf(info.max)),
            _ => (0.0, 1.0),
        };
        Marginal {
            kind,
            f_lo,
            f_hi,
            lo: info.min,
            lo_exclusive: info.min_exclusive,
            hi: info.max,
        }
    }

    /// Whether every quantile is the nominal value (a zero width).
    pub fn is_fixed(&self) -> bool {
        matches!(self.kind, Kind::Fixed(_))
    }

    /// The value at probability `u` of the truncated distribution.
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let x = match self.kind {
            Kind::Fixed(v) => return v,
            Kind::Uniform { a, b } => a + u * (b - a),
            Kind::Normal(d) => d.inverse_cdf(self.f_lo + u * (self.f_hi - self.f_lo)),
            Kind::LogNormal(d) => d.inverse_cdf(self.f_lo + u * (self.f_hi - self.f_lo)),
        };
        // round-off at the range's ends: the value stays inside the key's accepted range
        let x = if x.is_nan() {
            self.lo
        } else {
            x.clamp(self.lo, self.hi)
        };
        if self.lo_exclusive && x <= self.lo {
            self.lo.next_up()
        } else {
            x
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_parse_and_print_back() {
        for text in [
            "mu=uniform:25%",
            "p=normal:5%",
            "h1=uniform:0.00005",
            "c=lognormal:15%",
        ] {
            let s = Spread::parse(text).unwrap();
            assert_eq!(s.text(), text);
            assert_eq!(Spread::parse(&s.text()).unwrap(), s);
        }
        assert_eq!(
            Spread::parse("c=lognormal:0.15").unwrap(),
            Spread::parse("c=lognormal:15%").unwrap()
        );
        for bad in [
            "mu",
            "mu=uniform",
            "mu=gauss:5%",
            "mu=normal:-1%",
            "mu=normal:nan",
            "zz=normal:1",
        ] {
            assert!(Spread::parse(bad).is_err(), "{bad}");
        }
        assert!(Spread::parse_all(&["mu=normal:1%", "mu=uniform:2%"]).is_err());
    }

    #[test]
    fn quantiles_stay_inside_the_accepted_range() {
        let base = DamperParams::default();
        // C = 0 can only grow; p near its lower bound is cut there
        let c = Spread::parse("c=normal:0.5")
            .unwrap()
            .marginal(&base)
            .unwrap();
        let p = Spread::parse("p=normal:90%")
            .unwrap()
            .marginal(&base.with(Key::P, 150.0).unwrap())
            .unwrap();
        for i in 0..=1000 {
            let u = f64::from(i) / 1000.0;
            assert!(c.quantile(u) >= 0.0);
            assert!((100.0..=1e8).contains(&p.quantile(u)));
            assert!(base.with(Key::C, c.quantile(u)).is_ok());
        }
        // the truncated normal's median lies above the nominal 0
        assert!(c.quantile(0.5) > 0.0);
        // a uniform ± is exact at its ends and in its middle
        let mu = Spread::parse("mu=uniform:25%")
            .unwrap()
            .marginal(&base)
            .unwrap();
        let nominal = base.mu;
        assert_eq!(mu.quantile(0.0), nominal - 0.25 * nominal);
        assert_eq!(mu.quantile(1.0), nominal + 0.25 * nominal);
        assert!((mu.quantile(0.5) - nominal).abs() < 1e-15);
        // a lognormal's median is the nominal value
        let ln = Spread::parse("mu=lognormal:20%")
            .unwrap()
            .marginal(&base)
            .unwrap();
        assert!((ln.quantile(0.5) / nominal - 1.0).abs() < 1e-12);
        assert!(
            Spread::parse("mm=lognormal:5%")
                .unwrap()
                .marginal(&base)
                .is_err()
        );
    }

    #[test]
    fn a_normal_and_a_lognormal_far_from_the_range_s_ends_are_the_textbook_ones() {
        let base = DamperParams::default();
        // Φ(1) = 0.841 344 746: one σ above the mean; Φ(−1.96) = 0.025
        let n = Spread::parse("p=normal:5%")
            .unwrap()
            .marginal(&base)
            .unwrap();
        let (p, s) = (base.p, 0.05 * base.p);
        assert!((n.quantile(0.841_344_746_068_543) - (p + s)).abs() < 1e-6 * p);
        assert!((n.quantile(0.024_997_895_148_220_43) - (p - 1.96 * s)).abs() < 1e-6 * p);
        let l = Spread::parse("mu=lognormal:10%")
            .unwrap()
            .marginal(&base)
            .unwrap();
        let m = base.mu;
        assert!((l.quantile(0.841_344_746_068_543) / (m * 0.1f64.exp()) - 1.0).abs() < 1e-6);
        // an absolute uniform width is in the key's unit
        let h = Spread::parse("h1=uniform:0.0001")
            .unwrap()
            .marginal(&base)
            .unwrap();
        assert!((h.quantile(0.0) - (base.h1 - 1e-4)).abs() < 1e-15);
        assert!((h.quantile(1.0) - (base.h1 + 1e-4)).abs() < 1e-15);
    }
}
