//! The status line: the last message (an error in red), or why the inputs cannot be solved.

use egui::{Color32, Ui};

use super::Explorer;
use super::error::AppError;

/// Red, readable on dark and light backgrounds.
pub const ERROR_COLOR: Color32 = Color32::from_rgb(230, 90, 80);

/// The status line's message.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Info(String),
    Error(String),
}

impl Status {
    pub fn text(&self) -> &str {
        match self {
            Status::Info(m) | Status::Error(m) => m,
        }
    }
}

impl From<Result<String, AppError>> for Status {
    fn from(r: Result<String, AppError>) -> Self {
        match r {
            Ok(m) => Status::Info(m),
            Err(e) => Status::Error(e.to_string()),
        }
    }
}

impl Explorer {
    pub(super) fn status_line_ui(&mut self, ui: &mut Ui) {
        // the time at the right first, then the message in the room left, cut with "…" (the
        // whole of it on hover) rather than written over the time
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            // an offscreen picture shows no time: the same state gives the same pixels
            if self.solving() {
                ui.add(egui::Spinner::new());
                ui.weak(if self.solves.preview() {
                    format!(
                        "preview ({} points, H ≤ {}): the full solve follows when the slider \
                         stops",
                        super::worker::PREVIEW_POINTS,
                        super::worker::PREVIEW_HARMONICS
                    )
                } else {
                    "solving: the curves shown are the last ones".into()
                });
            } else if !self.synchronous {
                ui.weak(format!(
                    "solved in {}",
                    duration_text(self.solves.seconds())
                ));
            }
            ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                let (text, color) = if let Some(e) = self.solves.error() {
                    (format!("cannot solve: {e}"), ERROR_COLOR)
                } else if let Some(s) = &self.status {
                    let c = match s {
                        Status::Error(_) => ERROR_COLOR,
                        Status::Info(_) => ui.visuals().text_color(),
                    };
                    (s.text().to_string(), c)
                } else {
                    return;
                };
                ui.add(egui::Label::new(egui::RichText::new(text).color(color)).truncate());
            });
        });
    }
}

/// A solve's time to three significant digits, in ms below a second: "114 ms", "1.08 s".
fn duration_text(seconds: f64) -> String {
    // 0.9996 s rounds to 1.00 s, not 1000 ms
    if seconds < 0.9995 {
        format!("{} ms", crate::format::sig(seconds * 1e3, 3))
    } else {
        format!("{} s", crate::format::sig(seconds, 3))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn durations_read_to_three_digits() {
        assert_eq!(super::duration_text(0.11380), "114 ms");
        assert_eq!(super::duration_text(0.0042), "4.20 ms");
        assert_eq!(super::duration_text(1.07501), "1.08 s");
        assert_eq!(super::duration_text(0.9996), "1.00 s");
    }
}
