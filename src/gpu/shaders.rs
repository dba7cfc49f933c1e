//! The SPIR-V of every stage, compiled by build.rs from shaders/ and embedded here.

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// vertex stage.
pub const VERTEX: &[u8] = spirv!("vertex");
/// setup stage.
pub const SETUP: &[u8] = spirv!("setup");
/// binning stage, triangles that touch few tiles (count and scatter passes).
pub const BINNING: &[u8] = spirv!("binning");
/// binning stage, triangles that touch many tiles.
pub const BINNING_LARGE: &[u8] = spirv!("binning_large");
/// binning stage, prefix sum of the tile counts.
pub const BINNING_SCAN: &[u8] = spirv!("binning_scan");
/// Writes indirect dispatch arguments from a counter.
pub const INDIRECT: &[u8] = spirv!("indirect");
/// fill stage.
pub const FILL: &[u8] = spirv!("fill");
/// shade stage.
pub const SHADE: &[u8] = spirv!("shade");
