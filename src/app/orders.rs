//! The engine-orders overlay: the first curve's design under every order of the illustrative
//! four-cylinder (`assets/engine-4cyl.toml`) at once, by multi-harmonic balance on the orders'
//! base ([`crate::model::engine_steady`]), over the plot's speed range in the units' engine
//! order: each order's a1, the total twist and its linear estimate (each order alone, added),
//! drawn over the curves. The design's M0 is the torque of the file's first order (its firing
//! order), the others in the file's proportions. It follows the design: once the design, the
//! range or the order changes, the overlay is solved again on a worker (one at a time).

use super::Explorer;
use super::status::Status;
use super::task::{Poll, Task, repaint_of};
use crate::format::units;
use crate::format::{short, sig};
use crate::model::DamperParams;
use crate::model::engine::{EngineFile, Orders};
use crate::model::engine_steady::{EngineSpeed, EngineSteady, Speeds};
use crate::numerics::control::Control;

/// The engine the overlay drives the design with.
const ENGINE: &str = include_str!("../../assets/engine-4cyl.toml");

/// Speeds the overlay solves over the plot's range.
const SPEEDS: usize = 240;

/// What an overlay is of: the design, the speeds and the units' order the plot's x is in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrdersKey {
    pub params: DamperParams,
    pub speeds: Speeds,
    /// The engine order the plot's frequency axis is in.
    pub unit_order: f64,
}

/// A finished overlay.
#[derive(Clone, Debug, PartialEq)]
pub struct OrdersShown {
    pub key: OrdersKey,
    pub title: String,
    pub orders: Vec<f64>,
    pub speeds: Vec<EngineSpeed>,
}

/// The overlay's switch and its job.
#[derive(Default)]
pub struct OrdersPanel {
    pub on: bool,
    /// The solve under way, and what it is of.
    job: Option<(OrdersKey, Task<Result<OrdersShown, String>>)>,
    shown: Option<OrdersShown>,
    /// The design whose solve failed (not tried again until the design moves on).
    failed: Option<OrdersKey>,
    /// Counts the changes of `shown`: the plot is rebuilt when it moves.
    generation: u64,
}

impl OrdersPanel {
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Shows `shown` (the switch on), or nothing (off).
    pub fn adopt(&mut self, shown: Option<OrdersShown>) {
        self.on = shown.is_some();
        self.show(shown);
    }

    fn show(&mut self, shown: Option<OrdersShown>) {
        self.shown = shown;
        self.generation += 1;
    }
}

/// The engine file's title and orders, M0 its first order's torque.
pub(super) fn engine() -> Result<(String, Orders), String> {
    let file = EngineFile::parse(ENGINE).map_err(|e| e.to_string())?;
    let first = file.order.first().map_or(0.0, |o| o.order);
    let (orders, _) = file.orders(first).map_err(|e| e.to_string())?;
    Ok((file.title, orders))
}

/// Solves `key` on this thread until `control` is cancelled.
pub fn solve(key: OrdersKey, control: &Control) -> Result<OrdersShown, String> {
    let (title, orders) = engine()?;
    let e =
        EngineSteady::new(&key.params, &orders, Default::default()).map_err(|e| e.to_string())?;
    let mut speeds = Vec::with_capacity(key.speeds.n);
    e.sweep_until(&key.speeds, control, |s| {
        speeds.push(s);
        std::ops::ControlFlow::Continue(())
    })
    .map_err(|e| e.to_string())?;
    Ok(OrdersShown {
        key,
        title,
        orders: orders.as_slice().iter().map(|o| o.order).collect(),
        speeds,
    })
}

impl OrdersShown {
    /// The γ of the units' order at `rpm`, for the design's ω0.
    pub fn gamma(&self, rpm: f64, omega0: f64) -> f64 {
        self.key.unit_order * 2.0 * std::f64::consts::PI * rpm / 60.0 / omega0
    }

    /// What the hover says at plot x `x` (`kx` converts γ to it, `ky` a): the speed nearest
    /// there, within the overlay's.
    pub fn hover_line(
        &self,
        x: f64,
        omega0: f64,
        kx: f64,
        ky: f64,
        amp: units::AmpUnit,
    ) -> Option<String> {
        let gamma = x / kx;
        let (lo, hi) = (
            self.gamma(self.key.speeds.min, omega0),
            self.gamma(self.key.speeds.max, omega0),
        );
        if !(lo..=hi).contains(&gamma) {
            return None;
        }
        let s = self.speeds.iter().min_by(|a, b| {
            let d = |s: &EngineSpeed| (self.gamma(s.rpm, omega0) - gamma).abs();
            d(a).total_cmp(&d(b))
        })?;
        let Some(st) = &s.state else {
            return Some(format!(
                "engine orders at {} rpm: {}",
                sig(s.rpm, 4),
                s.why.as_deref().unwrap_or("no steady state")
            ));
        };
        let parts: Vec<String> = st
            .orders
            .iter()
            .map(|o| format!("{}× {}", short(o.order), amp.show(o.a1 * ky)))
            .collect();
        Some(format!(
            "engine orders at {} rpm (multi-harmonic balance): half peak-to-peak a1 {} (linear \
             estimate {}), {}",
            sig(s.rpm, 4),
            amp.show(st.a1_half_peak_to_peak * ky),
            st.linear_a1_half_peak_to_peak
                .map_or("none".into(), |v| amp.show(v * ky)),
            parts.join(", ")
        ))
    }
}

