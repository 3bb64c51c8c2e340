//! A map drawn to a PNG (placeholder until the renderer's map view exists).

use std::path::Path;

use super::CliError;
use super::map::PictureArgs;
use crate::model::map::MapResult;

pub struct Painter;

impl Painter {
    pub fn new(_picture: &PictureArgs) -> Result<Painter, CliError> {
        Err(CliError::Run("PNG maps are not drawn yet".into()))
    }

    pub fn write(&mut self, _r: &MapResult, _path: &Path) -> Result<(), CliError> {
        Err(CliError::Run("PNG maps are not drawn yet".into()))
    }
}
