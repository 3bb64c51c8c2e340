//! Presentation mode: full screen, everything 1.6× larger, the panel folded to the tour's step:
//! its caption, its few sliders and the step buttons. The tour is data (`assets/tour.toml`):
//! each step moves the parameters smoothly from where they are to where it sets them.

use egui::{RichText, Ui};
use serde::Deserialize;
use std::collections::BTreeMap;

use super::state::{AppState, Family, SchematicTab};
use super::status::Status;
use super::{Explorer, panel};
use crate::format::units::{AmpUnit, XUnit};
use crate::model::{Backbone, Coupling, Key};

/// How much larger type and lines are.
pub const SCALE: f32 = 1.6;

const TOUR_TOML: &str = include_str!("../../assets/tour.toml");

/// A family as a tour step gives it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepFamily {
    pub key: String,
    pub values: Vec<f64>,
}

/// A step's run-up: the rate [rpm/s] and whether it coasts down.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRunUp {
    pub rate: f64,
    #[serde(default)]
    pub down: bool,
}

/// One step of the tour.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub title: String,
    pub caption: String,
    /// Parameters set from the paper's data, SI units.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
    #[serde(default)]
    pub family: Option<StepFamily>,
    #[serde(default)]
    pub coupling: Option<String>,
    #[serde(default)]
    pub backbone: Option<String>,
    /// The selected γ.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// The plot's γ range, where the step narrows it.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// Amplitudes on a log scale (true) or a linear one.
    #[serde(default)]
    pub log_a: Option<bool>,
    #[serde(default)]
    pub x_unit: Option<String>,
    #[serde(default)]
    pub order: Option<f64>,
    #[serde(default)]
    pub amp_unit: Option<String>,
    #[serde(default)]
    pub schematic: Option<SchematicTab>,
    /// The keys of the sliders the folded panel shows.
    #[serde(default)]
    pub sliders: Vec<String>,
    /// Runs the validation when the step's animation ends.
    #[serde(default)]
    pub validate: bool,
    /// Runs the design up (or down) at this rate when the step's animation ends.
    #[serde(default)]
    pub runup: Option<StepRunUp>,
    /// Length of the animation, seconds.
    #[serde(default = "default_seconds")]
    pub seconds: f64,
    /// How long a playing tour stays on the step, seconds.
    #[serde(default = "default_hold")]
    pub hold: f64,
    /// What the step is about: the resonance curves (above), or the loop and the damper
    /// (below), which then get the larger share of the height.
    #[serde(default)]
    pub focus: Focus,
}

/// The row of the central view a step is about.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Focus {
    #[default]
    Curves,
    Below,
}

fn default_seconds() -> f64 {
    2.5
}

