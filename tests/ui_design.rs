//! The explorer's Design view driven through egui_kittest: the map on a worker, a click that
//! sets both parameters, a change that cancels and restarts the map, the μ·p refusal, the
//! sweet spot on its slider.

use std::time::{Duration, Instant};

use damper_explorer::app::design::AxisChoice;
use damper_explorer::app::design_view::cell_pos;
use damper_explorer::app::state::AppState;
use damper_explorer::app::{Explorer, ExplorerApp};
use damper_explorer::model::{DamperParams, Key};
use damper_explorer::render::RgbaImage;
use damper_explorer::study::map::Outcome;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

type H = Harness<'static, ExplorerApp>;

/// The explorer on the paper's data, animation off, with its Design settings as `set` makes
/// them.
fn harness(set: impl FnOnce(&mut Explorer)) -> H {
    let state = AppState {
        animate: false,
        ..AppState::default()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .wgpu()
        .build_eframe(move |cc| {
            ExplorerApp::new(cc, Explorer::new(state, None)).expect("our pipelines build")
        });
    set(&mut h.state_mut().explorer);
    // the curves are solved on the worker (multi-harmonic balance, the default)
    let t = Instant::now();
    while !h.state().explorer.settled() {
        h.step();
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the curves never came"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run();
    h
}

/// Frames until the workers (the design's and the curves') are done and the map drawn is the
/// one the inputs ask for.
fn settle(h: &mut H) {
    let t = Instant::now();
    loop {
        h.step();
        let e = &h.state().explorer;
        let d = &e.design;
        if d.idle()
            && e.settled()
            && d.shown().is_some_and(|s| s.complete)
            && !d.stale(&e.state.params, &e.state.solver.spec())
        {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(60), "the map never came");
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run();
}

/// Opens the Design tab; a frame or two, not `run`: the workers ask for repaints until done.
fn open_design(h: &mut H) {
    h.get_by_label("Design").click();
    h.run_steps(2);
}

fn click_at(h: &mut H, pos: egui::Pos2) {
    h.hover_at(pos);
    h.run_steps(2);
    h.drag_at(pos);
    h.step();
    h.drop_at(pos);
    h.run_steps(2);
}

fn slider_value(h: &H, label: &str) -> f64 {
    h.get_by_role_and_label(Role::Slider, label)
        .accesskit_node()
        .numeric_value()
        .expect("a slider has a value")
}

#[test]
fn clicking_a_map_cell_sets_both_sliders_to_the_cell_s_values() {
    let mut h = harness(|_| {});
    open_design(&mut h);
    settle(&mut h);
    let (spec, map) = {
        let d = &h.state().explorer.design;
        (d.shown().unwrap().result.spec, d.map_rect().unwrap())
    };
    assert_eq!((spec.x.key, spec.y.key), (Key::P, Key::C));
    let before = h.state().explorer.state.params;
    let (i, j) = (31, 12);
    let target = cell_pos(&spec, map, i, j);
    // the current design's orange marker: at the paper's p and C before the click
    let frac = |a: &damper_explorer::study::map::MapAxis, v: f64| {
        ((v / a.min).ln() / (a.max / a.min).ln()) as f32
    };
    let paper = egui::pos2(
        map.left() + frac(&spec.x, before.p) * map.width(),
        map.bottom() - frac(&spec.y, before.c) * map.height(),
    );
    let img = rendered(&mut h);
    assert!(
        near(&img, paper, ORANGE, 40) >= 4,
        "no marker at the paper's design"
    );
    assert_eq!(near(&img, target, ORANGE, 40), 0);
    click_at(&mut h, target);
    // the curves of the new design come from the worker
    settle(&mut h);
    let (p, c) = (spec.x.value(i), spec.y.value(j));
    let e = &h.state().explorer;
    assert_eq!(e.state.params.p, p);
    assert_eq!(e.state.params.c, c);
    assert_eq!(
        e.state.params,
        DamperParams { p, c, ..before },
        "nothing else moved"
    );
    // the curves follow, and the sliders show the cell's values in their units
    assert_eq!(e.curves()[0].params, e.state.params);
    assert!((slider_value(&h, "p") - p * 1e-5).abs() < 1e-12 * p);
    assert!((slider_value(&h, "C") - c).abs() < 1e-12 * c);
    // the marker moved to the cell clicked
    let img = rendered(&mut h);
    assert!(
        near(&img, target, ORANGE, 40) >= 4,
        "no marker at the cell clicked"
    );
    assert_eq!(near(&img, paper, ORANGE, 40), 0);
    // the map is not recomputed for its own keys
    settle(&mut h);
    assert_eq!(h.state().explorer.design.shown().unwrap().result.spec, spec);
    // one step of the design: undo goes back to where it was
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().explorer.state.params, before);
}

#[test]
fn a_parameter_change_cancels_the_map_and_the_new_one_belongs_to_the_new_parameters() {
    // a map that takes far longer than a frame; the first harmonic, so that a cell equals the
    // objective computed alone bit for bit
    let mut h = harness(|e| {
        e.state.solver = damper_explorer::app::state::SolverChoice::legacy();
        e.design.settings.x.n = 256;
        e.design.settings.y.n = 256;
    });
    open_design(&mut h);
    let t = Instant::now();
    while h.state().explorer.design.shown().is_none() {
        assert!(t.elapsed() < Duration::from_secs(30), "no coarse pass");
        std::thread::sleep(Duration::from_millis(2));
        h.step();
    }
    let first = h.state().explorer.design.computing().map(|(s, _)| *s);
    let first = first.expect("the coarse pass is shown while the rest computes");
    // another parameter than the map's keys, as a slider would set it
    h.state_mut().explorer.state.params.m0 = 150.0;
    h.step();
    let e = &h.state().explorer;
    let (second, _) = e
        .design
        .computing()
        .expect("restarted, and the frame did not wait");
    assert_eq!(second.base.m0, 150.0);
    assert_ne!(*second, first);
    assert!(
        e.design.stale(&e.state.params, &e.state.solver.spec()),
        "the old map is marked stale"
    );
    settle(&mut h);
    let d = &h.state().explorer.design;
    let shown = d.shown().unwrap();
    assert_eq!(shown.result.spec.base.m0, 150.0);
    assert!(shown.complete);
    let old = d.log().iter().find(|r| r.spec == first).unwrap();
    assert_eq!(old.outcome, Outcome::Cancelled);
    assert!(old.computed < first.cells(), "{} cells", old.computed);
    // a cell is the objective computed alone for the new parameters
    let spec = shown.result.spec;
    let (i, j) = (200, 17);
    let p = DamperParams {
        p: spec.x.value(i),
        c: spec.y.value(j),
        ..spec.base
    };
    assert_eq!(
        shown.result.cell(i, j).unwrap().value,
        spec.study.evaluate(&p).value
    );
}

#[test]
fn a_map_over_mu_and_p_shows_the_model_s_reason_instead() {
    let mut h = harness(|_| {});
    open_design(&mut h);
    settle(&mut h);
    h.get_by_label("y").click();
    h.run_steps(2);
    h.get_by_label("μ (mu)").click();
    h.run_steps(2);
    let d = &h.state().explorer.design;
    assert_eq!(d.settings.y, AxisChoice::slider_range(Key::Mu));
    assert!(d.computing().is_none(), "no map is computed for μ and p");
    assert!(d.map_rect().is_none(), "no map is drawn");
    h.get_by_label_contains("only through their product");
    // back to C: the map returns
    h.get_by_label("y").click();
    h.run_steps(2);
    h.get_by_label("C (c)").click();
    settle(&mut h);
    assert!(h.state().explorer.design.map_rect().is_some());
}

/// The current design's marker colour.
const ORANGE: [u8; 3] = [255, 128, 13];

/// Pixels of `img` within `tol` levels of `c` in the 7×7 block around `at`.
fn near(img: &RgbaImage, at: egui::Pos2, c: [u8; 3], tol: u8) -> usize {
    let (cx, cy) = (at.x.round() as i64, at.y.round() as i64);
    let mut n = 0;
    for y in cy - 3..=cy + 3 {
        for x in cx - 3..=cx + 3 {
            if let Some(p) = img.pixel(x.max(0) as u32, y.max(0) as u32)
                && x >= 0
                && y >= 0
            {
                n += usize::from((0..3).all(|k| p[k].abs_diff(c[k]) <= tol));
            }
        }
    }
    n
}

fn rendered(h: &mut H) -> RgbaImage {
    let img = h.render().unwrap();
    RgbaImage {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    }
}

/// How many pixels of the sweet spot's green marker lie under the p slider's rail at `f`
/// along it (0 the left end, 1 the right), where egui puts the handle of that fraction (a 2.5th
/// of the rail's height inside each end).
fn marker_at(h: &mut H, f: f32) -> usize {
    let rail = h.get_by_role_and_label(Role::Slider, "p").rect();
    let img = rendered(h);
    let inset = rail.height() / 2.5;
    let x = rail.left() + inset + f * (rail.width() - 2.0 * inset);
    near(&img, egui::pos2(x, rail.bottom() - 1.0), [44, 160, 44], 40)
}

#[test]
fn the_default_study_s_sweet_spot_of_p_lies_inside_its_slider() {
    // the friction work at γ = 0.3 under the capped law: the best p is inside the range
    let mut h = harness(|e| {
        e.design.settings.x.n = 8;
        e.design.settings.y.n = 8;
    });
    open_design(&mut h);
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "p").hover();
    h.run();
    h.get_by_label_contains("sweet spot of p for work-discs");
    let (spec, r) = h.state().explorer.design.optimum().unwrap();
    let best = r.as_ref().unwrap().optima[0].clone();
    assert!(best.at_bound.is_none(), "{best:?}");
    // the slider is log over [5·10³, 10⁶] N/m²
    let f = ((best.x / spec.min).ln() / (spec.max / spec.min).ln()) as f32;
    assert!((0.3..0.6).contains(&f), "p {} at {f} of the slider", best.x);
    assert!(marker_at(&mut h, f) >= 4, "no marker at {f} of the rail");
    assert_eq!(marker_at(&mut h, 1.0), 0);
    assert_eq!(marker_at(&mut h, 0.0), 0);
    h.get_by_label("work-discs against p");
}

#[test]
fn under_the_microslip_law_the_sweet_spot_of_p_sits_at_the_upper_end_and_says_why() {
    let mut h = harness(|e| {
        e.design.settings.x.n = 8;
        e.design.settings.y.n = 8;
        e.design.settings.backbone = Some(damper_explorer::model::Backbone::Microslip);
        e.design.settings.objective = damper_explorer::study::objective::Objective::PeakA1;
        e.design.settings.at_one_gamma = false;
    });
    open_design(&mut h);
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "p").hover();
    h.run();
    h.get_by_label_contains("sweet spot of p for peak-a1");
    h.get_by_label_contains("the upper end of the range searched");
    // the marker: under the rail's right end, where egui puts the handle of the largest p
    // (a 2.5th of the rail's height inside its end); nowhere near the left end
    let rail = h.get_by_role_and_label(Role::Slider, "p").rect();
    let img = rendered(&mut h);
    let green = [44, 160, 44];
    let y = rail.bottom() - 1.0;
    let right = egui::pos2(rail.right() - rail.height() / 2.5, y);
    let left = egui::pos2(rail.left() + rail.height() / 2.5, y);
    assert!(
        near(&img, right, green, 40) >= 4,
        "no marker at the right end"
    );
    assert_eq!(near(&img, left, green, 40), 0);
    // and the objective's curve is drawn beside the map
    h.get_by_label("peak-a1 against p");
}

