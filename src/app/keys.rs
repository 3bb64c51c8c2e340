//! The keyboard: window-wide shortcuts, Tab between the sliders, pasting a link, and the sheet
//! that lists them all (`?` or F1). A text field being edited keeps its own keys (Ctrl+Z undoes
//! its typing, Ctrl+V pastes into it).

use egui::{Context, Event, Key, KeyboardShortcut, Modifiers};

use super::status::Status;
use super::toolbar::Action;
use super::{Explorer, link};

/// Every shortcut, as the sheet shows it.
pub const SHORTCUTS: [(&str, &str); 17] = [
    ("Tab, Shift+Tab", "next, previous slider"),
    (
        "Shift + drag",
        "fine control of a slider (a tenth of the travel)",
    ),
    ("Left, Right", "small step of the focused slider"),
    ("PageUp, PageDown", "large step of the focused slider"),
    ("Home, End", "the focused slider's range ends"),
    ("mouse wheel", "steps the slider under the pointer"),
    ("Ctrl+Z", "undo the last change of the design"),
    ("Ctrl+Shift+Z, Ctrl+Y", "redo"),
    ("Ctrl+S", "save the parameter set (NAME.toml)"),
    ("Ctrl+O", "load the parameter set (NAME.toml)"),
    (
        "Ctrl+C",
        "copy the link of this state (where no text is selected)",
    ),
    ("Ctrl+V", "open a link pasted over the window"),
    ("F11", "presentation mode on / off"),
    (
        "Left, Right (presenting)",
        "previous, next step of the tour",
    ),
    ("Space (presenting)", "play, pause the tour"),
    ("? or F1", "this sheet"),
    ("Esc", "close this sheet, leave presentation mode"),
];

const fn ctrl(key: Key) -> KeyboardShortcut {
    KeyboardShortcut::new(Modifiers::COMMAND, key)
}

impl Explorer {
    /// Reads the window-wide keys; runs before the panels so that it sees them first.
    pub(super) fn shortcuts(&mut self, ctx: &Context) {
        let typing = ctx.text_edit_focused();
        let focused = ctx.memory(|m| m.focused());
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::F11)) {
            self.set_presenting(ctx, !self.tour.is_on());
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::F1)) {
            self.shortcuts_open = !self.shortcuts_open;
        }
        if !typing {
            let question = ctx.input_mut(|i| {
                // Shift, which types the ?, is ignored
                let key = i.consume_key(Modifiers::NONE, Key::Questionmark);
                let before = i.events.len();
                i.events
                    .retain(|e| !matches!(e, Event::Text(t) if t == "?"));
                key || i.events.len() != before
            });
            if question {
                self.shortcuts_open = !self.shortcuts_open;
            }
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::Escape)) {
            if self.shortcuts_open {
                self.shortcuts_open = false;
            } else if self.tour.is_on() {
                self.set_presenting(ctx, false);
            }
        }
        if !typing {
            // the most specific first: Ctrl+Shift+Z before Ctrl+Z
            let redo = ctx.input_mut(|i| {
                i.consume_shortcut(&KeyboardShortcut::new(
                    Modifiers::COMMAND | Modifiers::SHIFT,
                    Key::Z,
                )) || i.consume_shortcut(&ctrl(Key::Y))
            });
            if redo {
                self.perform(ctx, Action::Redo);
            } else if ctx.input_mut(|i| i.consume_shortcut(&ctrl(Key::Z))) {
                self.perform(ctx, Action::Undo);
            }
            if ctx.input_mut(|i| i.consume_shortcut(&ctrl(Key::S))) {
                self.perform(ctx, Action::Save);
            }
            if ctx.input_mut(|i| i.consume_shortcut(&ctrl(Key::O))) {
                self.perform(ctx, Action::Load);
            }
            let pasted = ctx.input(|i| {
                i.events.iter().find_map(|e| match e {
                    Event::Paste(t) => Some(t.clone()),
                    _ => None,
                })
            });
            if let Some(text) = pasted {
                self.open_link(&text);
            }
            // Ctrl+C copies the link, unless it copies a selected label's text
            let copy = ctx.input(|i| i.events.iter().any(|e| matches!(e, Event::Copy)));
            let selected = || {
                ctx.plugin_opt::<egui::text_selection::LabelSelectionState>()
                    .is_some_and(|p| p.lock().has_selection())
            };
            if copy && !selected() {
                self.perform(ctx, Action::CopyLink);
            }
        }
        // Tab from a slider goes to the next slider, past the fields and buttons between them
        if let Some(f) = focused.filter(|f| self.sliders.ids.contains(f)) {
            let back = ctx.input_mut(|i| i.consume_key(Modifiers::SHIFT, Key::Tab));
            let fwd = !back && ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::Tab));
            if back || fwd {
                let ids = &self.sliders.ids;
                let at = ids.iter().position(|i| *i == f).unwrap_or(0);
                let next = if fwd {
                    (at + 1) % ids.len()
                } else {
                    (at + ids.len() - 1) % ids.len()
                };
                let id = ids[next];
                ctx.memory_mut(|m| {
                    m.move_focus(egui::FocusDirection::None);
                    m.request_focus(id);
                });
            }
        }
        // presenting, with nothing focused: the arrows and Space drive the tour
        if let Some(p) = self.tour.presenting()
            && focused.is_none()
        {
            let index = p.index;
            let (next, prev, space) = ctx.input_mut(|i| {
                (
                    i.consume_key(Modifiers::NONE, Key::ArrowRight),
                    i.consume_key(Modifiers::NONE, Key::ArrowLeft),
                    i.consume_key(Modifiers::NONE, Key::Space),
                )
            });
            if next {
                self.go_to_step(ctx, index + 1);
            } else if prev {
                self.go_to_step(ctx, index.saturating_sub(1));
            }
            if space {
                self.tour.toggle_play();
            }
        }
    }

    /// Opens a link (pasted, or given with `--open`); a refused one changes nothing.
    pub fn open_link(&mut self, text: &str) -> bool {
        match link::decode(text, &self.state) {
            Ok(s) => {
                self.state = s;
                self.family_text = super::panel::family_values_text(&self.state);
                let said = match self.state.solver.note() {
                    Some(n) => format!("opened the link, {n}"),
                    None => "opened the link".into(),
                };
                self.status = Some(Status::Info(said));
                true
            }
            Err(e) => {
                self.status = Some(Status::Error(e.to_string()));
                false
            }
        }
    }

    /// The shortcut sheet, while it is open.
    pub(super) fn shortcut_sheet_ui(&mut self, ctx: &Context) {
        let mut open = self.shortcuts_open;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                egui::Grid::new("shortcuts")
                    .num_columns(2)
                    .striped(true)
                    .show(ui, |ui| {
                        for (keys, what) in SHORTCUTS {
                            ui.strong(keys);
                            ui.label(what);
                            ui.end_row();
                        }
                    });
            });
        self.shortcuts_open = open && self.shortcuts_open;
    }
}
