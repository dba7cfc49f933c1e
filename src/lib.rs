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

// README.md's Rust example is compiled as a doctest, so that it cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The structs and constants shared with the GLSL shaders: an internal ABI, public only for the
/// project's own tests; [`NO_TRIANGLE`], [`TILE_SIZE`] and [`MAX_VIEWPORT`] are re-exported.
#[doc(hidden)]
pub mod abi;
pub mod aov;
pub mod compare;
pub mod error;
pub mod frame;
pub mod gpu;
pub mod limits;
pub mod raster;
pub mod reference;
pub mod scene;
pub mod stats;

pub use abi::{MAX_VIEWPORT, NO_TRIANGLE, TILE_SIZE};
pub use error::{Error, Result};
pub use frame::{Frame, FrameStats, Outputs, Stage, StageTimes};
/// The vector maths crate of the scene API, re-exported so that callers use the same version.
pub use glam;
/// The image crate of [`Frame::color`], re-exported so that callers use the same version.
pub use image;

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
