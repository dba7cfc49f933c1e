//! Vertex stage of the reference: clip positions in f32 (contract step 1, because they decide
//! coverage and must match the GPU bit for bit) and world-space attributes in f64 (they only
//! feed depth and shading, where the reference wants as much precision as it can get).

use crate::scene::Scene;
use glam::{DMat3, DVec3, Mat4, Vec3};

/// Every vertex of the scene, objects concatenated in order.
pub(super) struct Vertices {
    /// Clip-space position `(x, y, z, w)`, f32, exactly as in contract step 1.
    pub clip: Vec<[f32; 4]>,
    /// World-space position, f64.
    pub world: Vec<DVec3>,
    /// World-space normal through the normal matrix, f64, not normalised (normalisation
    /// happens after interpolation, in the shade stage).
    pub normal: Vec<DVec3>,
    /// Index of each object's first vertex in the arrays above.
    pub base: Vec<usize>,
}

/// Contract step 1, written out with scalar f32 operations in the contract's order.
///
/// glam's `Mat4 * Vec4` is not used on purpose: its SIMD code may add the terms in another
/// order, and a different rounding would move a vertex by one ulp and change coverage.
/// Rust never contracts `a * b + c` into a fused multiply-add, so each line below is one
/// rounded multiply followed by one rounded add, as in the `precise` shader code.
pub(super) fn clip_position(m: &Mat4, p: Vec3) -> [f32; 4] {
    let (c0, c1, c2, c3) = (m.x_axis, m.y_axis, m.z_axis, m.w_axis);
    let mut out = [0.0f32; 4];
    for (k, o) in out.iter_mut().enumerate() {
        let xy = c0[k] * p.x + c1[k] * p.y;
        let xyz = xy + c2[k] * p.z;
        *o = xyz + c3[k];
    }
    out
}

/// Runs the vertex stage for every object of `scene` at the given resolution.
pub(super) fn run(scene: &Scene, view_proj: glam::Mat4) -> Vertices {
    let n = scene.vertex_count();
    let mut v = Vertices {
        clip: Vec::with_capacity(n),
        world: Vec::with_capacity(n),
        normal: Vec::with_capacity(n),
        base: Vec::with_capacity(scene.objects.len()),
    };
    for object in &scene.objects {
        v.base.push(v.clip.len());
        // The f32 product of raster::object_clip_matrix, with the view the frame renders.
        let clip = view_proj * object.transform;
        let model = object.transform.as_dmat4();
        // Normals transform by the inverse transpose so that they stay perpendicular to the
        // surface under non-uniform scaling; computed in f64 from the f64 model matrix.
        let normal_matrix = DMat3::from_mat4(model).inverse().transpose();
        for (k, &p) in object.mesh.positions.iter().enumerate() {
            v.clip.push(clip_position(&clip, p));
            // project_point3 divides by w: for the affine transforms of real scenes w is
            // exactly 1, and for a projective one it is the point the clip position shows.
            v.world.push(model.project_point3(p.as_dvec3()));
            let n = object.mesh.normals.get(k).copied().unwrap_or(Vec3::ZERO);
            v.normal.push(normal_matrix * n.as_dvec3());
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn clip_position_matches_matrix_product_for_exact_values() {
        // Small integers make every operation exact, so any summation order agrees and the
        // scalar code can be checked against glam's product.
        let m = Mat4::from_cols(
            Vec4::new(1.0, 2.0, 3.0, 4.0),
            Vec4::new(5.0, 6.0, 7.0, 8.0),
            Vec4::new(9.0, 10.0, 11.0, 12.0),
            Vec4::new(13.0, 14.0, 15.0, 16.0),
        );
        let p = Vec3::new(1.0, -2.0, 3.0);
        let expect = m * p.extend(1.0);
        assert_eq!(clip_position(&m, p), expect.to_array());
    }
}
