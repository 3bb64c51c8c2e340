//! The named design figures a study can optimise ([`Objective`]): what each means, its unit, the
//! direction a designer wants it to go, and its value for one steady state. How a figure is
//! found over a band is [`super::band_scan`]'s and [`super::objective`]'s.

use crate::model::ModelError;
use crate::model::steady::SteadyState;

/// Which way a designer wants an objective to go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    Minimise,
    Maximise,
}

impl Direction {
    pub fn name(self) -> &'static str {
        match self {
            Direction::Minimise => "minimise",
            Direction::Maximise => "maximise",
        }
    }

    /// Whether `a` is better than `b` in this direction.
    pub fn better(self, a: f64, b: f64) -> bool {
        match self {
            Direction::Minimise => a < b,
            Direction::Maximise => a > b,
        }
    }
}

/// The named design figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Objective {
    PeakA1,
    PeakA2,
    PeakTorqueRatio,
    PeakHeatDiscs,
    PeakHeatOil,
    WorkDiscs,
    GammaPeakA1,
    Solutions,
}

/// What a user needs to know about an objective.
#[derive(Clone, Copy, Debug)]
pub struct ObjectiveInfo {
    pub objective: Objective,
    pub name: &'static str,
    pub unit: &'static str,
    pub direction: Direction,
    pub meaning: &'static str,
}

/// Every objective, in the order `damper-explorer objectives` lists them.
pub const OBJECTIVES: [ObjectiveInfo; 8] = [
    ObjectiveInfo {
        objective: Objective::PeakA1,
        name: "peak-a1",
        unit: "–",
        direction: Direction::Minimise,
        meaning: "largest disc twist a1 = A1/φst in the band, over every coexisting steady state",
    },
    ObjectiveInfo {
        objective: Objective::PeakA2,
        name: "peak-a2",
        unit: "–",
        direction: Direction::Minimise,
        meaning: "largest oil-gap twist a2 = A2/φst in the band, over every coexisting steady state",
    },
    ObjectiveInfo {
        objective: Objective::PeakTorqueRatio,
        name: "peak-torque-ratio",
        unit: "–",
        direction: Direction::Minimise,
        meaning: "largest friction-loop torque over the slip torque Ms; above 1 the discs reach gross slip",
    },
    ObjectiveInfo {
        objective: Objective::PeakHeatDiscs,
        name: "peak-heat-discs",
        unit: "W",
        direction: Direction::Minimise,
        meaning: "largest mean heat flow into the friction discs (their thermal load)",
    },
    ObjectiveInfo {
        objective: Objective::PeakHeatOil,
        name: "peak-heat-oil",
        unit: "W",
        direction: Direction::Minimise,
        meaning: "largest mean power taken by the oil (negative where the printed coupling feeds energy in)",
    },
    ObjectiveInfo {
        objective: Objective::WorkDiscs,
        name: "work-discs",
        unit: "J",
        direction: Direction::Maximise,
        meaning: "largest friction work per cycle: the energy the discs take out of each vibration cycle",
    },
    ObjectiveInfo {
        objective: Objective::GammaPeakA1,
        name: "gamma-peak-a1",
        unit: "–",
        direction: Direction::Maximise,
        meaning: "frequency ratio γ = ω/ω0 where a1 peaks (a band only); higher keeps the resonance above the running range",
    },
    ObjectiveInfo {
        objective: Objective::Solutions,
        name: "solutions",
        unit: "count",
        direction: Direction::Minimise,
        meaning: "most coexisting steady states at one γ; above 1 is a jump region, where the response depends on history",
    },
];

impl Objective {
    pub fn info(self) -> &'static ObjectiveInfo {
        OBJECTIVES
            .iter()
            .find(|i| i.objective == self)
            .expect("OBJECTIVES lists every Objective")
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    pub fn direction(self) -> Direction {
        self.info().direction
    }

    pub fn parse(name: &str) -> Result<Objective, ModelError> {
        OBJECTIVES
            .iter()
            .find(|i| i.name == name)
            .map(|i| i.objective)
            .ok_or_else(|| {
                ModelError::Malformed(format!(
                    "unknown objective '{name}' (known: {})",
                    OBJECTIVES.map(|i| i.name).join(", ")
                ))
            })
    }

    /// The objective's figure of one steady state (every objective but `solutions`).
    pub fn of_state(self, s: &SteadyState) -> f64 {
        match self {
            Objective::PeakA1 | Objective::GammaPeakA1 => s.a1,
            Objective::PeakA2 => s.a2,
            Objective::PeakTorqueRatio => s.torque_amplitude / s.ms,
            Objective::PeakHeatDiscs => s.heat_discs,
            Objective::PeakHeatOil => s.heat_oil,
            Objective::WorkDiscs => s.energy_discs,
            Objective::Solutions => 1.0,
        }
    }
}
