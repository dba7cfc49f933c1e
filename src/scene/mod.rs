//! Scene description shared by both backends: meshes, materials, lights and the camera.
//!
//! A [`Scene`] is plain data.  Build one in code from the procedural meshes in
//! [`procedural`], or load an OBJ file with [`Scene::from_obj`].

pub mod asset_path;
pub mod camera;
pub mod file;
pub mod gltf;
pub mod mesh;
mod mtl;
mod mtl_maps;
mod normals;
pub mod obj;
mod obj_scan;
pub mod presets;
pub mod procedural;
pub mod shadow;
pub mod texture;
pub mod views;

pub use camera::Camera;
pub use mesh::{Mesh, NormalKind};
pub use shadow::ShadowSettings;
pub use texture::{MapKind, MaterialMaps, TextureFilter, TextureMap, Wrap};

use crate::{Error, Result};
use glam::{Mat3, Mat4, Vec3, Vec4};
use std::sync::Arc;

/// Phong material coefficients (lecture notation: k_a, k_d, k_s, n).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name (from the MTL file, or chosen in code).
    pub name: String,
    /// Ambient reflection coefficient k_a per RGB channel.
    pub ambient: Vec3,
    /// Diffuse reflection coefficient k_d per RGB channel.
    pub diffuse: Vec3,
    /// Specular reflection coefficient k_s per RGB channel.
    pub specular: Vec3,
    /// Specular exponent n.
    pub shininess: f32,
    /// The metallic-roughness parameters [`Shading::Pbr`] evaluates instead of the Phong
    /// coefficients (k_a still gives the ambient term).
    pub pbr: Pbr,
    /// Two-sided materials are drawn from both sides, back faces lit with the negated normal;
    /// one-sided ones cull back faces.
    pub two_sided: bool,
    /// How the illumination equation is evaluated over a triangle.
    pub shading: Shading,
    /// Blinn-Phong: the specular term uses (N.H)^n with the half vector H = norm(L + V)
    /// instead of the lecture's (R.V)^n.
    pub blinn: bool,
    /// Texture maps multiplying the coefficients or perturbing the normal (none by default).
    pub maps: MaterialMaps,
    /// `Some`: the surface has holes where its alpha is below a threshold (glTF's alphaMode
    /// MASK, MTL's `map_d` and `d`); the alpha channel comes from the
    /// [`MapKind::Alpha`] map.
    pub cutout: Option<Cutout>,
}

/// A cut-out: the surface is present at a sample where `alpha` times the alpha map's value
/// there is at least `cutoff` (the rule, exact on both renderers, is step 6 of
/// [`crate::raster`]).  Shadow maps honour it; the colour of what is kept is unchanged (no
/// blending).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutout {
    /// The constant alpha (glTF's baseColorFactor.a, MTL's `d`), multiplying the map's.
    pub alpha: f32,
    /// The threshold (glTF's alphaCutoff, 0.5 by default).
    pub cutoff: f32,
}

impl Cutout {
    /// A cut-out at `cutoff` with a constant alpha of 1 (the map alone decides).
    pub fn at(cutoff: f32) -> Cutout {
        Cutout { alpha: 1.0, cutoff }
    }
}

/// Where the illumination equation is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shading {
    /// One colour per triangle: the equation at the triangle's centroid with its face normal
    /// (the triangle's, not the original n-gon's: files are triangulated on load).
    Flat,
    /// The equation at the vertices (vertex normals), colours interpolated
    /// perspective-correctly.
    Gouraud,
    /// Normals interpolated perspective-correctly, the equation per pixel in world space.
    #[default]
    Phong,
    /// Cel shading: Phong's per-pixel evaluation with N.L quantised up to one of `bands`
    /// levels (ceil(N.L * bands) / bands) and the specular factor down to one
    /// (floor(s * bands) / bands), so light falls in flat bands with hard edges.
    Toon {
        /// Number of levels, at least 1.
        bands: u32,
    },
    /// The metallic-roughness BRDF of glTF 2.0 (its Appendix B) per pixel, from the
    /// material's [`Pbr`] parameters: GGX (Trowbridge-Reitz) distribution, Smith
    /// height-correlated visibility, Schlick's Fresnel on a dielectric (F0 = 0.04) over a
    /// Lambertian base, mixed by metalness with a conductor of F0 = base colour.  A light adds
    /// pi f_r I_p (N.L), so that a white Lambertian surface facing it shows I_p as the
    /// lecture's diffuse term does; the ambient term is I_a k_a and the emission is added.
    Pbr,
}

