//! Shadow-map settings and the views a shadow-casting light renders its maps from.
//!
//! Both renderers take the same views: a shadow map is a depth-only render of the scene by the
//! ordinary stages (vertex, setup, binning, fill on the GPU; vertex, setup and fill in the
//! reference), from a camera placed at the light, so its coverage follows the rasterization
//! contract exactly.  What each renderer does with the map, the lookup and its filter, is its
//! own code.
//!
//! * A **spot** light renders one perspective map covering its cone (a field of view of twice
//!   the cutoff, at most [`MAX_SPOT_FOV_DEGREES`]; points outside it are lit).
//! * A **directional** light renders one orthographic map fitted to the bounding box of the
//!   scene (every visible surface and every caster lies in it).
//! * A **point** light renders a cube of six 90-degree faces, +x, -x, +y, -y, +z, -z; the
//!   face of a point is its largest coordinate from the light ([`cube_face`]).  Faces whose
//!   frustum misses the scene's bounds are not rendered (their map is empty: lit).
//!
//! The lookup ([`ShadowSettings`]) moves the shaded point P along its normal N by
//! `normal_offset` texels and towards the light by `bias * (1 + (r + 1) tan θ)` texels (θ the
//! angle between N and the light, tan θ at most [`MAX_SLOPE`], r the filter's radius), where a
//! texel is the world size of one map texel at the point, then compares the moved point's depth
//! z/w with the map's nearest depth in each of the (2r + 1)^2 texels around it: the shadow
//! factor is the fraction of texels that do not hide it.  Texels that no triangle covers never
//! shadow, nor do texels beyond a spot's or a directional light's map.  A point light's filter
//! reaches across its cube: a tap beyond the edge of the point's face continues that face's
//! plane, so it is read from the neighbouring face its direction falls in (and compared with
//! the point's depth in that face), and the shadow is continuous where faces meet.

use super::{Camera, Light, Scene};
use glam::{Mat4, Vec3, Vec4};

/// Widest field of view a spot light's map covers: a cone wider than this is shadowed only
/// within this angle (a perspective map cannot cover 180 degrees, and texels stretch as
/// tan(fov / 2) grows).
pub const MAX_SPOT_FOV_DEGREES: f32 = 150.0;

/// Largest slope tan θ the depth bias is scaled by: beyond it (grazing light, θ > 87 degrees)
/// the bias stops growing, so a grazing light cannot push the point arbitrarily far.
pub const MAX_SLOPE: f32 = 20.0;

/// Largest shadow map side accepted.
pub const MAX_MAP_SIZE: u32 = 8192;

/// Largest percentage-closer filter kernel side accepted (7x7 = 49 comparisons per light).
pub const MAX_PCF: u32 = 7;

/// Most lights that may cast shadows in one scene: six cube faces each fill the GPU's uniform
/// buffer of views ([`crate::abi::MAX_SHADOW_VIEWS`]); with [`MAX_PCF`] this also bounds
/// shade's comparisons per pixel to 16 x 49, within lavapipe's loop-iteration budget.
pub const MAX_CASTING_LIGHTS: usize = crate::abi::MAX_SHADOW_VIEWS as usize / 6;

/// Which lights cast shadows and how their maps are made and read.
///
/// ```
/// use fiatlux::scene::{Scene, ShadowSettings};
/// let mut scene = Scene::default_scene();
/// assert!(scene.shadows.casts(0)); // the key light
/// scene.shadows.set_all(scene.lights.len(), false);
/// assert!(!scene.shadows.any(&scene));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Per light (indexed like [`Scene::lights`]), whether it casts shadows; lights beyond the
    /// end do not.
    pub casting: Vec<bool>,
    /// Side of each map in texels (a point light's six faces each).
    pub map_size: u32,
    /// Side of the percentage-closer filter kernel in texels: odd, 1 (off) to [`MAX_PCF`].
    pub pcf: u32,
    /// Slope-scaled depth bias, in texels (see the module docs).  Too small: shadow acne (a
    /// surface shadows itself in stripes); too large: peter-panning (shadows detach from their
    /// casters near contacts).
    pub bias: f32,
    /// Normal offset, in texels: the lookup point moves off the surface along its normal.
    /// Removes acne at grazing angles without a large depth bias, but shifts the shadow by as
    /// much.
    pub normal_offset: f32,
}

impl Default for ShadowSettings {
    /// No light casts; 1024-texel maps, 3x3 filter, bias 1 texel and normal offset 1 texel.
    fn default() -> Self {
        ShadowSettings {
            casting: Vec::new(),
            map_size: 1024,
            pcf: 3,
            bias: 1.0,
            normal_offset: 1.0,
        }
    }
}

