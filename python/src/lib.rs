//! `fiatlux._fiatlux`, the extension module behind the `fiatlux` Python package: scenes, cameras,
//! materials and lights as Python objects over the library's own, and renderers whose frames
//! come out as numpy arrays that take over the frame's buffers (no copy after the device's
//! read-back).  The friendlier surface (result objects, lights by class, `_repr_png_`) is the
//! package's Python half, `fiatlux/__init__.py`.

use fiatlux::glam::{Mat4, Vec2, Vec3};
use fiatlux::gpu::GpuRenderer;
use fiatlux::scene::views;
use fiatlux::scene::{
    Camera as LibCamera, Light, Material as LibMaterial, Mesh, Scene as LibScene, Shading,
};
use fiatlux::{Frame, Outputs};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

create_exception!(
    _fiatlux,
    Error,
    PyValueError,
    "A scene, mesh, camera or size that fiatlux refuses, with the library's one-line message."
);

/// The library's error as `fiatlux.Error`.
fn err(e: impl std::fmt::Display) -> PyErr {
    Error::new_err(e.to_string())
}

/// A camera (`fiatlux::scene::Camera`): eye, target, up, vertical field of view in degrees,
/// near and far planes; `ortho_half_height` makes it orthographic.
#[pyclass(module = "fiatlux._fiatlux", from_py_object)]
#[derive(Clone)]
struct Camera {
    inner: LibCamera,
}

fn vec3(v: [f32; 3]) -> Vec3 {
    Vec3::from_array(v)
}

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (eye=[0.0, 0.0, 3.0], target=[0.0, 0.0, 0.0], up=[0.0, 1.0, 0.0], fov_y_degrees=45.0, near=0.1, far=100.0, ortho_half_height=None))]
    fn new(
        eye: [f32; 3],
        target: [f32; 3],
        up: [f32; 3],
        fov_y_degrees: f32,
        near: f32,
        far: f32,
        ortho_half_height: Option<f32>,
    ) -> Self {
        Camera {
            inner: LibCamera {
                eye: vec3(eye),
                target: vec3(target),
                up: vec3(up),
                fov_y: fov_y_degrees.to_radians(),
                near,
                far,
                ortho_half_height,
            },
        }
    }
    #[getter]
    fn eye(&self) -> [f32; 3] {
        self.inner.eye.to_array()
    }
    #[getter]
    fn target(&self) -> [f32; 3] {
        self.inner.target.to_array()
    }
    #[getter]
    fn up(&self) -> [f32; 3] {
        self.inner.up.to_array()
    }
    #[getter]
    fn fov_y_degrees(&self) -> f32 {
        self.inner.fov_y.to_degrees()
    }
    #[getter]
    fn near(&self) -> f32 {
        self.inner.near
    }
    #[getter]
    fn far(&self) -> f32 {
        self.inner.far
    }
    #[getter]
    fn ortho_half_height(&self) -> Option<f32> {
        self.inner.ortho_half_height
    }
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Camera(eye={:?}, target={:?}, up={:?}, fov_y_degrees={}, near={}, far={}, ortho_half_height={:?})",
            c.eye.to_array(),
            c.target.to_array(),
            c.up.to_array(),
            c.fov_y.to_degrees(),
            c.near,
            c.far,
            c.ortho_half_height
        )
    }
}

/// A material (`fiatlux::scene::Material`): the lecture's Phong coefficients, the shading
/// model ("flat", "gouraud", "phong", "toon", "pbr") and two-sidedness.
#[pyclass(module = "fiatlux._fiatlux", from_py_object)]
#[derive(Clone)]
struct Material {
    inner: LibMaterial,
}

#[pymethods]
impl Material {
    #[new]
    #[pyo3(signature = (diffuse=[0.8, 0.8, 0.8], ambient=None, specular=[0.3, 0.3, 0.3], shininess=32.0, shading="phong", two_sided=false))]
    fn new(
        diffuse: [f32; 3],
        ambient: Option<[f32; 3]>,
        specular: [f32; 3],
        shininess: f32,
        shading: &str,
        two_sided: bool,
    ) -> PyResult<Self> {
        let d = vec3(diffuse);
        let mut m = LibMaterial::new(
            "python",
            ambient.map_or(d * 0.25, vec3),
            d,
            vec3(specular),
            shininess,
        );
        m.shading = match shading {
            "flat" => Shading::Flat,
            "gouraud" => Shading::Gouraud,
            "phong" => Shading::Phong,
            "toon" => Shading::Toon { bands: 4 },
            "pbr" => Shading::Pbr,
            other => {
                return Err(err(format!(
                    "shading \"{other}\" is none of flat, gouraud, phong, toon, pbr"
                )))
            }
        };
        m.two_sided = two_sided;
        Ok(Material { inner: m })
    }
}

