//! The shareable state string: exact round trips on random states, refusals that change nothing,
//! an older version still read.

use damper_explorer::app::Explorer;
use damper_explorer::app::link::{self, LinkError};
use damper_explorer::app::state::{AppState, Family, SolverChoice};
use damper_explorer::format::units::{AmpUnit, XUnit};
use damper_explorer::model::{Backbone, Coupling, DamperParams, KEYS, Key};

mod common;
use common::Rng;

/// A valid value of `key`: around its slider's range, any f64 bits.
fn value(r: &mut Rng, key: Key) -> f64 {
    let sc = key.ui();
    let (lo, hi) = (sc.min / sc.factor, sc.max / sc.factor);
    let v = if key == Key::Mm {
        r.range(lo, hi)
    } else if key == Key::C && r.below(8) == 0 {
        0.0
    } else {
        r.log_range(lo.max(hi * 1e-6) / 10.0, hi * 10.0)
    };
    let info = key.info();
    v.clamp(info.min.max(f64::MIN_POSITIVE), info.max)
}

fn random_state(r: &mut Rng) -> AppState {
    let mut s = AppState::default();
    for info in &KEYS {
        // most states change a few parameters, as users do
        if r.below(3) == 0 {
            *s.params.field_mut(info.key) = value(r, info.key);
        }
    }
    s.params.coupling = Coupling::ALL[r.below(2)];
    s.params.backbone = Backbone::ALL[r.below(2)];
    if r.coin() {
        let key = KEYS[r.below(KEYS.len())].key;
        let n = 1 + r.below(12);
        s.family = Some(Family {
            key: key.name().to_string(),
            values: (0..n).map(|_| value(r, key)).collect(),
        });
    }
    if r.coin() {
        s.gamma_min = r.log_range(1e-3, 1.0);
        s.gamma_max = s.gamma_min * r.log_range(1.01, 900.0);
        s.gamma_points = 2 + r.below(19_999);
        s.log_gamma = r.coin();
    }
    if r.coin() {
        s.selected_gamma = r.range(s.gamma_min, s.gamma_max);
    } else {
        s.selected_gamma = s.selected_gamma.clamp(s.gamma_min, s.gamma_max);
    }
    s.x_unit = XUnit::ALL[r.below(3)];
    s.order = if r.coin() { 2.0 } else { r.range(0.5, 48.0) };
    s.amp_unit = AmpUnit::ALL[r.below(3)];
    s.log_amplitude = r.coin();
    s.show_a1 = r.coin();
    s.show_a2 = r.coin();
    s
}

#[test]
fn random_states_read_back_exactly() {
    let mut r = Rng::new(0x9e37_79b9_7f4a_7c15);
    for case in 0..500 {
        let s = random_state(&mut r);
        assert_eq!(
            s.clone().validated().as_ref(),
            Ok(&s),
            "case {case} is not a valid state"
        );
        let text = link::encode(&s);
        assert!(
            text.is_ascii() && !text.contains(char::is_whitespace),
            "case {case}: {text}"
        );
        let back = link::decode(&text, &AppState::default());
        assert_eq!(back.as_ref(), Ok(&s), "case {case}: {text}");
    }
}

#[test]
fn a_link_names_only_what_differs_from_the_papers_data() {
    let mut s = AppState::default();
    s.params.c = 2.0;
    let text = link::encode(&s);
    assert!(text.len() <= 20, "{text}");
    assert!(text.contains("c=2") && !text.contains("p="), "{text}");
    // the reader's theme is kept
    let base = AppState {
        dark: false,
        ..AppState::default()
    };
    let back = link::decode(&text, &base).unwrap();
    assert!(!back.dark);
    assert_eq!(back.params.c, 2.0);
}

/// FNV-1a over the text, the low 24 bits in six hex digits: the check the format documents.
fn with_check(body: &str) -> String {
    let mut h: u32 = 0x811c_9dc5;
    for b in body.bytes() {
        h ^= u32::from(b);
        h = h.wrapping_mul(16_777_619);
    }
    format!("{body}~{:06x}", h & 0xff_ffff)
}

