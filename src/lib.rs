//! fiatlux: a triangle rasterizer that runs entirely in Vulkan compute shaders, checked pixel
//! by pixel against an independent CPU reference.
//!
//! The pipeline has five stages, with one name each everywhere (shader, reference module,
//! timestamp label): **vertex**, **setup**, **binning**, **fill** and **shade**.
//!
//! ```no_run
//! use fiatlux::{scene::Scene, Backend};
//! let scene = Scene::default_scene();
//! let frame = fiatlux::render(&scene, 640, 480, Backend::Cpu)?;
//! frame.color.save("out.png").unwrap();
//! # Ok::<(), fiatlux::Error>(())
//! ```
#![warn(missing_docs)]

pub mod abi;
pub mod aov;
pub mod bench;
pub mod compare;
pub mod error;
pub mod frame;
pub mod gpu;
pub mod raster;
pub mod reference;
pub mod scene;
pub mod stats;

pub use error::{Error, Result};
pub use frame::{Frame, FrameStats, Stage, StageTimes};

/// Which renderer to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The Vulkan compute rasterizer.
    Gpu,
    /// The CPU reference.
    Cpu,
}

/// Renders a scene once with the chosen backend.
///
/// For repeated GPU frames, keep a [`gpu::GpuRenderer`] instead: it compiles its pipelines once.
pub fn render(scene: &scene::Scene, width: u32, height: u32, backend: Backend) -> Result<Frame> {
    match backend {
        Backend::Cpu => reference::render(scene, width, height),
        Backend::Gpu => gpu::GpuRenderer::new()?.render(scene, width, height),
    }
}