/// Smallest roughness [`Shading::Pbr`] evaluates (smaller values are raised to it): below it
/// the GGX lobe is narrower than f32 resolves at its peak, and the renderers would disagree.
pub const PBR_MIN_ROUGHNESS: f32 = 0.03;

/// The parameters of [`Shading::Pbr`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pbr {
    /// Base colour (linear RGB, 0..1); the diffuse map multiplies it.
    pub base_color: Vec3,
    /// Metalness in [0, 1].
    pub metallic: f32,
    /// Perceptual roughness in [0, 1] (alpha = roughness^2), at least [`PBR_MIN_ROUGHNESS`]
    /// when evaluated.
    pub roughness: f32,
    /// Emitted radiance (RGB), added to the lit colour.
    pub emission: Vec3,
}

impl Pbr {
    /// Parameters that look like the Phong coefficients: the base colour k_d, not metallic,
    /// the roughness whose Blinn lobe has the shininess n (the inverse of
    /// [`gltf::metallic_roughness`]'s rule: roughness = (2 / (n + 2))^(1/4)), no emission.
    pub fn from_phong(diffuse: Vec3, shininess: f32) -> Pbr {
        Pbr {
            base_color: diffuse,
            metallic: 0.0,
            roughness: (2.0 / (shininess.max(0.0) + 2.0)).powf(0.25),
            emission: Vec3::ZERO,
        }
    }

    /// Checks the ranges; `Err` says what is wrong.
    fn check(&self) -> std::result::Result<(), String> {
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        if !(self.base_color.is_finite() && self.emission.is_finite()) {
            Err("has a non-finite base colour or emission".into())
        } else if !(unit(self.metallic) && unit(self.roughness)) {
            Err(format!(
                "has metallic {} and roughness {}; both must lie in [0, 1]",
                self.metallic, self.roughness
            ))
        } else {
            Ok(())
        }
    }
}

impl Shading {
    /// Every model, in the order of the lecture (toon with 4 bands), then pbr.
    pub const ALL: [Shading; 5] = [
        Shading::Flat,
        Shading::Gouraud,
        Shading::Phong,
        Shading::Toon { bands: 4 },
        Shading::Pbr,
    ];

    /// Whether the model is evaluated per pixel from interpolated normals (Phong, toon,
    /// pbr): the models that apply texture maps.
    pub fn per_pixel(self) -> bool {
        matches!(self, Shading::Phong | Shading::Toon { .. } | Shading::Pbr)
    }

    /// Lower-case name, as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Shading::Flat => "flat",
            Shading::Gouraud => "gouraud",
            Shading::Phong => "phong",
            Shading::Toon { .. } => "toon",
            Shading::Pbr => "pbr",
        }
    }
}

impl Material {
    /// A material with the given coefficients, one-sided.
    pub fn new(name: &str, ambient: Vec3, diffuse: Vec3, specular: Vec3, shininess: f32) -> Self {
        Material {
            name: name.to_string(),
            ambient,
            diffuse,
            specular,
            shininess,
            pbr: Pbr::from_phong(diffuse, shininess),
            two_sided: false,
            shading: Shading::Phong,
            blinn: false,
            maps: MaterialMaps::default(),
            cutout: None,
        }
    }

    /// Shiny plastic: coloured diffuse, white highlight.
    pub fn plastic(color: Vec3) -> Self {
        Self::new("plastic", color * 0.2, color * 0.8, Vec3::splat(0.5), 64.0)
    }

    /// Metal-like: dark diffuse, strong coloured highlight.
    pub fn metal(color: Vec3) -> Self {
        Self::new("metal", color * 0.15, color * 0.3, color * 0.9, 200.0)
    }

    /// Matte: diffuse only.
    pub fn matte(color: Vec3) -> Self {
        Self::new("matte", color * 0.25, color * 0.9, Vec3::ZERO, 1.0)
    }