fn default_hold() -> f64 {
    12.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TourFile {
    step: Vec<Step>,
}

impl Step {
    /// The state at the end of the step: the paper's data with what the step sets, on `base`'s
    /// theme and animation.
    pub fn target(&self, base: &AppState) -> Result<AppState, String> {
        let mut s = AppState {
            dark: base.dark,
            animate: base.animate,
            ..AppState::default()
        };
        for (k, v) in &self.set {
            let key = Key::parse(k).map_err(|e| e.to_string())?;
            s.params.set(key, *v).map_err(|e| e.to_string())?;
        }
        if let Some(c) = &self.coupling {
            s.params.coupling = c.parse::<Coupling>().map_err(|e| e.to_string())?;
        }
        if let Some(b) = &self.backbone {
            s.params.backbone = b.parse::<Backbone>().map_err(|e| e.to_string())?;
        }
        s.family = self.family.as_ref().map(|f| Family {
            key: f.key.clone(),
            values: f.values.clone(),
        });
        if let Some([lo, hi]) = self.range {
            s.gamma_min = lo;
            s.gamma_max = hi;
        }
        if let Some(l) = self.log_a {
            s.log_amplitude = l;
        }
        if let Some(g) = self.gamma {
            s.selected_gamma = g;
        }
        if let Some(u) = &self.x_unit {
            s.x_unit = XUnit::parse(u)?;
        }
        if let Some(o) = self.order {
            s.order = o;
        }
        if let Some(u) = &self.amp_unit {
            s.amp_unit = AmpUnit::parse(u)?;
        }
        s.schematic = self.schematic.unwrap_or(base.schematic);
        for k in &self.sliders {
            Key::parse(k).map_err(|e| e.to_string())?;
        }
        if !(self.seconds.is_finite() && self.seconds >= 0.0 && self.hold.is_finite()) {
            return Err("seconds and hold must be numbers of seconds".into());
        }
        s.validated()
    }

    pub fn slider_keys(&self) -> Vec<Key> {
        self.sliders
            .iter()
            .filter_map(|k| Key::parse(k).ok())
            .collect()
    }
}

/// The shipped tour, every step checked.
pub fn tour() -> Result<Vec<Step>, String> {
    let file: TourFile =
        toml::from_str(TOUR_TOML).map_err(|e| format!("broken tour file: {}", e.message()))?;
    for (i, s) in file.step.iter().enumerate() {
        s.target(&AppState::default())
            .map_err(|e| format!("tour step {} ({}): {e}", i + 1, s.title))?;
    }
    if file.step.is_empty() {
        return Err("the tour has no steps".into());
    }
    Ok(file.step)
}

/// A smooth move between two states.
#[derive(Clone, Debug)]
struct Motion {
    from: AppState,
    to: AppState,
    start: f64,
    seconds: f64,
}

/// Eases in and out: 0 at 0, 1 at 1, flat at both ends.
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Between two values of a parameter: geometric where both are positive, so that a tenfold
/// change moves evenly.
fn between(a: f64, b: f64, e: f64) -> f64 {
    if e <= 0.0 {
        a
    } else if e >= 1.0 {
        b
    } else if a > 0.0 && b > 0.0 {
        (a.ln() + e * (b.ln() - a.ln())).exp()
    } else {
        a + e * (b - a)
    }
}

impl Motion {
    /// The state at time `now` (the end state exactly once the motion is over).
    fn at(&self, now: f64) -> AppState {
        let t = if self.seconds > 0.0 {
            (now - self.start) / self.seconds
        } else {
            1.0
        };
        if t >= 1.0 {
            return self.to.clone();
        }
        let e = smoothstep(t);
        let mut s = self.to.clone();
        for info in &crate::model::KEYS {
            let (a, b) = (self.from.params.get(info.key), self.to.params.get(info.key));
            *s.params.field_mut(info.key) = between(a, b, e);
        }
        // a family fans out from the value its key has now
        if let Some(f) = &mut s.family {
            let from = match (&self.from.family, Key::parse(&f.key)) {
                (Some(g), _) if g.key == f.key && g.values.len() == f.values.len() => {
                    g.values.clone()
                }
                (_, Ok(k)) => vec![self.from.params.get(k); f.values.len()],
                _ => f.values.clone(),
            };
            for (v, a) in f.values.iter_mut().zip(from) {
                *v = between(a, *v, e);
            }
        }
        s.selected_gamma = between(self.from.selected_gamma, self.to.selected_gamma, e);
        s
    }
}

/// The tour being presented.
#[derive(Clone, Debug)]
pub struct Presenting {
    pub steps: Vec<Step>,
    pub index: usize,
    pub playing: bool,
    motion: Option<Motion>,
    /// When the current step's motion ended (for `hold`).
    settled_at: Option<f64>,
    /// The zoom to go back to.
    zoom: f32,
    validated_step: Option<usize>,
    run_up_step: Option<usize>,
    /// The designer's own state, given back when the presentation ends.
    before: AppState,
}

impl Presenting {
    pub fn step(&self) -> Option<&Step> {
        self.steps.get(self.index)
    }

    /// Whether the parameters are still moving.
    pub fn moving(&self) -> bool {
        self.motion.is_some()
    }
}

/// Presentation mode as a component: whether it is on, the tour's step, its motion and what
/// the step has started. It moves the design's state itself and says in [`TourEvent`]s what
/// the rest of the explorer must do.
#[derive(Debug, Default)]
pub struct Tour {
    on: Option<Presenting>,
}

/// What the tour asks of the explorer.
#[derive(Clone, Debug, PartialEq)]
pub enum TourEvent {
    /// The parameters moved (the panel's family text follows them).
    Moved,
    /// A new step began: the last step's messages and simulation were its own.
    StepBegun,
    /// The step's own curves have come: simulate them.
    Validate,
    /// The step's own curves have come: run the design up or down.
    RunUp(StepRunUp),
    /// Something the status line says.
    Error(String),
    /// Leave presentation mode.
    Leave,
}

impl Tour {
    /// The tour being presented, if presentation mode is on.
    pub fn presenting(&self) -> Option<&Presenting> {
        self.on.as_ref()
    }

    pub fn is_on(&self) -> bool {
        self.on.is_some()
    }

    /// Whether a step's motion is moving the parameters (as a drag does).
    pub fn moving(&self) -> bool {
        self.on.as_ref().is_some_and(Presenting::moving)
    }

    /// The current step's focus, while presenting.
    pub fn focus(&self) -> Option<Focus> {
        self.on.as_ref().and_then(|p| p.step().map(|s| s.focus))
    }

    /// Turns presentation mode on at the tour's first step: full screen, larger, animating.
    pub fn start(&mut self, ctx: &egui::Context, state: &mut AppState) -> Vec<TourEvent> {
        if self.on.is_some() {
            return Vec::new();
        }
        let steps = match tour() {
            Ok(s) => s,
            Err(e) => return vec![TourEvent::Error(e)],
        };
        let zoom = ctx.zoom_factor();
        ctx.set_zoom_factor(zoom * SCALE);
        ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(true));
        let before = state.clone();
        // the section's motion and the interface's colours are what several steps show
        state.animate = true;
        self.on = Some(Presenting {
            steps,
            index: 0,
            playing: false,
            motion: None,
            settled_at: None,
            zoom,
            validated_step: None,
            run_up_step: None,
            before,
        });
        self.go_to(ctx, 0, state)
    }

    /// Turns presentation mode off; the designer's own state from before it, to give back (the
    /// tour's parameters, family and view were the talk's, not the design's).
    pub fn stop(&mut self, ctx: &egui::Context) -> Option<AppState> {
        let p = self.on.take()?;
        ctx.set_zoom_factor(p.zoom);
        ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(false));
        Some(p.before)
    }

    /// Moves the tour to step `index` (clamped), animating there from `state`.
    pub fn go_to(&mut self, ctx: &egui::Context, index: usize, state: &AppState) -> Vec<TourEvent> {
        let now = ctx.input(|i| i.time);
        let Some(p) = &mut self.on else {
            return Vec::new();
        };
        let index = index.min(p.steps.len().saturating_sub(1));
        let Some(step) = p.steps.get(index) else {
            return Vec::new();
        };
        ctx.request_repaint();
        match step.target(state) {
            Ok(to) => {
                p.index = index;
                p.settled_at = None;
                p.motion = Some(Motion {
                    from: state.clone(),
                    to,
                    start: now,
                    seconds: step.seconds,
                });
                vec![TourEvent::StepBegun]
            }
            Err(e) => vec![TourEvent::Error(e)],
        }
    }

    /// Moves the parameters along the step's motion; once a frame, before the panels.
    pub fn motion_frame(&mut self, ctx: &egui::Context, state: &mut AppState) -> Vec<TourEvent> {
        let now = ctx.input(|i| i.time);
        let Some(p) = &mut self.on else {
            return Vec::new();
        };
        let Some(m) = &p.motion else {
            return Vec::new();
        };
        let s = m.at(now);
        let done = now - m.start >= m.seconds;
        *state = AppState {
            dark: state.dark,
            animate: state.animate,
            ..s
        };
        if done {
            p.motion = None;
            p.settled_at = Some(now);
        }
        ctx.request_repaint();
        vec![TourEvent::Moved]
    }

    /// What the step starts once its motion has ended and its curves have come (`settled`): the
    /// simulation, a run-up, and, playing, the next step after the step's hold. A simulation
    /// started on the curves still shown from before would be cancelled by their arrival.
    pub fn step_frame(
        &mut self,
        ctx: &egui::Context,
        settled: bool,
        state: &AppState,
    ) -> Vec<TourEvent> {
        let now = ctx.input(|i| i.time);
        let Some(p) = &mut self.on else {
            return Vec::new();
        };
        let mut events = Vec::new();
        let ready = p.motion.is_none() && settled;
        if ready && p.step().is_some_and(|s| s.validate) && p.validated_step != Some(p.index) {
            p.validated_step = Some(p.index);
            events.push(TourEvent::Validate);
        }
        if let Some(r) = p.step().and_then(|s| s.runup)
            && ready
            && p.run_up_step != Some(p.index)
        {
            p.run_up_step = Some(p.index);
            events.push(TourEvent::RunUp(r));
        }
        if p.playing {
            let hold = p.step().map_or(0.0, |s| s.hold);
            match p.settled_at {
                Some(t) if now - t >= hold => {
                    if p.index + 1 < p.steps.len() {
                        let next = p.index + 1;
                        events.extend(self.go_to(ctx, next, state));
                    } else {
                        p.playing = false;
                    }
                }
                // wake for the next step
                Some(t) => ctx.request_repaint_after(std::time::Duration::from_secs_f64(
                    (hold - (now - t)).max(0.0),
                )),
                None => {}
            }
        }
        events
    }

    /// The folded panel: the step's caption, its sliders and the step buttons.
    pub fn panel_ui(
        &mut self,
        ui: &mut Ui,
        state: &mut AppState,
        sliders: &mut panel::Sliders,
    ) -> Vec<TourEvent> {
        let mut events = Vec::new();
        let Some(p) = &self.on else {
            return events;
        };
        let (index, n, playing) = (p.index, p.steps.len(), p.playing);
        let Some(step) = p.step().cloned() else {
            return events;
        };
        ui.label(RichText::new(format!("{} / {n}", index + 1)).weak());
        ui.heading(&step.title);
        ui.label(&step.caption);
        ui.add_space(8.0);
        let keys = step.slider_keys();
        if !keys.is_empty() {
            ui.separator();
            if let Some(m) = panel::sliders_ui(ui, state, &keys, sliders, false) {
                events.push(TourEvent::Error(m));
            }
        }
        ui.separator();
        let ctx = ui.ctx().clone();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(index > 0, egui::Button::new("< back"))
                .clicked()
            {
                events.extend(self.go_to(&ctx, index.saturating_sub(1), state));
            }
            let play = if playing { "pause" } else { "play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                self.toggle_play();
            }
            if ui
                .add_enabled(index + 1 < n, egui::Button::new("next >"))
                .clicked()
            {
                events.extend(self.go_to(&ctx, index + 1, state));
            }
        });
        ui.weak("Left, Right: steps · Space: play, pause · F11 or Esc: leave");
        if ui.button("leave presentation").clicked() {
            events.push(TourEvent::Leave);
        }
        events
    }

    pub fn toggle_play(&mut self) {
        if let Some(p) = &mut self.on {
            p.playing = !p.playing;
        }
    }
}

