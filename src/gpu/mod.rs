//! The Vulkan compute path.
use crate::{Frame, Result, scene::Scene};
/// GPU renderer.
pub struct GpuRenderer;
impl GpuRenderer {
    /// New.
    pub fn new() -> Result<Self> { todo!() }
    /// Render.
    pub fn render(&mut self, _scene: &Scene, _width: u32, _height: u32) -> Result<Frame> { todo!() }
}
