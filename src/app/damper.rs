//! The damper beside the loop (`DamperPane`): the side section after the paper's Fig. 1 or the
//! front view, animated at the motion's phase (one period in 1.5 s on screen), its part names
//! with their leaders, and the legend of its colours. It owns the phase and what the section
//! showed in the last frame, which the offscreen pictures and the tests read.

use egui::{Rect, RichText, Stroke, Ui, UiBuilder, Vec2};

use super::state::SchematicTab;
use super::views;
use crate::model::friction::Friction;
use crate::model::steady::SteadyState;
use crate::render::SchematicState;
use crate::render::section::{LABELS, SectionFrame};

/// Seconds on screen of one period of the motion.
const PERIOD_SECONDS: f64 = 1.5;

/// The damper's view: its animation and what it drew in the last frame.
#[derive(Debug, Default)]
pub struct DamperPane {
    /// The phase of the motion shown, in [0, 2π).
    phase: f64,
    /// The time of the last frame, for the animation's step.
    last_frame: Option<f64>,
    /// The section drawn in this frame, if it was.
    drawn: Option<Drawn>,
}

/// Where the side section was drawn (points), the height of its rows of labels (pixels) and
/// what it showed.
#[derive(Clone, Copy, Debug)]
struct Drawn {
    rect: Rect,
    row: f32,
    state: SchematicState,
}

impl DamperPane {
    /// Steps the animation to the frame at time `now`, in seconds (it holds still unless `animate`).
    pub fn advance(&mut self, now: f64, animate: bool) {
        // a long pause (a sleeping window) is not a jump in the motion
        let dt = self.last_frame.map_or(0.0, |t| (now - t).clamp(0.0, 0.1));
        self.last_frame = Some(now);
        if animate {
            self.phase =
                (self.phase + dt * std::f64::consts::TAU / PERIOD_SECONDS) % std::f64::consts::TAU;
        }
    }

    /// The phase of the motion shown.
    pub fn phase(&self) -> f64 {
        self.phase
    }

    /// Shows one instant of the motion (ignored unless finite).
    pub fn set_phase(&mut self, theta: f64) {
        if theta.is_finite() {
            self.phase = theta.rem_euclid(std::f64::consts::TAU);
        }
    }

    /// Forgets the section of the last frame: call where this frame's central view begins.
    pub fn begin_frame(&mut self) {
        self.drawn = None;
    }

    /// Where the side section was drawn in this frame, in points.
    pub fn section_rect(&self) -> Option<Rect> {
        self.drawn.map(|d| d.rect)
    }

    /// What the side section showed in this frame.
    pub fn section_state(&self) -> Option<SchematicState> {
        self.drawn.map(|d| d.state)
    }

    /// The section's frame in this frame (its rect's size in pixels, its rows of labels).
    pub fn section_frame(&self, pixels_per_point: f32) -> Option<SectionFrame> {
        let d = self.drawn?;
        Some(SectionFrame::with_label_row(
            [
                d.rect.width() * pixels_per_point,
                d.rect.height() * pixels_per_point,
            ],
            d.row,
        ))
    }

    /// The damper in the motion `s` at this frame's phase: the tabs, the picture and its legend
    /// (`brief`: presenting, where the caption names the bodies).
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        s: &SteadyState,
        friction: &Friction,
        tab: &mut SchematicTab,
        brief: bool,
    ) {
        ui.horizontal(|ui| {
            ui.selectable_value(tab, SchematicTab::Section, "section");
            ui.selectable_value(tab, SchematicTab::Front, "front view");
        });
        // the legend's rows, each as high as a row of widgets
        let rows = if brief { 1.0 } else { 2.0 };
        let legend_h = rows * (ui.spacing().interact_size.y + ui.spacing().item_spacing.y) + 2.0;
        let h = (ui.available_height() - legend_h).max(40.0);
        let w = ui.available_width();
        let id = ui.scope_id().with("schematic");
        match tab {
            SchematicTab::Section => {
                let (rect, _) = ui.allocate_exact_size(Vec2::new(w, h), egui::Sense::hover());
                let ppp = ui.ctx().pixels_per_point();
                let font = egui::TextStyle::Small.resolve(ui.style());
                let row = (ui.fonts_mut(|f| f.row_height(&font)) + 2.0) * ppp;
                let state = SchematicState {
                    label_row: row,
                    ..views::section_state(s, friction, self.phase)
                };
                views::paint_section(ui, id, rect, state);
                section_labels_ui(ui, rect, row);
                self.drawn = Some(Drawn { rect, row, state });
            }
            SchematicTab::Front => {
                self.drawn = None;
                let side = h.min(w);
                let (rect, _) = ui.allocate_exact_size(Vec2::new(w, side), egui::Sense::hover());
                let sq = Rect::from_center_size(rect.center(), Vec2::splat(side));
                views::paint_schematic(ui, id, sq, views::schematic_state(s, friction, self.phase));
            }
        }
        schematic_legend_ui(ui, brief);
    }
}