    /// Checks the coefficients, as [`Light`]'s `check` does the lights'; `Err` says what is
    /// wrong.
    fn check(&self) -> std::result::Result<(), String> {
        let usable = self.ambient.is_finite()
            && self.diffuse.is_finite()
            && self.specular.is_finite()
            && self.shininess.is_finite()
            && self.shininess >= 0.0;
        if let Some(c) = self.cutout {
            if !(c.alpha.is_finite() && c.cutoff.is_finite()) {
                return Err("has a cut-out with a non-finite alpha or cutoff".into());
            }
        }
        if usable {
            self.pbr.check()?;
            self.maps.check()
        } else {
            Err("has a non-finite or negative coefficient".into())
        }
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::new(
            "default",
            Vec3::splat(0.2),
            Vec3::splat(0.8),
            Vec3::splat(0.3),
            32.0,
        )
    }
}

/// A light source.  Ambient light is [`Scene::ambient`].
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// A point light with attenuation f_att = 1 / (a + b d + c d^2).
    Point {
        /// World position.
        position: Vec3,
        /// RGB intensity I_p.
        intensity: Vec3,
        /// (a, b, c) of the attenuation.
        attenuation: Vec3,
        /// `Some(r)`: the light reaches only to distance r, f_att multiplied by the window
        /// clamp(1 - (d / r)^4, 0, 1)^2 (KHR_lights_punctual's recommendation), which falls
        /// smoothly to 0 at r.  `None`: no limit.
        range: Option<f32>,
    },
    /// A spot light: a point light restricted to the cone of half-angle `cutoff` around
    /// `direction`, with the soft falloff (s . v_s)^exponent inside it (s: from the light to
    /// the lit point), times the attenuation.
    Spot {
        /// World position.
        position: Vec3,
        /// Axis of the cone v_s (normalised when rendering).
        direction: Vec3,
        /// Cone half-angle theta in radians, in (0, pi/2].
        cutoff: f32,
        /// Falloff exponent e >= 0.
        exponent: f32,
        /// RGB intensity I_p.
        intensity: Vec3,
        /// (a, b, c) of the attenuation.
        attenuation: Vec3,
        /// The reach, as for [`Light::Point`].
        range: Option<f32>,
    },
    /// A parallel (directional) light: the same direction everywhere, no attenuation.
    Directional {
        /// Direction the light travels (normalised when rendering).
        direction: Vec3,
        /// RGB intensity I_p.
        intensity: Vec3,
    },
}

impl Light {
    /// A point light with attenuation 1 / (a + b d + c d^2).
    pub fn point(position: Vec3, intensity: Vec3, attenuation: Vec3) -> Self {
        Light::Point {
            position,
            intensity,
            attenuation,
            range: None,
        }
    }

    /// A directional light travelling along `direction`.
    pub fn directional(direction: Vec3, intensity: Vec3) -> Self {
        Light::Directional {
            direction,
            intensity,
        }
    }

    /// A spot light at `position` pointing along `direction`.
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        cutoff: f32,
        exponent: f32,
        intensity: Vec3,
        attenuation: Vec3,
    ) -> Self {
        Light::Spot {
            position,
            direction,
            cutoff,
            exponent,
            intensity,
            attenuation,
            range: None,
        }
    }

    /// The same light reaching only to distance `range` (see [`Light::Point`]'s `range`); a
    /// directional light is returned as it is.
    ///
    /// ```
    /// use fiatlux::scene::Light;
    /// use glam::Vec3;
    /// let lamp = Light::point(Vec3::Y, Vec3::ONE, Vec3::Z).with_range(4.0);
    /// assert!(matches!(lamp, Light::Point { range: Some(r), .. } if r == 4.0));
    /// ```
    pub fn with_range(mut self, reach: f32) -> Self {
        if let Light::Point { range, .. } | Light::Spot { range, .. } = &mut self {
            *range = Some(reach);
        }
        self
    }

    /// The reach of a point or spot light, if limited.
    pub fn range(&self) -> Option<f32> {
        match *self {
            Light::Point { range, .. } | Light::Spot { range, .. } => range,
            Light::Directional { .. } => None,
        }
    }

    /// Checks the parameters; `Err` says what is wrong.
    fn check(&self) -> std::result::Result<(), String> {
        // What point and spot lights share: a position, an intensity and an attenuation.
        let placed = |position: &Vec3, intensity: &Vec3, a: &Vec3| {
            if !(position.is_finite() && intensity.is_finite()) {
                Err("non-finite position or intensity".to_string())
            } else if !(a.is_finite() && a.min_element() >= 0.0 && a.max_element() > 0.0) {
                Err("attenuation (a, b, c) must be finite, >= 0 and not all zero".to_string())
            } else {
                Ok(())
            }
        };
        let direction_ok = |d: &Vec3| d.is_finite() && d.length() > 0.0;
        if let Some(r) = self.range() {
            if !(r.is_finite() && r > 0.0) {
                return Err(format!("range {r} must be finite and > 0"));
            }
        }
        match self {
            Light::Point {
                position,
                intensity,
                attenuation,
                ..
            } => placed(position, intensity, attenuation)?,
            Light::Spot {
                position,
                direction,
                cutoff,
                exponent,
                intensity,
                attenuation,
                ..
            } => {
                placed(position, intensity, attenuation)?;
                if !direction_ok(direction) {
                    return Err("spot direction must be finite and non-zero".into());
                }
                if !(*cutoff > 0.0 && *cutoff <= std::f32::consts::FRAC_PI_2) {
                    return Err(format!("spot cutoff {cutoff} must be in (0, pi/2] radians"));
                }
                if !(exponent.is_finite() && *exponent >= 0.0) {
                    return Err(format!("spot exponent {exponent} must be finite and >= 0"));
                }
            }
            Light::Directional {
                direction,
                intensity,
            } => {
                if !direction_ok(direction) || !intensity.is_finite() {
                    return Err("directional light needs a finite non-zero direction and a finite intensity".into());
                }
            }
        }
        Ok(())
    }
}

