//! Curves kept for comparison ("Pin"), drawn faded behind the current ones.

use crate::model::grid::Curve;

/// The pinned curves, and a count of their changes (part of the resonance plot's key).
#[derive(Default)]
pub struct Pins {
    curves: Vec<Curve>,
    generation: u64,
}

impl Pins {
    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    pub fn is_empty(&self) -> bool {
        self.curves.is_empty()
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Pins `curves` in place of any pinned now (a picture's scene).
    pub fn set(&mut self, curves: Vec<Curve>) {
        self.curves = curves;
        self.generation += 1;
    }

    /// Pins `current` where nothing is pinned, else unpins; what happened, in words.
    pub fn toggle(&mut self, current: &[Curve]) -> String {
        self.generation += 1;
        if self.curves.is_empty() {
            self.curves = current.to_vec();
            let n = self.curves.len();
            format!(
                "pinned {n} curve{}: they stay, faded, until unpinned",
                if n == 1 { "" } else { "s" }
            )
        } else {
            self.curves.clear();
            "unpinned".to_string()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DamperParams;

    /// Pin keeps the curves as they were; a second Pin lets them go; each changes the count.
    #[test]
    fn pin_keeps_the_curves_and_a_second_pin_lets_them_go() {
        let params = DamperParams::default();
        let curve = Curve {
            label: "now".into(),
            derived: params.derived().unwrap(),
            params,
            solver: crate::model::grid::Solver::DEFAULT,
            points: Vec::new(),
        };
        let mut pins = Pins::default();
        let said = pins.toggle(std::slice::from_ref(&curve));
        assert_eq!(said, "pinned 1 curve: they stay, faded, until unpinned");
        assert_eq!(pins.curves()[0].label, "now");
        assert_eq!(pins.generation(), 1);
        assert_eq!(pins.toggle(&[curve]), "unpinned");
        assert!(pins.is_empty());
        assert_eq!(pins.generation(), 2);
    }
}