impl Explorer {
    /// The overlay the current design, range and order call for, or why there is none.
    pub(super) fn orders_key(&self) -> Result<OrdersKey, String> {
        let (curve, lo, hi) = self.plot_speeds()?;
        let speeds = Speeds::new(lo, hi, SPEEDS).map_err(|e| e.to_string())?;
        Ok(OrdersKey {
            params: curve.params,
            speeds,
            unit_order: self.state.order,
        })
    }

    /// Adopts a finished overlay, and starts the next where the design moved on (not while a
    /// slider is dragged: the drag's end starts it).
    pub(super) fn poll_orders(&mut self, ctx: &egui::Context) {
        // the Engine view's order map is drawn from the same solve
        let engine_open = self.design.tab == super::design::CentralTab::Engine;
        if !self.orders.on && !engine_open {
            self.orders.job = None;
            if self.orders.shown.is_some() {
                self.orders.show(None);
            }
            return;
        }
        // a solve of a design since left is cancelled at once: the current one starts below
        let now = self.orders_key().ok();
        if self
            .orders
            .job
            .as_ref()
            .is_some_and(|(k, _)| Some(*k) != now)
        {
            self.orders.job = None;
        }
        if let Some((key, job)) = &mut self.orders.job {
            let key = *key;
            let result = match job.poll() {
                Poll::Running => return,
                Poll::Done(r) => r,
                Poll::Lost => Err("the solve stopped without a result".into()),
            };
            self.orders.job = None;
            if !self.adopt_orders(key, result) {
                return;
            }
        }
        if self.dragging {
            return;
        }
        let Some(key) = now else {
            return;
        };
        let current = self.orders.shown.as_ref().is_some_and(|s| s.key == key)
            || self.orders.failed == Some(key);
        if current {
            return;
        }
        if self.synchronous {
            self.adopt_orders(key, solve(key, &Control::default()));
            return;
        }
        match Task::spawn("engine orders", repaint_of(ctx), move |c| solve(key, c)) {
            Ok(task) => self.orders.job = Some((key, task)),
            Err(e) => self.status = Some(Status::Error(format!("engine orders: {e}"))),
        }
    }

    /// Shows a finished solve of `key`, or says why it failed (and switches the overlay off,
    /// not to try that design again); whether it succeeded.
    fn adopt_orders(&mut self, key: OrdersKey, result: Result<OrdersShown, String>) -> bool {
        match result {
            Ok(shown) => {
                let missing = shown.speeds.iter().filter(|s| s.state.is_none()).count();
                if missing > 0 {
                    self.status = Some(Status::Info(format!(
                        "engine orders: no steady state at {missing} of {} speeds",
                        shown.speeds.len()
                    )));
                }
                self.orders.show(Some(shown));
                true
            }
            Err(e) => {
                self.status = Some(Status::Error(format!("engine orders: {e}")));
                self.orders.on = false;
                self.orders.failed = Some(key);
                false
            }
        }
    }

    /// The overlay the plot draws: the last finished one, where it is of the current design,
    /// range and order.
    pub fn orders_shown(&self) -> Option<&OrdersShown> {
        let shown = self.orders.shown.as_ref()?;
        let key = self.orders_key().ok()?;
        (self.orders.on && shown.key == key).then_some(shown)
    }

    /// The last finished solve, where it is of the current design, range and order, whether
    /// or not the overlay is on (the Engine view's order map).
    pub fn orders_solved(&self) -> Option<&OrdersShown> {
        let shown = self.orders.shown.as_ref()?;
        (Ok(shown.key) == self.orders_key()).then_some(shown)
    }

    /// The switch, under the run-up's controls.
    pub(super) fn orders_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.orders.on, "engine orders")
                .on_hover_text(
                    "the design under the illustrative four-cylinder's orders 2, 4 and 6 at \
                     once (M0 is order 2's torque, the others in the engine file's proportions), \
                     over the plot's speeds: each order's a1, the total twist and its linear \
                     estimate (each order alone, added); multi-harmonic balance",
                );
            if self.orders.job.is_some() {
                ui.spinner();
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_engine_reads() {
        let (title, orders) = engine().unwrap();
        assert!(title.contains("four-cylinder"), "{title}");
        assert_eq!(orders.as_slice()[0].amplitude, 1.0);
        assert_eq!(orders.as_slice().len(), 3);
    }
}