/// A mesh placed in the world with a material.
#[derive(Clone, Debug)]
pub struct Object {
    /// The geometry, in object space.  Objects that share one mesh (instances: clones of the
    /// same `Arc`) store it once on the device; see [`Scene::add_instance`].
    pub mesh: Arc<Mesh>,
    /// Object -> world transform.
    pub transform: Mat4,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

impl Object {
    /// The normal matrix: inverse transpose of the transform's upper 3x3.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.transform).inverse().transpose()
    }
}

/// Everything needed to render one image.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The objects.
    pub objects: Vec<Object>,
    /// The materials objects refer to.
    pub materials: Vec<Material>,
    /// Point (and later other) lights.
    pub lights: Vec<Light>,
    /// Ambient intensity I_a per RGB channel.
    pub ambient: Vec3,
    /// The camera.
    pub camera: Camera,
    /// Colour of pixels no triangle covers (RGBA, 0..1).
    pub background: Vec4,
    /// The polygon edges drawn as lines, over the shaded image or alone; `None`: no lines.
    pub wireframe: Option<Wireframe>,
    /// How texture maps are filtered.
    pub texture_filter: TextureFilter,
    /// Which lights cast shadows, and the shadow maps' size, filter and bias.
    pub shadows: ShadowSettings,
    /// Anti-aliasing: samples per pixel and where they are shaded.
    pub antialias: Antialias,
}

/// Multi-sample anti-aliasing: coverage and depth at `samples` positions per pixel (Vulkan's
/// standard positions, [`crate::raster::sample_positions`]), exact on both backends, and a box
/// filter over them.  Where a pixel's samples are shaded is contract step 8 of
/// [`crate::raster`].
///
/// ```
/// use fiatlux::scene::{Antialias, Scene};
/// let mut scene = Scene::default_scene();
/// scene.antialias = Antialias { samples: 4, ..Antialias::default() };
/// let frame = fiatlux::reference::render(&scene, 32, 24)?;
/// assert_eq!(frame.samples, 4);
/// assert_eq!(frame.triangle.len(), 32 * 24 * 4); // one id per sample
/// scene.antialias.samples = 3;
/// assert!(fiatlux::reference::render(&scene, 32, 24).is_err()); // not a count offered
/// # Ok::<(), fiatlux::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Antialias {
    /// Samples per pixel: one of [`crate::raster::SAMPLE_COUNTS`].
    pub samples: u32,
    /// Shade every sample at its own position (supersampling) instead of once per pixel and
    /// visible surface (multi-sampling).
    pub per_sample: bool,
    /// With multi-sampling, shade the triangles of one smooth surface that meet in a pixel
    /// once, not once each: samples whose triangles share a vertex (of one object, not
    /// flat-shaded) take the colour of the first one's triangle at their centroid.  Most pixels
    /// of a finely tessellated mesh lie on some triangle edge, so this is what keeps their
    /// cost near one shading per pixel; the colour changes by the variation of the shading
    /// across less than a pixel.  Off: every visible triangle is shaded.
    pub merge_surfaces: bool,
}

