//! [`Screen`]: a camera and viewport for which object-space points are placed at known
//! pixel positions, for pixel-exact geometry.

use fiatlux::raster::object_clip_matrix;
use fiatlux::scene::{procedural, Camera, Light, Material, Mesh, Scene};
use glam::{Mat4, Vec3};

/// A camera and viewport for which object positions map to known pixels.  Points are placed
/// by searching the f32 value whose *unrounded* sub-pixel coordinate (contract steps 1 and 4,
/// replicated here) is nearest to the wanted pixel position, so vertices land where a case
/// needs them (on pixel centres, a hair beside them, ...) and a test can say exactly where.
///
/// The eye is at (0, 0, 1) looking down -z with a 90 degree vertical field of view, so clip w
/// is `1 - z` and the plane z = 0 is at distance 1; near 0.25 and far 4.
pub struct Screen {
    /// Viewport width in pixels.
    pub w: u32,
    /// Viewport height in pixels.
    pub h: u32,
    /// The clip matrix of an object with the identity transform.
    pub m: Mat4,
}

impl Screen {
    /// Distance of the near plane.
    pub const NEAR: f32 = 0.25;
    /// Distance of the far plane.
    pub const FAR: f32 = 4.0;

    /// The camera described above.
    pub fn camera() -> Camera {
        Camera {
            eye: Vec3::Z,
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: std::f32::consts::FRAC_PI_2,
            near: Self::NEAR,
            far: Self::FAR,
            ortho_half_height: None,
        }
    }

    /// The screen of a `w` x `h` viewport.
    pub fn new(w: u32, h: u32) -> Self {
        // The library's own f32 clip matrix of an object with the identity transform, so the
        // placement below reproduces what both backends compute.
        let mut s = Scene::new(Self::camera());
        let m = s.add_material(Material::default());
        s.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        Screen {
            w,
            h,
            m: object_clip_matrix(&s, 0, w, h),
        }
    }

    /// A lit scene with this camera.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::new(Self::camera());
        s.lights.push(Light::point(
            Vec3::new(0.4, 0.6, 1.5),
            Vec3::splat(0.9),
            Vec3::new(1.0, 0.0, 0.1),
        ));
        s
    }

    /// Contract step 1: the clip position, operation by operation in f32.
    pub fn clip(&self, p: Vec3) -> [f32; 4] {
        let (c0, c1, c2, c3) = (self.m.col(0), self.m.col(1), self.m.col(2), self.m.col(3));
        let c = |k: usize| ((c0[k] * p.x + c1[k] * p.y) + c2[k] * p.z) + c3[k];
        [c(0), c(1), c(2), c(3)]
    }

    /// Contract step 4 before rounding: sub-pixel coordinates (256 per pixel).
    pub fn subpixel(&self, p: Vec3) -> (f32, f32) {
        let c = self.clip(p);
        let (sx, sy) = (self.w as f32 * 128.0, self.h as f32 * 128.0);
        ((c[0] / c[3] + 1.0) * sx, (c[1] / c[3] + 1.0) * sy)
    }

    /// Contract step 4: the snapped sub-pixel coordinates.
    pub fn snapped(&self, p: Vec3) -> (i32, i32) {
        let (x, y) = self.subpixel(p);
        (x.round_ties_even() as i32, y.round_ties_even() as i32)
    }

    /// The point of plane `z` whose unrounded position is nearest to pixel position (px, py)
    /// (pixel (i, j) spans [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5)).
    pub fn at(&self, px: f64, py: f64, z: f32) -> Vec3 {
        let mut p = self.approx(px, py, z);
        // x and y do not interact for this camera; the second pass only confirms it.
        for _ in 0..2 {
            p.x = nearest(px * 256.0, |x| self.subpixel(Vec3::new(x, p.y, z)).0 as f64);
            p.y = nearest(py * 256.0, |y| self.subpixel(Vec3::new(p.x, y, z)).1 as f64);
        }
        p
    }

    /// The analytic inverse, for bulk or far-away geometry where a fraction of a sub-pixel
    /// step does not matter.
    pub fn approx(&self, px: f64, py: f64, z: f32) -> Vec3 {
        let m = |c: usize, k: usize| self.m.col(c)[k] as f64;
        let z64 = z as f64;
        let w = m(2, 3) * z64 + m(3, 3);
        let nx = px / (self.w as f64 * 0.5) - 1.0;
        let ny = py / (self.h as f64 * 0.5) - 1.0;
        Vec3::new(
            ((nx * w - m(3, 0) - m(2, 0) * z64) / m(0, 0)) as f32,
            ((ny * w - m(3, 1) - m(2, 1) * z64) / m(1, 1)) as f32,
            z,
        )
    }

    /// The unrounded pixel position of `p`, for reporting.
    pub fn pixel_of(&self, p: Vec3) -> (f64, f64) {
        let (x, y) = self.subpixel(p);
        (x as f64 / 256.0, y as f64 / 256.0)
    }

    /// The z of the screen-parallel plane whose depth z/w is `depth`: depth =
    /// F (1 - near / d) at view distance d, F = far / (far - near).
    pub fn z_for_depth(depth: f64) -> f32 {
        let (n, f) = (Self::NEAR as f64, Self::FAR as f64);
        let d = n / (1.0 - depth * (f - n) / f);
        (1.0 - d) as f32
    }

    /// A mesh from pixel positions on plane `z`, placed exactly, normals facing the eye.
    pub fn mesh(&self, pts: &[(f64, f64)], triangles: &[[u32; 3]], z: f32) -> Mesh {
        let positions = pts.iter().map(|&(x, y)| self.at(x, y, z)).collect();
        Self::facing(positions, triangles.to_vec())
    }

    /// A mesh of these positions with every normal facing the eye (+z), no polygon edges.
    pub fn facing(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh {
            normals: vec![Vec3::Z; positions.len()],
            positions,
            triangles,
            polygon_edges: Vec::new(),
            uvs: Vec::new(),
        }
    }

    /// This camera's scene with one object.
    pub fn scene_with(&self, mesh: Mesh, material: Material) -> Scene {
        let mut s = self.scene();
        let m = s.add_material(material);
        s.add_object(mesh, Mat4::IDENTITY, m);
        s
    }
}

/// Ordered integer key of an f32 (negative values below positive ones), for bisection over
/// every representable value.
fn key(f: f32) -> i64 {
    let b = f.to_bits();
    if b >> 31 == 0 {
        b as i64
    } else {
        -((b & 0x7fff_ffff) as i64)
    }
}

fn unkey(k: i64) -> f32 {
    if k >= 0 {
        f32::from_bits(k as u32)
    } else {
        f32::from_bits((-k) as u32 | 0x8000_0000)
    }
}

/// The f32 in [-1e7, 1e7] whose image under the monotonic `g` is nearest to `target`.
fn nearest(target: f64, g: impl Fn(f32) -> f64) -> f32 {
    let up = g(1.0) > g(-1.0);
    let reached = |k: i64| {
        let v = g(unkey(k));
        if up {
            v >= target
        } else {
            v <= target
        }
    };
    let (mut lo, mut hi) = (key(-1e7), key(1e7));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if reached(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let err = |k: i64| (g(unkey(k)) - target).abs();
    unkey(if err(lo - 1) < err(lo) { lo - 1 } else { lo })
}
