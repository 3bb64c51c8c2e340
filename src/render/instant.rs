//! What the drawings of the damper (the face-on schematic and the side section) show at one
//! instant: the bodies' angles, the friction interface's state and the oil's shear.

/// Friction state of the interface between bodies 1 and 2.
pub const STUCK: f32 = 0.0;
pub const MICROSLIP: f32 = 1.0;
pub const GROSS_SLIP: f32 = 2.0;

/// What the schematic shows at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchematicState {
    /// Absolute angles of bodies 1, 2, 3 in radians, counter-clockwise, already exaggerated.
    pub angles: [f64; 3],
    /// 0 stuck, 1 microslip, 2 gross slip ([`STUCK`], [`MICROSLIP`], [`GROSS_SLIP`]); between blends.
    pub friction_state: f32,
    /// Oil shear rate normalised to 0..1.
    pub oil_shear: f32,
    /// The section's least height of a row of labels in pixels, so that they stay apart (0:
    /// the frame's own).
    pub label_row: f32,
}

impl Default for SchematicState {
    fn default() -> Self {
        SchematicState {
            angles: [0.0; 3],
            friction_state: STUCK,
            oil_shear: 0.0,
            label_row: 0.0,
        }
    }
}