impl Default for Antialias {
    fn default() -> Self {
        Antialias {
            samples: 1,
            per_sample: false,
            merge_surfaces: true,
        }
    }
}

/// Largest wireframe line width accepted, in pixels.
pub const MAX_WIRE_WIDTH: f32 = 64.0;

/// A wireframe: the meshes' polygon edges ([`Mesh::polygon_edges`], the original n-gon
/// edges, not the diagonals added by triangulation) drawn as lines of a width in pixels.
///
/// Lines are drawn on the visible surfaces, so hidden lines are removed.  Each triangle draws
/// the part of a line on its own side of the edge: a pixel whose centre lies at screen
/// distance `d` (pixels) from the nearest polygon edge of the triangle visible there takes
/// the line colour with weight `clamp(width / 2 + 0.5 - d, 0, 1)`, a one-pixel ramp that
/// antialiases the line.  An edge between two visible triangles is thus `width` wide; a
/// silhouette edge, with nothing visible beyond it, half as wide.  The distance is to the
/// projected edge of the input triangle, before snapping, so clipping does not move it.
///
/// ```
/// use fiatlux::scene::{procedural, Material, Scene, Wireframe};
/// use glam::{Mat4, Vec3};
/// let mut scene = Scene::new(Default::default());
/// let m = scene.add_material(Material::matte(Vec3::ONE));
/// scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
/// let shaded = fiatlux::reference::render(&scene, 64, 48)?;
/// // Red 2 px lines over the shaded cube: its 12 edges, not the faces' diagonals.
/// scene.wireframe = Some(Wireframe { width: 2.0, color: Vec3::X, alone: false });
/// let lined = fiatlux::reference::render(&scene, 64, 48)?;
/// let redder = shaded.color.pixels().zip(lined.color.pixels()).filter(|(a, b)| b.0[0] > a.0[0]);
/// assert!(redder.count() > 20);
/// scene.wireframe = Some(Wireframe { width: 0.0, ..Wireframe::default() });
/// assert!(fiatlux::reference::render(&scene, 64, 48).is_err());
/// # Ok::<(), fiatlux::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wireframe {
    /// Line width in pixels, in (0, [`MAX_WIRE_WIDTH`]].
    pub width: f32,
    /// Line colour (RGB, 0..1).
    pub color: Vec3,
    /// Lines alone: visible surfaces take the background colour instead of being shaded.
    pub alone: bool,
}

impl Default for Wireframe {
    /// One-pixel lines, near white, alone.
    fn default() -> Self {
        Wireframe {
            width: 1.0,
            color: Vec3::splat(0.9),
            alone: true,
        }
    }
}

impl Scene {
    /// An empty scene with a default camera, no lights and a dark background.
    pub fn new(camera: Camera) -> Self {
        Scene {
            objects: Vec::new(),
            materials: Vec::new(),
            lights: Vec::new(),
            ambient: Vec3::splat(0.2),
            camera,
            background: Vec4::new(0.05, 0.05, 0.08, 1.0),
            wireframe: None,
            texture_filter: TextureFilter::default(),
            antialias: Antialias::default(),
            shadows: ShadowSettings::default(),
        }
    }

    /// World -> clip of the camera for an image of `width` x `height`.
    pub fn view_projection(&self, width: u32, height: u32) -> Mat4 {
        self.camera.projection(width as f32 / height as f32) * self.camera.view()
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, material: Material) -> usize {
        self.materials.push(material);
        self.materials.len() - 1
    }

    /// Adds an object and returns its mesh, for [`Scene::add_instance`].
    pub fn add_object(
        &mut self,
        mesh: impl Into<Arc<Mesh>>,
        transform: Mat4,
        material: usize,
    ) -> Arc<Mesh> {
        let mesh = mesh.into();
        self.objects.push(Object {
            mesh: mesh.clone(),
            transform,
            material,
        });
        mesh
    }