/// A scene (`fiatlux::scene::Scene`): loaded from an OBJ, glTF or scene file, or built from
/// arrays.
#[pyclass(module = "fiatlux._fiatlux")]
struct Scene {
    inner: LibScene,
    /// Whether an orbit turns the lights with the camera (the light rig of a framed mesh).
    lights_follow: bool,
    warnings: Vec<String>,
}

/// (N, 3) rows of a float32 array as vectors, with a message naming `what` for other shapes.
fn rows3(a: &PyReadonlyArray2<'_, f32>, what: &str) -> PyResult<Vec<Vec3>> {
    let view = a.as_array();
    if view.ncols() != 3 {
        return Err(err(format!(
            "{what} must have shape (N, 3), not {:?}",
            view.shape()
        )));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| Vec3::new(r[0], r[1], r[2]))
        .collect())
}

#[pymethods]
impl Scene {
    /// An empty scene seen by the default camera, with no lights and an ambient term of 0.2.
    #[new]
    fn new() -> Self {
        Scene {
            inner: LibScene::new(LibCamera::default()),
            lights_follow: false,
            warnings: Vec::new(),
        }
    }

    /// Loads an OBJ or glTF file (framed for the aspect ratio `aspect` and lit by the light
    /// rig, as `fiatlux render FILE` does) or a scene file (`.json`, with its own camera).
    #[staticmethod]
    #[pyo3(signature = (path, aspect=4.0 / 3.0))]
    fn load(path: PathBuf, aspect: f32) -> PyResult<Self> {
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if is_json {
            let loaded = fiatlux::scene::file::load_scene_views(&path).map_err(err)?;
            return Ok(Scene {
                inner: loaded.scene,
                lights_follow: false,
                warnings: loaded.warnings,
            });
        }
        if !(aspect.is_finite() && aspect > 0.0) {
            return Err(err(format!("aspect {aspect} is not a positive number")));
        }
        let (inner, warnings, rig) = if fiatlux::scene::gltf::is_gltf(&path) {
            let options = fiatlux::scene::gltf::GltfOptions::default();
            LibScene::from_gltf(&path, aspect, &options, None).map_err(err)?
        } else {
            let (s, w) = LibScene::from_obj(&path, aspect).map_err(err)?;
            (s, w, true)
        };
        Ok(Scene {
            inner,
            lights_follow: rig,
            warnings,
        })
    }

    /// What loading reported (missing textures, unsupported statements, ...), one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    #[getter]
    fn camera(&self) -> Camera {
        Camera {
            inner: self.inner.camera.clone(),
        }
    }

    #[setter]
    fn set_camera(&mut self, camera: Camera) {
        self.inner.camera = camera.inner;
    }

    /// The ambient intensity I_a (rgb).
    #[getter]
    fn ambient(&self) -> [f32; 3] {
        self.inner.ambient.to_array()
    }

    #[setter]
    fn set_ambient(&mut self, rgb: [f32; 3]) {
        self.inner.ambient = vec3(rgb);
    }