impl ShadowSettings {
    /// Whether light `light` casts shadows.
    pub fn casts(&self, light: usize) -> bool {
        self.casting.get(light).copied().unwrap_or(false)
    }

    /// Turns shadows on or off for every one of `lights` lights.
    pub fn set_all(&mut self, lights: usize, on: bool) {
        self.casting = vec![on; lights];
    }

    /// Sets whether light `light` casts shadows.
    pub fn set(&mut self, light: usize, on: bool) {
        if self.casting.len() <= light {
            self.casting.resize(light + 1, false);
        }
        self.casting[light] = on;
    }

    /// Whether some light of `scene` casts shadows.
    pub fn any(&self, scene: &Scene) -> bool {
        (0..scene.lights.len()).any(|l| self.casts(l))
    }

    /// The kernel's radius r: (pcf - 1) / 2.
    pub fn radius(&self) -> u32 {
        self.pcf.saturating_sub(1) / 2
    }

    /// Checks that the settings describe shadows at all; `Err` says what is wrong.  How many
    /// lights may cast them and how large maps and kernels may be are the renderers' limits
    /// ([`crate::limits`]).
    pub(crate) fn check(&self) -> std::result::Result<(), String> {
        if self.map_size == 0 {
            return Err(format!(
                "shadow map_size {} must be in 1..={MAX_MAP_SIZE}",
                self.map_size
            ));
        }
        if self.pcf == 0 || self.pcf.is_multiple_of(2) {
            return Err(format!(
                "shadow pcf {} must be odd, from 1 (off) to {MAX_PCF}",
                self.pcf
            ));
        }
        let ok = |v: f32| v.is_finite() && (0.0..=1e4).contains(&v);
        if !ok(self.bias) || !ok(self.normal_offset) {
            return Err(format!(
                "shadow bias {} and normal_offset {} must be finite, in [0, 10000] texels",
                self.bias, self.normal_offset
            ));
        }
        Ok(())
    }
}

/// One map a light renders: its camera and projection.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowView {
    /// The light's camera: its eye, orientation, near and far planes (and field of view, when
    /// perspective).
    pub camera: Camera,
    /// World -> clip of the map (Vulkan conventions, depth z/w in [0, 1]).
    pub view_proj: Mat4,
    /// Orthographic (directional light) rather than perspective.
    pub ortho: bool,
    /// World size of one texel: at view distance 1 for a perspective map (multiply by the clip
    /// w of the point), everywhere for an orthographic one.
    pub texel: f32,
    /// The map's frustum misses the scene: nothing to render, the map is empty.
    pub empty: bool,
}