    /// Adds another instance of `mesh`: an object that shares the mesh (it is stored once on
    /// the device and set up per instance) with its own transform and material.
    ///
    /// ```
    /// use fiatlux::scene::{procedural, Camera, Material, Scene};
    /// use glam::{Mat4, Vec3};
    ///
    /// let mut scene = Scene::new(Camera::default());
    /// let m = scene.add_material(Material::default());
    /// let sphere = scene.add_object(procedural::uv_sphere(0.5, 16, 8), Mat4::IDENTITY, m);
    /// for k in 1..10 {
    ///     scene.add_instance(&sphere, Mat4::from_translation(Vec3::X * k as f32), m);
    /// }
    /// assert_eq!(scene.triangle_count(), 10 * sphere.triangles.len());
    /// ```
    pub fn add_instance(&mut self, mesh: &Arc<Mesh>, transform: Mat4, material: usize) {
        self.objects.push(Object {
            mesh: mesh.clone(),
            transform,
            material,
        });
    }

    /// Total number of triangles.  Triangle ids number them object by object, in order.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangles.len()).sum()
    }

    /// Total number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.positions.len()).sum()
    }

    /// Each distinct mesh of the scene once (instances share theirs), in order of first use:
    /// the order in which renderers store them.
    pub fn distinct_meshes(&self) -> impl Iterator<Item = &Arc<Mesh>> {
        let mut seen = std::collections::HashSet::new();
        self.objects
            .iter()
            .map(|o| &o.mesh)
            .filter(move |m| seen.insert(Arc::as_ptr(m)))
    }

    /// World-space bounding box (min, max) of every object's vertices; `None` without any.
    /// The one definition of the scene's bounds (shadow views are fitted to it, the camera of
    /// a loaded mesh frames it).
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for o in &self.objects {
            for p in &o.mesh.positions {
                let w = o.transform.transform_point3(*p);
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// World-space bounding sphere (centre, radius) of all objects, around [`Scene::bounds`].
    pub fn bounding_sphere(&self) -> Option<(Vec3, f32)> {
        let (lo, hi) = self.bounds()?;
        let c = (lo + hi) * 0.5;
        Some((c, ((hi - lo) * 0.5).length().max(1e-6)))
    }

    /// Checks that the scene is valid and within the renderers' limits: the same as
    /// [`crate::limits::check_scene`].  The model's own validity (indices in range, finite
    /// values, materials, lights and camera that make sense) is this type's; the limits are
    /// [`crate::limits`]'s, which the renderers check with the resolution.
    pub fn validate(&self) -> Result<()> {
        // A scene that validates renders: the loader and callers that check a scene before
        // rendering it get the renderers' verdict on everything but the resolution.
        crate::limits::check_scene(self)
    }

    /// The model's own validity, without the renderers' limits: materials in range, finite
    /// and invertible transforms, valid meshes, materials, lights, wireframe and shadow
    /// settings, and camera.
    pub(crate) fn check_model(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidScene(m));
        for (i, o) in self.objects.iter().enumerate() {
            if o.material >= self.materials.len() {
                return bad(format!(
                    "object {i} uses material {} but the scene has {}",
                    o.material,
                    self.materials.len()
                ));
            }
            if !o.transform.is_finite() {
                return bad(format!("object {i} has a non-finite transform"));
            }
            if !o.normal_matrix().is_finite() {
                return bad(format!("object {i} has a singular transform"));
            }
            o.mesh
                .validate()
                .or_else(|e| bad(format!("object {i}: {e}")))?;
        }
        for (i, m) in self.materials.iter().enumerate() {
            m.check()
                .or_else(|e| bad(format!("material {i} ({}) {e}", m.name)))?;
        }
        for (i, l) in self.lights.iter().enumerate() {
            l.check().or_else(|e| bad(format!("light {i}: {e}")))?;
        }
        if !self.ambient.is_finite() || !self.background.is_finite() {
            return bad("ambient or background is not finite".into());
        }
        if let Some(w) = &self.wireframe {
            if !(w.width > 0.0 && w.width <= MAX_WIRE_WIDTH) {
                return bad(format!(
                    "wireframe width {} px is outside (0, {MAX_WIRE_WIDTH}]",
                    w.width
                ));
            }
            if !w.color.is_finite() {
                return bad("wireframe colour is not finite".into());
            }
        }
        self.shadows
            .check()
            .or_else(|e| bad(format!("shadows: {e}")))?;
        self.camera.validate()
    }
}