/// Where the section's labels go, in points: each at its place in the frame, then, row by row,
/// pushed apart where they would touch and kept inside `rect` (at a small size or a large font
/// the frame's places are closer than the texts are wide). `sizes` are the texts' sizes.
pub fn section_label_rects(
    frame: &SectionFrame,
    rect: Rect,
    ppp: f32,
    sizes: &[Vec2],
) -> Vec<Rect> {
    const GAP: f32 = 4.0;
    let to_pt = |p: [f32; 2]| rect.min + Vec2::new(p[0], p[1]) / ppp;
    let mut rects: Vec<Rect> = LABELS
        .iter()
        .zip(sizes)
        .map(|(l, s)| Rect::from_center_size(to_pt(frame.label_pos(l)), *s))
        .collect();
    let mut rows: Vec<f32> = rects.iter().map(|r| r.center().y).collect();
    rows.sort_by(f32::total_cmp);
    rows.dedup();
    for y in rows {
        let mut row: Vec<usize> = (0..rects.len())
            .filter(|&i| rects[i].center().y == y)
            .collect();
        row.sort_by(|&a, &b| rects[a].center().x.total_cmp(&rects[b].center().x));
        let mut from = rect.left();
        for &i in &row {
            let dx = (from - rects[i].left()).max(0.0);
            rects[i] = rects[i].translate(Vec2::new(dx, 0.0));
            from = rects[i].right() + GAP;
        }
        let mut to = rect.right();
        for &i in row.iter().rev() {
            let dx = (to - rects[i].right()).min(0.0);
            rects[i] = rects[i].translate(Vec2::new(dx, 0.0));
            to = rects[i].left() - GAP;
        }
    }
    rects
}

/// The section's part names, each with a leader to the point it names.
fn section_labels_ui(ui: &mut Ui, rect: Rect, row: f32) {
    let ppp = ui.ctx().pixels_per_point();
    let frame = SectionFrame::with_label_row([rect.width() * ppp, rect.height() * ppp], row);
    let to_pt = |p: [f32; 2]| rect.min + Vec2::new(p[0], p[1]) / ppp;
    let stroke = Stroke::new(1.0, ui.visuals().weak_text_color());
    let font = egui::TextStyle::Small.resolve(ui.style());
    let color = ui.visuals().text_color();
    let sizes: Vec<Vec2> = LABELS
        .iter()
        .map(|l| {
            ui.painter()
                .layout_no_wrap(l.text.to_string(), font.clone(), color)
                .size()
        })
        .collect();
    let places = section_label_rects(&frame, rect, ppp, &sizes);
    // the labels' own child: placing them must not move the column's layout
    let mut labels = ui.new_child(UiBuilder::new().max_rect(rect));
    for (l, text_rect) in LABELS.iter().zip(places) {
        let at = to_pt(frame.anchor(l));
        // the leader runs from the label's edge nearest the part
        let from = if at.y < text_rect.top() {
            text_rect.center_top()
        } else {
            text_rect.center_bottom()
        };
        ui.painter().line_segment([from, at], stroke);
        ui.painter().circle_filled(at, 1.5, color);
        labels.put(
            text_rect.expand(1.0),
            egui::Label::new(RichText::new(l.text).small()).selectable(false),
        );
    }
}

/// What the damper's colours mean.
fn schematic_legend_ui(ui: &mut Ui, brief: bool) {
    let text = |ui: &mut Ui, t: &str| {
        ui.add(egui::Label::new(RichText::new(t).small()).wrap_mode(egui::TextWrapMode::Extend));
    };
    let sw = |ui: &mut Ui, c: egui::Color32, t: &str| {
        let (r, _) = ui.allocate_exact_size(Vec2::new(10.0, 10.0), egui::Sense::hover());
        ui.painter().rect_filled(r, 2.0, c);
        text(ui, t);
    };
    ui.horizontal(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        text(ui, "discs:");
        sw(ui, egui::Color32::from_rgb(51, 168, 82), "stuck");
        sw(ui, egui::Color32::from_rgb(245, 184, 41), "microslip");
        sw(ui, egui::Color32::from_rgb(230, 51, 41), "gross slip");
        text(ui, "  oil shear:");
        sw(ui, egui::Color32::from_rgb(31, 61, 133), "slow");
        sw(ui, egui::Color32::from_rgb(255, 219, 56), "fast");
    });
    if !brief {
        ui.horizontal(|ui| {
            text(
                ui,
                "bodies: I1 plunger with the engine side, I2 discs, I3 ring",
            );
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Pos2;

    #[test]
    fn section_labels_are_pushed_apart_inside_their_rect() {
        // a section drawn small under large text: the frame's places lie closer than the
        // texts are wide
        let rect = Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(260.0, 150.0));
        let ppp = 1.6;
        let frame = SectionFrame::with_label_row([rect.width() * ppp, rect.height() * ppp], 24.0);
        let sizes: Vec<Vec2> = LABELS
            .iter()
            .map(|l| Vec2::new(7.5 * l.text.chars().count() as f32, 13.0))
            .collect();
        let naive: Vec<Rect> = LABELS
            .iter()
            .zip(&sizes)
            .map(|(l, s)| {
                let p = frame.label_pos(l);
                Rect::from_center_size(rect.min + Vec2::new(p[0], p[1]) / ppp, *s)
            })
            .collect();
        let touching = |r: &[Rect]| {
            (0..r.len())
                .any(|i| (i + 1..r.len()).any(|j| r[i].shrink(0.5).intersects(r[j].shrink(0.5))))
        };
        assert!(touching(&naive), "the case must need spreading");
        let placed = section_label_rects(&frame, rect, ppp, &sizes);
        assert!(!touching(&placed), "{placed:?}");
        for (r, s) in placed.iter().zip(&sizes) {
            assert!(
                rect.expand(0.01).contains_rect(*r),
                "{r:?} outside {rect:?}"
            );
            assert_eq!(r.size(), *s);
        }
    }
}