#[test]
fn the_map_and_the_sweet_spot_follow_the_explorer_s_solver_choice() {
    use damper_explorer::model::grid::Solver;
    // from the first harmonic (as an old state file opens) to the default and back
    let mut h = harness(|e| {
        e.state.solver = damper_explorer::app::state::SolverChoice::legacy();
        e.design.settings.x.n = 4;
        e.design.settings.y.n = 4;
    });
    open_design(&mut h);
    settle(&mut h);
    let first = h.state().explorer.design.shown().unwrap().result.spec;
    // the default study's capped law: first-harmonic balance (the closed form has no cap)
    assert_eq!(
        first.study.solver.resolve(&first.base),
        Solver::HarmonicBalance
    );
    h.get_by_label("multi-harmonic (accurate)").click();
    h.run_steps(2);
    let e = &h.state().explorer;
    assert!(e.state.solver.multi);
    let (spec, _) = e.design.computing().expect("a new map for the new solver");
    assert_eq!(spec.study.solver, e.state.solver.spec());
    assert_eq!(spec.study.solver.resolve(&spec.base), Solver::MultiHarmonic);
    let seeking = e.design.seeking().expect("the sweet spot is sought again");
    assert_eq!(seeking.study.solver, e.state.solver.spec());
    // the old map is of another solver: stale, and its cells are not the new map's
    assert!(e.design.stale(&e.state.params, &e.state.solver.spec()));
    // back to the first harmonic: the map of the closed form again (computed anew, quickly)
    h.get_by_label("first harmonic — the paper's approximation")
        .click();
    settle(&mut h);
    let d = &h.state().explorer.design;
    assert_eq!(d.shown().unwrap().result.spec, first);
    for r in d.log() {
        eprintln!(
            "{:?} {:?} {} {}",
            r.spec.study.solver.kind, r.outcome, r.computed, r.seconds
        );
    }
    let mhb = d.log().iter().find(|r| r.spec.study.solver.kind.is_some());
    assert_eq!(mhb.map(|r| r.outcome), Some(Outcome::Cancelled));
    let (sweet, _) = d.optimum().unwrap();
    assert_eq!(sweet.study.solver, h.state().explorer.state.solver.spec());
    assert!(!h.state().explorer.state.solver.multi);
}

