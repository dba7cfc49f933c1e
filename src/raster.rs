//! The rasterization contract both backends implement, and the host-side tiling maths.
//!
//! Coverage must agree between the GPU path and the CPU reference bit for bit, so the steps
//! that decide it are specified here operation by operation, in IEEE-754 binary32 arithmetic
//! with no fused multiply-add (the shaders mark these values `precise`):
//!
//! 1. **Clip position.** For object matrix `M = projection * view * model` (computed once on the
//!    host in f32 by [`object_clip_matrix`], column-major `M[col][row]`) and object-space vertex
//!    `(x, y, z)`: `c[k] = ((M[0][k]*x + M[1][k]*y) + M[2][k]*z) + M[3][k]` for k = 0..3.
//!    A triangle with any non-finite clip coordinate is dropped.
//! 2. **Plane distances**, in this order: near `z`; far `w - z`; left `gx*w + x`; right
//!    `gx*w - x`; top `gy*w + y`; bottom `gy*w - y`, where `gx, gy` are the guard-band bounds of
//!    [`ndc_scale`].  A vertex is inside a plane when its distance is `>= 0`.
//! 3. **Clipping.** A triangle with all three vertices outside one plane is rejected.  One with
//!    every vertex inside every plane is kept as it is.  Otherwise it is clipped by
//!    Sutherland-Hodgman against each plane in the order above: walking the polygon edges
//!    (cur, next), cur is kept when inside; where the edge crosses the plane the new vertex is
//!    computed *from the inside end `a` toward the outside end `b`*, so that two triangles
//!    sharing an edge produce the same point: `t = da / (da - db)`, `v[k] = a[k] + t*(b[k] - a[k])`.
//!    Distances are recomputed from coordinates for each plane.  Fewer than 3 vertices: rejected.
//! 4. **Snapping.** Each polygon vertex maps to sub-pixel coordinates (8 bits, y down)
//!    `X = roundEven((x / w + 1) * sx)`, `Y = roundEven((y / w + 1) * sy)`, with `sx = width*128`,
//!    `sy = height*128` (exact in f32), as i32.
//! 5. **Triangles** are the fan `(p0, p_i, p_i+1)` of the clipped polygon.  Each has the signed
//!    area `A = (X1-X0)(Y2-Y0) - (Y1-Y0)(X2-X0)` (i64).  `A == 0`: culled.  `A < 0` is
//!    front-facing (counter-clockwise as the viewer sees it, the OBJ convention); `A > 0` is
//!    back-facing and culled when the object's material is one-sided.  A triangle whose
//!    bounding box holds no pixel centre of the viewport covers nothing and is culled too.
//! 6. **Coverage.** Pixel (x, y) has its centre at `(256x + 128, 256y + 128)`.  It is covered
//!    when the centre is strictly inside each edge, or exactly on an edge that is a *top* edge
//!    (horizontal, with the third vertex below it) or a *left* edge (not horizontal, with the
//!    triangle's interior to its right), as in Vulkan's rasterization rules.
//! 7. **Visibility.** Of the triangles covering a pixel, the one with the smallest depth z/w at
//!    the pixel centre wins; equal depths go to the smaller triangle id.  Triangle ids number
//!    the scene's triangles object by object, in order.
//! 8. **Shading** (f32 on the GPU, f64 in the reference): perspective-correct interpolation of
//!    the world position and of the world normal, then the Phong equation of
//!    [`crate::reference`]'s docs.  Back faces of two-sided materials use the negated normal.

use crate::abi::{GUARD_BAND_PX, MAX_VIEWPORT, SUBPIXEL_HALF, TILE_SIZE};
use crate::scene::Scene;
use crate::{Error, Result};
use glam::Mat4;

/// Largest difference in depth (z/w) between two surfaces for which the backends may pick
/// different winners: the GPU evaluates depth in f32 from a plane equation, the reference in
/// f64 by ray casting, and f32 carries ~6e-8 relative error per operation.
pub const DEPTH_TIE_EPSILON: f64 = 1e-5;

/// The clip matrix `projection * view * model` of one object, in f32.
pub fn object_clip_matrix(scene: &Scene, object: usize, width: u32, height: u32) -> Mat4 {
    scene.view_projection(width, height) * scene.objects[object].transform
}

/// `(sx, sy, gx, gy)`: NDC -> sub-pixel scale per axis and the guard band as NDC bounds.
///
/// `gx = GUARD_BAND_PX / (width / 2)`: a clipped vertex lies at most GUARD_BAND_PX pixels from
/// the viewport centre, which keeps every sub-pixel coordinate under 2^24 (see abi.rs).
pub fn ndc_scale(width: u32, height: u32) -> [f32; 4] {
    let (w, h) = (width as f32, height as f32);
    [
        w * SUBPIXEL_HALF as f32,
        h * SUBPIXEL_HALF as f32,
        GUARD_BAND_PX / (w * 0.5),
        GUARD_BAND_PX / (h * 0.5),
    ]
}

/// Number of tiles (columns, rows) covering the viewport.
pub(crate) fn tile_grid(width: u32, height: u32) -> (u32, u32) {
    (width.div_ceil(TILE_SIZE), height.div_ceil(TILE_SIZE))
}

/// Refuses sizes that cannot be rendered: zero, or larger than `device_max` (or MAX_VIEWPORT).
pub fn check_resolution(width: u32, height: u32, device_max: u32) -> Result<()> {
    let max = device_max.min(MAX_VIEWPORT);
    let reason = if width == 0 || height == 0 {
        Some("width and height must be at least 1".to_string())
    } else if width > max || height > max {
        Some(format!("the largest supported side is {max} pixels"))
    } else {
        None
    };
    match reason {
        Some(reason) => Err(Error::Resolution {
            width,
            height,
            reason,
        }),
        None => Ok(()),
    }
}

/// Converts a colour channel in [0, 1] (clamped) to a byte, rounding to nearest.
pub fn to_unorm8(c: f64) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}