    /// Number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.triangle_count()
    }

    /// Number of objects.
    #[getter]
    fn object_count(&self) -> usize {
        self.inner.objects.len()
    }

    /// Adds a mesh: `vertices` (N, 3) float32, `faces` (M, 3) uint32 (counter-clockwise seen
    /// from the front), optional `normals` (N, 3) (else computed from the faces as for an OBJ
    /// file) and `uvs` (N, 2), made of `material`, placed by the 4x4 row-major `transform`.
    /// Returns the object's index.
    #[pyo3(signature = (vertices, faces, normals=None, uvs=None, material=None, transform=None))]
    fn _add_mesh(
        &mut self,
        vertices: PyReadonlyArray2<'_, f32>,
        faces: PyReadonlyArray2<'_, u32>,
        normals: Option<PyReadonlyArray2<'_, f32>>,
        uvs: Option<PyReadonlyArray2<'_, f32>>,
        material: Option<Material>,
        transform: Option<PyReadonlyArray2<'_, f32>>,
    ) -> PyResult<usize> {
        let positions = rows3(&vertices, "vertices")?;
        let f = faces.as_array();
        if f.ncols() != 3 {
            return Err(err(format!(
                "faces must have shape (M, 3), not {:?}",
                f.shape()
            )));
        }
        let triangles: Vec<[u32; 3]> = f.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
        let mut mesh = Mesh::from_triangles(positions, triangles).map_err(err)?;
        if let Some(n) = normals {
            let n = rows3(&n, "normals")?;
            if n.len() != mesh.positions.len() {
                return Err(err(format!(
                    "{} normals for {} vertices",
                    n.len(),
                    mesh.positions.len()
                )));
            }
            mesh.normals = n.iter().map(|v| v.normalize_or_zero()).collect();
        }
        if let Some(t) = uvs {
            let t = t.as_array();
            if t.ncols() != 2 || t.nrows() != mesh.positions.len() {
                return Err(err(format!(
                    "uvs must have shape ({}, 2), not {:?}",
                    mesh.positions.len(),
                    t.shape()
                )));
            }
            mesh.uvs = t
                .rows()
                .into_iter()
                .map(|r| Vec2::new(r[0], r[1]))
                .collect();
        }
        mesh.validate().map_err(err)?;
        let m = match transform {
            None => Mat4::IDENTITY,
            Some(t) => {
                let t = t.as_array();
                if t.shape() != [4, 4] {
                    return Err(err(format!(
                        "transform must have shape (4, 4), not {:?}",
                        t.shape()
                    )));
                }
                // Row-major rows in; glam is column-major.
                Mat4::from_cols_array_2d(&std::array::from_fn(|c| {
                    std::array::from_fn(|r| t[[r, c]])
                }))
            }
        };
        if !m.is_finite() {
            return Err(err("transform has a non-finite entry"));
        }
        let material = self
            .inner
            .add_material(material.map_or_else(LibMaterial::default, |m| m.inner));
        self.inner.add_object(mesh, m, material);
        Ok(self.inner.objects.len() - 1)
    }

    /// Adds a light: kind "point", "spot" or "directional" (see the package's light classes).
    #[pyo3(signature = (kind, intensity, position=None, direction=None, attenuation=[1.0, 0.0, 0.0], cutoff_degrees=30.0, exponent=1.0))]
    #[allow(clippy::too_many_arguments)]
    fn _add_light(
        &mut self,
        kind: &str,
        intensity: [f32; 3],
        position: Option<[f32; 3]>,
        direction: Option<[f32; 3]>,
        attenuation: [f32; 3],
        cutoff_degrees: f32,
        exponent: f32,
    ) -> PyResult<()> {
        let need = |v: Option<[f32; 3]>, what: &str| {
            v.map(vec3)
                .ok_or_else(|| err(format!("a {kind} light needs a {what}")))
        };
        let light = match kind {
            "point" => Light::point(
                need(position, "position")?,
                vec3(intensity),
                vec3(attenuation),
            ),
            "directional" => Light::directional(need(direction, "direction")?, vec3(intensity)),
            "spot" => Light::spot(
                need(position, "position")?,
                need(direction, "direction")?,
                cutoff_degrees.to_radians(),
                exponent,
                vec3(intensity),
                vec3(attenuation),
            ),
            other => {
                return Err(err(format!(
                    "light kind \"{other}\" is none of point, spot, directional"
                )))
            }
        };
        self.inner.lights.push(light);
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({} objects, {} triangles, {} lights)",
            self.inner.objects.len(),
            self.inner.triangle_count(),
            self.inner.lights.len()
        )
    }
}

/// The cameras of `fiatlux render --orbit n`: `n` views around the vertical axis through the
/// scene camera's target, view 0 the scene's own camera.
#[pyfunction]
fn orbit(scene: &Scene, n: u32) -> Vec<Camera> {
    views::orbit(&scene.inner, n, scene.lights_follow)
        .into_iter()
        .map(|v| Camera { inner: v.camera })
        .collect()
}

/// What a render returns, by name.
const OUTPUTS: [&str; 6] = [
    "color",
    "depth",
    "normals",
    "ids",
    "object_ids",
    "material_ids",
];

/// Renders frames on the compute path ("gpu") or the CPU reference ("cpu").  Usable from any
/// Python thread (Ray Data calls its actors from a thread pool); frames of one renderer are
/// rendered one at a time.
#[pyclass(module = "fiatlux._fiatlux")]
struct Renderer {
    width: u32,
    height: u32,
    samples: u32,
    /// `None`: the CPU reference.
    gpu: Mutex<Option<GpuRenderer>>,
    /// The device, in words.
    device: String,
}