impl Explorer {
    /// Whether presentation mode is on.
    pub fn presenting(&self) -> Option<&Presenting> {
        self.tour.presenting()
    }

    /// Turns presentation mode on (at the tour's first step) or off.
    pub fn set_presenting(&mut self, ctx: &egui::Context, on: bool) {
        if on == self.tour.is_on() {
            return;
        }
        if on {
            let events = self.tour.start(ctx, &mut self.state);
            self.on_tour(ctx, events);
        } else if let Some(before) = self.tour.stop(ctx) {
            self.state = before;
            self.family_text = panel::family_values_text(&self.state);
        }
    }

    /// Moves the tour to step `index` (clamped), animating there from the current state.
    pub fn go_to_step(&mut self, ctx: &egui::Context, index: usize) {
        let events = self.tour.go_to(ctx, index, &self.state);
        self.on_tour(ctx, events);
    }

    /// Advances the tour's motion and its playing; called once a frame before the panels.
    pub(super) fn tour_frame(&mut self, ctx: &egui::Context) {
        let moved = self.tour.motion_frame(ctx, &mut self.state);
        self.on_tour(ctx, moved);
        // settled on the state the motion has just set
        let settled = self.settled();
        let events = self.tour.step_frame(ctx, settled, &self.state);
        self.on_tour(ctx, events);
    }