#[test]
fn an_explorer_picture_taken_on_the_design_tab_shows_the_map_it_has() {
    use damper_explorer::app::headless::{Picture, Scene, render_with};
    let mut h = harness(|_| {});
    open_design(&mut h);
    settle(&mut h);
    let gpu = damper_explorer::render::Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let e = &h.state().explorer;
    let still = AppState {
        animate: false,
        ..e.state.clone()
    };
    let (w, hgt) = (900, 560);
    let picture = |design| {
        let scene = Scene {
            pinned: Vec::new(),
            design,
            runup: None,
            orders: None,
            progress: None,
        };
        render_with(&gpu, &still, scene, w, hgt, Picture::Explorer).unwrap()
    };
    let on_design = picture(Some(e.design.for_picture()));
    let resonance = picture(None);
    // the central area (right of the panel): the map there, the curves in the other
    let differ = (0..hgt)
        .flat_map(|y| (w / 3..w).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (a, b) = (
                on_design.pixel(x, y).unwrap(),
                resonance.pixel(x, y).unwrap(),
            );
            (0..3).any(|i| a[i].abs_diff(b[i]) > 40)
        })
        .count();
    let area = (hgt * (w - w / 3)) as usize;
    assert!(differ > area / 5, "{differ} of {area} pixels differ");
    // the picture's copy of the view has the finished map and starts no study of its own
    let copy = e.design.for_picture();
    assert!(copy.idle());
    assert_eq!(
        copy.shown().map(|s| (s.complete, s.result.spec)),
        e.design.shown().map(|s| (s.complete, s.result.spec))
    );
}

