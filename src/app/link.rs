//! The shareable state string ("Copy link"): the parameters, the variants, the family, the γ
//! range, the selected γ, the units and what the plot shows, in one short versioned line that
//! names only what differs from the paper's data.
//!
//! Format (version 2): `dx2:` then `KEY=VALUE` fields joined by `;`, then `~` and six hex
//! digits of a check (the low 24 bits of FNV-1a, 32 bits, over everything before the `~`),
//! e.g. `dx2:p=1.2e5;x=rpm~3f09a1`.
//! Fields: the parameters by their CLI keys (SI), `cp` and `bb` (coupling, backbone), `fam`
//! (KEY:V1,V2,…), `gr` (γ MIN,MAX,N), `lg` (log γ, 0 or 1), `sel` (selected γ), `x` (gamma, hz,
//! rpm), `o` (engine order), `au` (a, urad, deg), `la`, `s1`, `s2` (log a, show a1, show a2).
//! Numbers are written in the shortest form that reads back to the same f64, so a state read
//! from its string is exactly the state written. A link carries the lowest version that holds
//! its state, so a link without a solver choice reads in older builds too. Version 3 added `sv`
//! (the solver: `m` for multi-harmonic, `f` for the first harmonic, then `,hN` for a fixed
//! highest harmonic N or `,tT` for the tolerance T where it is not the default). A link without
//! `sv` means the first harmonic, the default when such links were written, so the explorer's
//! own default (multi-harmonic) is written `sv=m`. Version 1 is without the unit and plot fields
//! (`x`, `o`, `au`, `la`, `s1`, `s2`), which version 2 added. Both are still read.
//! The theme and the animation are the reader's own and are not in the string.

use super::state::{AppState, Family, SolverChoice};
use crate::format::short;
use crate::format::units::{AmpUnit, XUnit};
use crate::model::{Backbone, Coupling, KEYS, Key};

/// The newest version written; versions 1 to this one are read.
pub const VERSION: u32 = 4;
const PREFIX: &str = "dx";

/// Why a string is not a state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LinkError {
    #[error("the link is empty")]
    Empty,
    #[error("not a damper-explorer link (those start with {PREFIX}{VERSION}:)")]
    Foreign,
    #[error(
        "this link was made by a newer damper-explorer (link version {0}; this one reads versions 1 to {VERSION})"
    )]
    Newer(u32),
    #[error("the link is damaged ({0}): copy it again, whole")]
    Damaged(String),
    #[error("the link's state cannot be shown: {0}")]
    Invalid(String),
}