    /// The folded panel while presenting.
    pub(super) fn tour_panel_ui(&mut self, ui: &mut Ui, sliders: &mut panel::Sliders) {
        let events = self.tour.panel_ui(ui, &mut self.state, sliders);
        let ctx = ui.ctx().clone();
        self.on_tour(&ctx, events);
    }

    /// Does what the tour asked.
    fn on_tour(&mut self, ctx: &egui::Context, events: Vec<TourEvent>) {
        for e in events {
            match e {
                TourEvent::Moved => self.family_text = panel::family_values_text(&self.state),
                TourEvent::StepBegun => {
                    self.validator.stop();
                    self.status = None;
                }
                TourEvent::Validate => self.start_validation(ctx.clone()),
                TourEvent::RunUp(r) => {
                    self.runup.rate = Some(r.rate);
                    self.runup.down = r.down;
                    self.start_runup(ctx);
                }
                TourEvent::Error(e) => self.status = Some(Status::Error(e)),
                TourEvent::Leave => self.set_presenting(ctx, false),
            }
        }
    }
}

/// Longest caption a step may have: more is not read from a projector.
#[cfg(test)]
const CAPTION_CHARS: usize = 320;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_tour_reads_and_every_step_can_be_shown() {
        let t = tour().unwrap();
        assert!((6..=10).contains(&t.len()), "{} steps", t.len());
        assert!(t.iter().all(|s| !s.caption.is_empty()));
        // a projector's caption: about six lines of the folded panel at 1280 × 720
        for s in &t {
            let n = s.caption.chars().count();
            assert!(n <= CAPTION_CHARS, "{}: {n} characters", s.title);
        }
    }

    #[test]
    fn a_motion_starts_where_it_is_and_ends_exactly_at_its_target() {
        let from = AppState::default();
        let mut to = from.clone();
        to.params.p = 1.5e5;
        to.family = Some(Family {
            key: "c".into(),
            values: vec![1.0, 2.0],
        });
        let m = Motion {
            from: from.clone(),
            to: to.clone(),
            start: 10.0,
            seconds: 2.0,
        };
        let start = m.at(10.0);
        assert_eq!(start.params.p, from.params.p);
        assert_eq!(start.family.as_ref().unwrap().values, vec![1.0, 1.0]);
        let mid = m.at(11.0);
        assert!(mid.params.p > from.params.p && mid.params.p < to.params.p);
        assert_eq!(m.at(12.0), to);
    }
}
