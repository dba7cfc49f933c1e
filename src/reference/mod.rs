//! The CPU reference renderer.
use crate::{Frame, Result, scene::Scene};
/// Renders with the reference.
pub fn render(_scene: &Scene, _width: u32, _height: u32) -> Result<Frame> { todo!() }