/// FNV-1a, 32 bits: a check against a damaged copy, not a secret.
fn check(text: &str) -> u32 {
    text.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

/// The shortest text that reads back as exactly `v`.
fn num(v: f64) -> String {
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if exp.len() < plain.len() { exp } else { plain }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

/// The string of `state`.
pub fn encode(state: &AppState) -> String {
    let d = AppState::default();
    let mut f: Vec<String> = Vec::new();
    for info in &KEYS {
        let v = state.params.get(info.key);
        if !same(v, d.params.get(info.key)) {
            f.push(format!("{}={}", info.name, num(v)));
        }
    }
    if state.params.coupling != d.params.coupling {
        f.push(format!("cp={}", state.params.coupling.name()));
    }
    if state.params.backbone != d.params.backbone {
        f.push(format!("bb={}", state.params.backbone.name()));
    }
    if let Some(fam) = &state.family {
        let values: Vec<String> = fam.values.iter().map(|v| num(*v)).collect();
        f.push(format!("fam={}:{}", fam.key, values.join(",")));
    }
    if !(same(state.gamma_min, d.gamma_min)
        && same(state.gamma_max, d.gamma_max)
        && state.gamma_points == d.gamma_points)
    {
        f.push(format!(
            "gr={},{},{}",
            num(state.gamma_min),
            num(state.gamma_max),
            state.gamma_points
        ));
    }
    let flag = |f: &mut Vec<String>, name: &str, v: bool, default: bool| {
        if v != default {
            f.push(format!("{name}={}", u8::from(v)));
        }
    };
    flag(&mut f, "lg", state.log_gamma, d.log_gamma);
    if !same(state.selected_gamma, d.selected_gamma) {
        f.push(format!("sel={}", num(state.selected_gamma)));
    }
    if state.x_unit != d.x_unit {
        f.push(format!("x={}", state.x_unit.name()));
    }
    if !same(state.order, d.order) {
        f.push(format!("o={}", num(state.order)));
    }
    if state.amp_unit != d.amp_unit {
        f.push(format!("au={}", state.amp_unit.name()));
    }
    flag(&mut f, "la", state.log_amplitude, d.log_amplitude);
    flag(&mut f, "s1", state.show_a1, d.show_a1);
    flag(&mut f, "s2", state.show_a2, d.show_a2);
    let mut version = 2;
    // a link without `sv` meant the first harmonic, the default when it was written
    let legacy = SolverChoice::legacy();
    if state.solver != legacy {
        version = 3;
        let mut sv = String::from(if state.solver.multi { "m" } else { "f" });
        if let Some(h) = state.solver.harmonics {
            sv.push_str(&format!(",h{h}"));
        }
        if !same(state.solver.tol, legacy.tol) {
            sv.push_str(&format!(",t{}", num(state.solver.tol)));
        }
        f.push(format!("sv={sv}"));
    }
    if !state.spread.is_empty() {
        // spreads came with version 4: a reader of 3 refuses the link rather than drop them
        version = 4;
        let sp: Vec<String> = state
            .spread
            .iter()
            .map(|(k, v)| format!("{k}:{v}"))
            .collect();
        f.push(format!("sp={}", sp.join(",")));
    }
    let body = format!("{PREFIX}{version}:{}", f.join(";"));
    format!("{body}~{:06x}", check(&body) & 0xff_ffff)
}

/// The state a string describes, on top of `base` (whose theme and animation it keeps); nothing
/// of `base` is changed when the string is refused.
pub fn decode(text: &str, base: &AppState) -> Result<AppState, LinkError> {
    let text = text.trim();
    if text.is_empty() {
        return Err(LinkError::Empty);
    }
    let rest = text.strip_prefix(PREFIX).ok_or(LinkError::Foreign)?;
    let (version, _) = rest.split_once(':').ok_or(LinkError::Foreign)?;
    if version.is_empty() || !version.bytes().all(|b| b.is_ascii_digit()) {
        return Err(LinkError::Foreign);
    }
    let version: u32 = version.parse().map_err(|_| LinkError::Foreign)?;
    if version == 0 {
        return Err(LinkError::Foreign);
    }
    if version > VERSION {
        return Err(LinkError::Newer(version));
    }
    let damaged = |why: String| LinkError::Damaged(why);
    let (signed, sum) = text
        .rsplit_once('~')
        .ok_or_else(|| damaged("its check is missing".into()))?;
    let sum = Some(sum)
        .filter(|s| s.len() == 6 && s.bytes().all(|b| b.is_ascii_hexdigit()))
        .and_then(|s| u32::from_str_radix(s, 16).ok())
        .ok_or_else(|| damaged("its check is not six hex digits".into()))?;
    if sum != check(signed) & 0xff_ffff {
        return Err(damaged("its check does not match".into()));
    }
    let (_, body) = signed.split_once(':').ok_or(LinkError::Foreign)?;
    let d = AppState::default();
    let mut s = AppState {
        dark: base.dark,
        animate: base.animate,
        solver: SolverChoice::legacy(),
        ..d.clone()
    };
    let mut seen: Vec<&str> = Vec::new();
    for field in body.split(';').filter(|f| !f.is_empty()) {
        let (k, v) = field
            .split_once('=')
            .ok_or_else(|| damaged(format!("'{field}' is not KEY=VALUE")))?;
        if seen.contains(&k) {
            return Err(damaged(format!("'{k}' is given twice")));
        }
        seen.push(k);
        let number = |v: &str| {
            v.parse::<f64>()
                .map_err(|_| damaged(format!("{k} = '{v}' is not a number")))
        };
        let flag = |v: &str| match v {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(damaged(format!("{k} = '{v}' is neither 0 nor 1"))),
        };
        let v2 = |name: &str| {
            if version < 2 {
                Err(damaged(format!(
                    "'{name}' is not part of a version {version} link"
                )))
            } else {
                Ok(())
            }
        };
        let invalid = |e: String| LinkError::Invalid(e);
        match k {
            "cp" => {
                s.params.coupling = v.parse::<Coupling>().map_err(|e| invalid(e.to_string()))?
            }
            "bb" => {
                s.params.backbone = v.parse::<Backbone>().map_err(|e| invalid(e.to_string()))?
            }
            "fam" => {
                let (key, values) = v
                    .split_once(':')
                    .ok_or_else(|| damaged(format!("fam = '{v}' is not KEY:V1,V2,…")))?;
                Key::parse(key).map_err(|e| invalid(e.to_string()))?;
                let values = values
                    .split(',')
                    .filter(|x| !x.is_empty())
                    .map(number)
                    .collect::<Result<Vec<f64>, _>>()?;
                s.family = Some(Family {
                    key: key.to_string(),
                    values,
                });
            }
            // not "g": that is the shear modulus
            "gr" => {
                let parts: Vec<&str> = v.split(',').collect();
                let [a, b, n] = parts.as_slice() else {
                    return Err(damaged(format!("gr = '{v}' is not MIN,MAX,N")));
                };
                s.gamma_min = number(a)?;
                s.gamma_max = number(b)?;
                s.gamma_points = n
                    .parse()
                    .map_err(|_| damaged(format!("gr: '{n}' is not a number of points")))?;
            }
            "lg" => s.log_gamma = flag(v)?,
            "sel" => s.selected_gamma = number(v)?,
            "x" => {
                v2(k)?;
                s.x_unit = XUnit::parse(v).map_err(invalid)?;
            }
            "o" => {
                v2(k)?;
                s.order = number(v)?;
            }
            "au" => {
                v2(k)?;
                s.amp_unit = AmpUnit::parse(v).map_err(invalid)?;
            }
            "la" => {
                v2(k)?;
                s.log_amplitude = flag(v)?;
            }
            "s1" => {
                v2(k)?;
                s.show_a1 = flag(v)?;
            }
            "s2" => {
                v2(k)?;
                s.show_a2 = flag(v)?;
            }
            "sv" if version >= 3 => {
                let mut parts = v.split(',');
                s.solver.multi = match parts.next() {
                    Some("m") => true,
                    Some("f") => false,
                    _ => return Err(damaged(format!("sv = '{v}' names no solver"))),
                };
                for part in parts {
                    if let Some(h) = part.strip_prefix('h') {
                        s.solver.harmonics =
                            Some(h.parse().map_err(|_| damaged(format!("sv: '{part}'")))?);
                    } else if let Some(t) = part.strip_prefix('t') {
                        s.solver.tol = number(t)?;
                    } else {
                        return Err(damaged(format!("sv: '{part}' is neither hN nor tT")));
                    }
                }
            }
            "sp" if version >= 4 => {
                for part in v.split(',').filter(|p| !p.is_empty()) {
                    let (key, spread) = part
                        .split_once(':')
                        .ok_or_else(|| damaged(format!("sp: '{part}' is not KEY:SHAPE:WIDTH")))?;
                    if s.spread
                        .insert(key.to_string(), spread.to_string())
                        .is_some()
                    {
                        return Err(damaged(format!("sp: '{key}' is given twice")));
                    }
                }
            }
            name => {
                let key =
                    Key::parse(name).map_err(|_| damaged(format!("unknown field '{name}'")))?;
                *s.params.field_mut(key) = number(v)?;
            }
        }
    }
    // the selected γ must lie in the range as written: clamping would not read back exactly
    if !(s.gamma_min..=s.gamma_max).contains(&s.selected_gamma) {
        return Err(LinkError::Invalid(format!(
            "the selected γ = {} lies outside the range {}..{}",
            short(s.selected_gamma),
            short(s.gamma_min),
            short(s.gamma_max)
        )));
    }
    s.validated().map_err(LinkError::Invalid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_state_is_a_few_characters() {
        let s = encode(&AppState::default());
        assert!(s.starts_with("dx3:sv=m~") && s.len() == 15, "{s}");
        assert_eq!(decode(&s, &AppState::default()), Ok(AppState::default()));
    }

    #[test]
    fn a_link_without_a_solver_opens_with_the_first_harmonic_it_meant() {
        // written before multi-harmonic balance became the default
        let body = "dx2:p=1.2e5";
        let old = format!("{body}~{:06x}", check(body) & 0xff_ffff);
        let st = decode(&old, &AppState::default()).unwrap();
        assert!(!st.solver.multi);
        assert_eq!(st.params.p, 1.2e5);
        // and it is written back as it was
        assert_eq!(encode(&st), old);
    }

    #[test]
    fn the_check_catches_a_changed_character() {
        let mut st = AppState::default();
        st.params.p = 1.2e5;
        let s = encode(&st);
        assert!(s.contains("p=1.2e5"), "{s}");
        let bad = s.replace("1.2e5", "1.3e5");
        assert!(matches!(
            decode(&bad, &AppState::default()),
            Err(LinkError::Damaged(_))
        ));
    }

    #[test]
    fn spreads_travel_in_version_4_and_a_version_3_link_cannot_carry_them() {
        let mut st = AppState::default();
        st.spread.insert("mu".into(), "uniform:25%".into());
        st.spread.insert("h1".into(), "uniform:0.00005".into());
        let s = encode(&st);
        assert!(
            s.starts_with("dx4:") && s.contains("sp=h1:uniform:0.00005,mu:uniform:25%"),
            "{s}"
        );
        assert_eq!(decode(&s, &AppState::default()).unwrap(), st);
        // without spreads a link stays in the lowest version that holds it
        assert!(encode(&AppState::default()).starts_with("dx3:"));
        // a version 3 link with the field: unknown there
        let body = s.replacen("dx4:", "dx3:", 1);
        let (body, _) = body.rsplit_once('~').unwrap();
        let forged = format!("{body}~{:06x}", check(body) & 0xff_ffff);
        assert!(matches!(
            decode(&forged, &AppState::default()),
            Err(LinkError::Damaged(_))
        ));
        // a broken spread is refused by name, as a state file's is
        let body = "dx4:sp=mu:gauss:5%";
        let bad = format!("{body}~{:06x}", check(body) & 0xff_ffff);
        let e = decode(&bad, &AppState::default()).unwrap_err().to_string();
        assert!(e.contains("spread"), "{e}");
    }

    #[test]
    fn the_solver_choice_travels_and_bumps_the_version() {
        let mut st = AppState::default();
        st.solver.multi = true;
        st.solver.harmonics = Some(9);
        let s = encode(&st);
        assert!(s.starts_with("dx3:") && s.contains("sv=m,h9"), "{s}");
        assert_eq!(decode(&s, &AppState::default()), Ok(st.clone()));
        st.solver.harmonics = None;
        st.solver.tol = 2.5e-4;
        let s = encode(&st);
        assert!(s.contains("sv=m,t2.5e-4"), "{s}");
        assert_eq!(decode(&s, &AppState::default()), Ok(st));
    }
}