/// A band typed in rpm is the study of the same band in γ: the field converts by the current
/// design's ω0 and the study holds γ.
#[test]
fn a_band_entered_in_rpm_is_the_same_study_as_the_band_in_gamma() {
    use damper_explorer::format::units::XUnit;
    use damper_explorer::study::objective::Band;
    let mut h = harness(|e| {
        e.state.x_unit = XUnit::Rpm;
        e.state.order = 2.0;
        e.design.settings.at_one_gamma = false;
        e.design.settings.objective = damper_explorer::study::objective::Objective::PeakA1;
    });
    open_design(&mut h);
    let omega0 = h.state().explorer.state.params.derived().unwrap().omega0;
    let rpm = XUnit::Rpm.factor(omega0, 2.0);
    let (lo, hi) = (0.4, 2.5);
    for (prefix, g) in [("from ", lo), ("to ", hi)] {
        // the panel's frequency range reads the same: the Design view's field is right of it
        h.get_all_by(|n| {
            n.role() == Role::SpinButton
                && n.value()
                    .is_some_and(|v| v.starts_with(prefix) && v.ends_with(" rpm"))
        })
        .max_by(|a, b| a.rect().left().total_cmp(&b.rect().left()))
        .expect("the Design view's band field")
        .set_value_accesskit(g * rpm);
        h.run_steps(2);
    }
    let band = h.state().explorer.design.settings.band();
    let Band::Range { min, max } = band else {
        panic!("a band, not {band:?}")
    };
    assert!(
        (min / lo - 1.0).abs() < 1e-12 && (max / hi - 1.0).abs() < 1e-12,
        "typed {} and {} rpm (γ {lo} and {hi}): the study's band is γ {min}–{max}",
        lo * rpm,
        hi * rpm
    );
    // and the study itself is the one asked for in γ
    let e = &h.state().explorer;
    let spec = e.state.solver.spec();
    let typed = e.design.settings.study(&spec).unwrap();
    let mut in_gamma = e.design.settings;
    in_gamma.band = (lo, hi);
    let direct = in_gamma.study(&spec).unwrap();
    assert_eq!(typed, direct);
}