fn corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|k| {
        Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// An up vector not parallel to `dir`.
fn up_for(dir: Vec3) -> Vec3 {
    if dir.normalize().cross(Vec3::Y).length() < 1e-3 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// The face of a point light's cube map that direction `d` (from the light) falls in: 0 +x,
/// 1 -x, 2 +y, 3 -y, 4 +z, 5 -z; ties go to x, then y.
pub fn cube_face(d: [f64; 3]) -> usize {
    let a = d.map(f64::abs);
    if a[0] >= a[1] && a[0] >= a[2] {
        usize::from(d[0] < 0.0)
    } else if a[1] >= a[2] {
        2 + usize::from(d[1] < 0.0)
    } else {
        4 + usize::from(d[2] < 0.0)
    }
}

/// Near and far planes of a perspective map at `eye` covering the box (lo, hi).
fn near_far(eye: Vec3, lo: Vec3, hi: Vec3) -> (f32, f32) {
    let far = corners(lo, hi)
        .iter()
        .map(|c| (*c - eye).length())
        .fold(0.0f32, f32::max)
        * 1.01
        + 1e-3;
    let nearest = eye.clamp(lo, hi).distance(eye);
    ((nearest * 0.99).max(far * 1e-3), far)
}

/// Whether the box (lo, hi) lies entirely outside one plane of the frustum of `view_proj`.
fn box_outside(view_proj: Mat4, lo: Vec3, hi: Vec3) -> bool {
    let clip: Vec<Vec4> = corners(lo, hi)
        .iter()
        .map(|c| view_proj * c.extend(1.0))
        .collect();
    let planes: [fn(&Vec4) -> f32; 6] = [
        |c| c.z,
        |c| c.w - c.z,
        |c| c.w + c.x,
        |c| c.w - c.x,
        |c| c.w + c.y,
        |c| c.w - c.y,
    ];
    planes.iter().any(|p| clip.iter().all(|c| p(c) < 0.0))
}

fn perspective(eye: Vec3, dir: Vec3, fov_y: f32, bounds: (Vec3, Vec3), size: u32) -> ShadowView {
    let (near, far) = near_far(eye, bounds.0, bounds.1);
    let camera = Camera {
        eye,
        target: eye + dir,
        up: up_for(dir),
        fov_y,
        near,
        far,
        ortho_half_height: None,
    };
    let view_proj = camera.projection(1.0) * camera.view();
    ShadowView {
        texel: 2.0 * (fov_y * 0.5).tan() / size as f32,
        empty: box_outside(view_proj, bounds.0, bounds.1),
        camera,
        view_proj,
        ortho: false,
    }
}

/// The views light `light` of `scene` renders its maps from (none if it casts no shadows or
/// the scene is empty): one for a spot or directional light, six for a point light.
pub fn light_views(scene: &Scene, light: usize) -> Vec<ShadowView> {
    let (Some(l), true) = (scene.lights.get(light), scene.shadows.casts(light)) else {
        return Vec::new();
    };
    let Some(bounds) = scene.bounds() else {
        return Vec::new();
    };
    let size = scene.shadows.map_size;
    match *l {
        Light::Spot {
            position,
            direction,
            cutoff,
            ..
        } => {
            let fov = (2.0 * cutoff).min(MAX_SPOT_FOV_DEGREES.to_radians());
            vec![perspective(
                position,
                direction.normalize(),
                fov,
                bounds,
                size,
            )]
        }
        Light::Point { position, .. } => {
            let dirs = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
            dirs.iter()
                .map(|&d| perspective(position, d, 90f32.to_radians(), bounds, size))
                .collect()
        }
        Light::Directional { direction, .. } => {
            let d = direction.normalize();
            let (lo, hi) = bounds;
            let centre = (lo + hi) * 0.5;
            let radius = ((hi - lo) * 0.5).length().max(1e-3);
            let mut camera = Camera {
                eye: centre - d * (2.0 * radius),
                target: centre,
                up: up_for(d),
                fov_y: 1.0,
                near: 0.1,
                far: 1.0,
                ortho_half_height: None,
            };
            let view = camera.view();
            let (mut vlo, mut vhi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for c in corners(lo, hi) {
                let v = view.transform_point3(c);
                vlo = vlo.min(v);
                vhi = vhi.max(v);
            }
            // A margin of 1% (and at least a hair) keeps the box's own faces inside the map.
            let pad = (vhi - vlo).max_element() * 0.01 + 1e-4;
            let (l, r) = (vlo.x - pad, vhi.x + pad);
            let (b, t) = (vlo.y - pad, vhi.y + pad);
            // View space looks down -z: distances are -z.
            let (n, f) = ((-vhi.z - pad).max(1e-4), -vlo.z + pad);
            camera.near = n;
            camera.far = f;
            let proj = Mat4::from_cols(
                Vec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
                Vec4::new(0.0, -2.0 / (t - b), 0.0, 0.0),
                Vec4::new(0.0, 0.0, -1.0 / (f - n), 0.0),
                Vec4::new(-(r + l) / (r - l), (t + b) / (t - b), -n / (f - n), 1.0),
            );
            vec![ShadowView {
                camera,
                view_proj: proj * view,
                ortho: true,
                texel: (r - l).max(t - b) / size as f32,
                empty: false,
            }]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_faces_follow_the_largest_coordinate() {
        assert_eq!(cube_face([1.0, 0.5, -0.5]), 0);
        assert_eq!(cube_face([-1.0, 0.5, -0.5]), 1);
        assert_eq!(cube_face([0.1, 2.0, -0.5]), 2);
        assert_eq!(cube_face([0.1, -2.0, -0.5]), 3);
        assert_eq!(cube_face([0.1, 0.2, 0.5]), 4);
        assert_eq!(cube_face([0.1, 0.2, -0.5]), 5);
        assert_eq!(cube_face([1.0, 1.0, 1.0]), 0);
    }

    #[test]
    fn directional_map_holds_the_scene_in_its_depth_range() {
        let mut scene = Scene::default_scene();
        scene.lights = vec![Light::directional(Vec3::new(1.0, -1.5, -1.0), Vec3::ONE)];
        scene.shadows.set_all(1, true);
        let views = light_views(&scene, 0);
        assert_eq!(views.len(), 1);
        let (lo, hi) = scene.bounds().unwrap();
        for c in corners(lo, hi) {
            let q = views[0].view_proj * c.extend(1.0);
            for k in 0..3 {
                let lim = if k == 2 { (0.0, 1.0) } else { (-1.0, 1.0) };
                assert!(q[k] / q.w > lim.0 && q[k] / q.w < lim.1, "{c} -> {q}");
            }
        }
    }

    #[test]
    fn point_light_above_the_scene_skips_the_upward_face() {
        let scene = Scene::default_scene();
        let views = light_views(&scene, 0);
        assert_eq!(views.len(), 6);
        assert!(views[2].empty, "+y looks away from the scene");
        assert!(!views[3].empty);
    }
}