#[test]
fn a_version_1_link_is_still_read() {
    let text = with_check("dx1:p=1.2e5;c=2;cp=housing;fam=mu:0.2,0.3;gr=0.1,3,200;lg=1;sel=0.7");
    let s = link::decode(&text, &AppState::default()).unwrap();
    let want = AppState {
        params: DamperParams {
            p: 1.2e5,
            c: 2.0,
            coupling: Coupling::Housing,
            ..DamperParams::default()
        },
        family: Some(Family {
            key: "mu".into(),
            values: vec![0.2, 0.3],
        }),
        gamma_min: 0.1,
        gamma_max: 3.0,
        gamma_points: 200,
        log_gamma: true,
        selected_gamma: 0.7,
        // written when the first harmonic was the default, it opens with it
        solver: SolverChoice::legacy(),
        ..AppState::default()
    };
    assert_eq!(s, want);
    // version 1 had no units: a field of version 2 in it means damage
    let v1_with_units = with_check("dx1:p=1.2e5;x=hz");
    assert!(matches!(
        link::decode(&v1_with_units, &AppState::default()),
        Err(LinkError::Damaged(_))
    ));
    // and the current version reads its own strings built by hand
    let v2 = with_check("dx2:x=rpm;o=4;au=deg");
    let s = link::decode(&v2, &AppState::default()).unwrap();
    assert_eq!(
        (s.x_unit, s.order, s.amp_unit),
        (XUnit::Rpm, 4.0, AmpUnit::Degree)
    );
}

#[test]
fn malformed_links_are_refused_with_a_message_and_change_nothing() {
    let good = link::encode(&AppState {
        params: DamperParams {
            p: 1.2e5,
            ..DamperParams::default()
        },
        ..AppState::default()
    });
    let flipped = good.replacen("1.2e5", "1.3e5", 1);
    type Kind = fn(&LinkError) -> bool;
    let cases: Vec<(String, Kind)> = vec![
        ("".into(), |e| matches!(e, LinkError::Empty)),
        ("   ".into(), |e| matches!(e, LinkError::Empty)),
        ("hello there".into(), |e| matches!(e, LinkError::Foreign)),
        ("https://example.com/dx2:p=1".into(), |e| {
            matches!(e, LinkError::Foreign)
        }),
        ("dx:p=1~000000".into(), |e| matches!(e, LinkError::Foreign)),
        ("dx0:~000000".into(), |e| matches!(e, LinkError::Foreign)),
        ("dxx2:~000000".into(), |e| matches!(e, LinkError::Foreign)),
        (with_check("dx9:p=1e5"), |e| {
            matches!(e, LinkError::Newer(9))
        }),
        ("dx99999999999:~000000".into(), |e| {
            matches!(e, LinkError::Foreign | LinkError::Newer(_))
        }),
        (flipped, |e| matches!(e, LinkError::Damaged(_))),
        (good[..good.len() - 1].to_string(), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (good.replace('~', ""), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        ("dx2:p=1e5~+12345".into(), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:p=1e5;p=2e5"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:zz=1"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:p"), |e| matches!(e, LinkError::Damaged(_))),
        (with_check("dx2:p=abc"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:gr=1,2"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:la=2"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:fam=p"), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
        (with_check("dx2:p=-1"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:p=NaN"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:p=inf"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:cp=sideways"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:x=furlongs"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:o=0"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:gr=3,1,10"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:gr=0.1,3,5000000"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:sel=9"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:fam=zz:1"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:fam=p:-5"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        (with_check("dx2:fam=c:1,2,3,4,5,6,7,8,9,10,11,12,13"), |e| {
            matches!(e, LinkError::Invalid(_))
        }),
        ("dx2:p=1e5~ééé".into(), |e| {
            matches!(e, LinkError::Damaged(_))
        }),
    ];
    let start = AppState {
        params: DamperParams {
            mu: 0.3,
            ..DamperParams::default()
        },
        ..AppState::default()
    };
    let mut e = Explorer::new(start.clone(), None);
    for (text, kind) in &cases {
        let err = link::decode(text, &start).expect_err(text);
        assert!(kind(&err), "{text:?}: {err:?}");
        assert!(!err.to_string().is_empty());
        assert!(!e.open_link(text), "{text:?} was opened");
        assert_eq!(e.state, start, "{text:?} changed the state");
        assert_eq!(e.status(), Some(err.to_string().as_str()));
    }
    // the good one opens
    assert!(e.open_link(&good));
    assert_eq!(e.state.params.p, 1.2e5);
    assert_eq!(
        e.state.params.mu, 0.2,
        "a link is the whole state, not a change"
    );
}