/// The frame's buffers as numpy arrays, taken over without a copy (colour keeps its alpha
/// channel: the package slices it away as a view).
fn arrays<'py>(
    py: Python<'py>,
    scene: &LibScene,
    frame: Frame,
    want: &[String],
) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = frame.color.dimensions();
    let (w, h) = (w as usize, h as usize);
    let n = frame.samples.max(1) as usize;
    let out = PyDict::new(py);
    let has = |name: &str| want.iter().any(|s| s == name);
    if has("normals") {
        let normals = fiatlux::aov::normals(scene, &frame).map_err(err)?;
        let flat: Vec<f32> = normals.into_iter().flatten().collect();
        out.set_item("normals", flat.into_pyarray(py).reshape([h, w, 3])?)?;
    }
    if has("object_ids") {
        let ids = fiatlux::aov::object_ids(scene, &frame);
        out.set_item("object_ids", ids.into_pyarray(py).reshape([h, w])?)?;
    }
    if has("material_ids") {
        let ids = fiatlux::aov::material_ids(scene, &frame);
        out.set_item("material_ids", ids.into_pyarray(py).reshape([h, w])?)?;
    }
    let Frame {
        color,
        depth,
        triangle,
        ..
    } = frame;
    if has("depth") {
        // With several samples the buffer holds every sample: keep the first of each pixel.
        let d: Vec<f32> = if n > 1 {
            depth.iter().step_by(n).copied().collect()
        } else {
            depth
        };
        out.set_item("depth", d.into_pyarray(py).reshape([h, w])?)?;
    }
    if has("ids") {
        let t: Vec<u32> = if n > 1 {
            triangle.iter().step_by(n).copied().collect()
        } else {
            triangle
        };
        out.set_item("ids", t.into_pyarray(py).reshape([h, w])?)?;
    }
    if has("color") {
        out.set_item(
            "rgba",
            color.into_raw().into_pyarray(py).reshape([h, w, 4])?,
        )?;
    }
    Ok(out)
}

impl Renderer {
    /// Renders `scene` through `camera` (the scene's own when `None`) with the GIL released.
    fn frame(
        &self,
        py: Python<'_>,
        scene: &LibScene,
        camera: Option<&LibCamera>,
        want: &[String],
    ) -> PyResult<Frame> {
        for name in want {
            if !OUTPUTS.contains(&name.as_str()) {
                return Err(err(format!(
                    "output \"{name}\" is none of {}",
                    OUTPUTS.join(", ")
                )));
            }
        }
        let mut s = scene.clone();
        if let Some(c) = camera {
            s.camera = c.clone();
        }
        s.antialias.samples = self.samples;
        // Triangle ids feed ids, normals and the object and material ids.
        let outputs = Outputs {
            depth: want.iter().any(|o| o == "depth"),
            triangle: want.iter().any(|o| o != "color" && o != "depth"),
        };
        let (w, h) = (self.width, self.height);
        let gpu = &self.gpu;
        let result = py.detach(move || {
            // A panic while rendering poisons the lock; the renderer is still whole (a frame
            // leaves no state behind that the next one depends on).
            let mut guard = gpu.lock().unwrap_or_else(|p| p.into_inner());
            match guard.as_mut() {
                Some(g) => g.render_with(&s, w, h, outputs),
                None => fiatlux::reference::render(&s, w, h),
            }
        });
        result.map_err(err)
    }
}

#[pymethods]
impl Renderer {
    #[new]
    #[pyo3(signature = (width, height, backend="gpu", samples=1))]
    fn new(width: u32, height: u32, backend: &str, samples: u32) -> PyResult<Self> {
        fiatlux::raster::check_resolution(width, height, fiatlux::MAX_VIEWPORT).map_err(err)?;
        fiatlux::raster::check_samples(samples).map_err(err)?;
        let gpu = match backend {
            "gpu" => Some(GpuRenderer::new().map_err(err)?),
            "cpu" => None,
            other => return Err(err(format!("backend \"{other}\" is neither gpu nor cpu"))),
        };
        let device = match &gpu {
            Some(g) => format!("{} ({})", g.device().name, g.device().device_type),
            None => "cpu reference".into(),
        };
        Ok(Renderer {
            width,
            height,
            samples,
            gpu: Mutex::new(gpu),
            device,
        })
    }

    #[getter]
    fn width(&self) -> u32 {
        self.width
    }
    #[getter]
    fn height(&self) -> u32 {
        self.height
    }
    #[getter]
    fn backend(&self) -> &'static str {
        if self.gpu.lock().unwrap_or_else(|p| p.into_inner()).is_some() {
            "gpu"
        } else {
            "cpu"
        }
    }
    /// The device the compute path runs on ("cpu reference" for the CPU backend).
    #[getter]
    fn device(&self) -> String {
        self.device.clone()
    }

    /// One frame of `scene` through `camera`: a dict of numpy arrays, by output name.
    #[pyo3(signature = (scene, camera=None, outputs=vec!["color".to_string()]))]
    fn _render<'py>(
        &self,
        py: Python<'py>,
        scene: &Scene,
        camera: Option<Camera>,
        outputs: Vec<String>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let frame = self.frame(
            py,
            &scene.inner,
            camera.as_ref().map(|c| &c.inner),
            &outputs,
        )?;
        arrays(py, &scene.inner, frame, &outputs)
    }
}

/// The extension module.
#[pymodule]
fn _fiatlux(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<Camera>()?;
    m.add_class::<Material>()?;
    m.add_class::<Scene>()?;
    m.add_class::<Renderer>()?;
    m.add_function(wrap_pyfunction!(orbit, m)?)?;
    Ok(())
}
