//! Outputs beside colour (AOVs): depth, world-space normals and triangle, object and material
//! ids per pixel, and their writers (PNG or NumPy `.npy`).
//!
//! A [`Frame`] already carries the depth z/w and the id of the visible triangle of every pixel.
//! Everything else is derived from those ids and the scene, by the same code for both
//! backends, so it costs nothing unless asked for:
//!
//! * **triangle ids** number the input triangles object by object, in the order of
//!   [`Scene::objects`] (the first object's triangles are `0..n0`, the second's `n0..n0+n1`, and
//!   so on); [`TriangleMap`] maps an id back to its object and the triangle within it.
//! * **object ids** ([`object_ids`]) are indices into [`Scene::objects`], **material ids**
//!   ([`material_ids`]) indices into [`Scene::materials`].
//! * **normals** ([`normals`]) are the unit world-space normals the CPU reference lights the
//!   visible surface with ([`crate::reference::Reference::normal_at`]): for flat shading the
//!   triangle's face normal, for the other models the vertex normals interpolated
//!   perspective-correctly at the hit of the camera ray through the pixel centre (f64 ray
//!   casting), negated where a pixel shows the back of a two-sided material.  The GPU's shade
//!   stage interpolates the same normal in f32 from its b_i/w planes, so for a GPU frame this
//!   is the normal it lit with up to f32 rounding.
//!
//! Pixels no triangle covers hold [`NO_TRIANGLE`] in every id buffer, `f32::INFINITY` depth
//! and a zero normal.
//!
//! # File formats
//!
//! The format follows the extension ([`Format::from_path`]):
//!
//! | output | `.png` | `.npy` |
//! |---|---|---|
//! | depth | 16-bit grey: 0 at the nearest visible depth, 65534 at the farthest (linear in z/w), 65535 background | `<f4`, shape (H, W): z/w exactly, `inf` background |
//! | normals | RGB8: `round(255 (0.5 + 0.5 n))` per axis x, y, z; background (0, 0, 0) | `<f4`, shape (H, W, 3): exactly, background 0 |
//! | ids | RGBA8: the four little-endian bytes of the u32 (R the lowest); background 0xFFFFFFFF | `<u4`, shape (H, W) |
//!
//! `.npy` files are NumPy format version 1.0, C order (rows top to bottom).
//!
//! ```no_run
//! use fiatlux::{aov, scene::Scene, Backend};
//! let scene = Scene::default_scene();
//! let frame = fiatlux::render(&scene, 320, 180, Backend::Cpu)?;
//! let objects = aov::object_ids(&scene, &frame);
//! let normals = aov::normals(&scene, &frame)?;
//! assert_eq!(objects.len(), normals.len());
//! aov::write(aov::Aov::Depth, &scene, &frame, "depth.npy".as_ref())?;
//! aov::write(aov::Aov::Normals, &scene, &frame, "normals.png".as_ref())?;
//! # Ok::<(), fiatlux::Error>(())
//! ```

use crate::abi::NO_TRIANGLE;
use crate::reference::Reference;
use crate::scene::Scene;
use crate::{Error, Frame, Result};
use std::path::Path;

/// Maps global triangle ids (as in [`Frame::triangle`]) to the object and the triangle within
/// its mesh.
///
/// ```
/// use fiatlux::aov::TriangleMap;
/// use fiatlux::scene::{procedural, Material, Scene};
/// use glam::Mat4;
/// let mut scene = Scene::new(Default::default());
/// let m = scene.add_material(Material::default());
/// scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m); // 12 triangles
/// scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
/// let map = TriangleMap::new(&scene);
/// assert_eq!(map.locate(11), Some((0, 11)));
/// assert_eq!(map.locate(12), Some((1, 0)));
/// assert_eq!(map.locate(24), None);
/// ```
#[derive(Clone, Debug)]
pub struct TriangleMap {
    /// The first id of each object, then the total: `starts[o]..starts[o + 1]` are object o's.
    starts: Vec<u64>,
}

impl TriangleMap {
    /// The id ranges of `scene`'s objects.
    pub fn new(scene: &Scene) -> Self {
        let mut starts = Vec::with_capacity(scene.objects.len() + 1);
        let mut next = 0u64;
        starts.push(0);
        for o in &scene.objects {
            next += o.mesh.triangles.len() as u64;
            starts.push(next);
        }
        TriangleMap { starts }
    }

    /// The object of triangle `id` and the index of the triangle in that object's mesh;
    /// `None` for [`NO_TRIANGLE`] or an id beyond the scene's triangles.
    pub fn locate(&self, id: u32) -> Option<(usize, usize)> {
        let id = id as u64;
        if id >= *self.starts.last().unwrap_or(&0) {
            return None;
        }
        // The last object whose first id is <= id (objects without triangles are skipped).
        let object = self.starts.partition_point(|&s| s <= id) - 1;
        Some((object, (id - self.starts[object]) as usize))
    }
}

/// The object id (index into [`Scene::objects`]) of each pixel's visible triangle, row-major;
/// [`NO_TRIANGLE`] where none.  `scene` must be the scene `frame` was rendered from.
pub fn object_ids(scene: &Scene, frame: &Frame) -> Vec<u32> {
    let map = TriangleMap::new(scene);
    frame
        .triangle
        .iter()
        .map(|&t| map.locate(t).map_or(NO_TRIANGLE, |(o, _)| o as u32))
        .collect()
}

/// The material id (index into [`Scene::materials`]) of each pixel's visible triangle,
/// row-major; [`NO_TRIANGLE`] where none.
pub fn material_ids(scene: &Scene, frame: &Frame) -> Vec<u32> {
    let map = TriangleMap::new(scene);
    frame
        .triangle
        .iter()
        .map(|&t| {
            map.locate(t)
                .map_or(NO_TRIANGLE, |(o, _)| scene.objects[o].material as u32)
        })
        .collect()
}

/// The unit world-space normal of each pixel's visible surface, row-major (see the module
/// docs: the normal the reference lights with); zero where no triangle is visible.  Runs the
/// reference's vertex and setup stages for the frame's resolution, so it fails where
/// rendering `scene` would.
pub fn normals(scene: &Scene, frame: &Frame) -> Result<Vec<[f32; 3]>> {
    let (w, h) = frame.color.dimensions();
    check_size(frame, w, h)?;
    let reference = Reference::new(scene, w, h)?;
    let mut out = vec![[0.0f32; 3]; frame.triangle.len()];
    if out.is_empty() {
        return Ok(out);
    }
    // Independent per pixel: bands of rows on the available cores.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rows = (h as usize).div_ceil(threads).max(1);
    let reference = &reference;
    std::thread::scope(|scope| {
        for (band, (normals, ids)) in out
            .chunks_mut(rows * w as usize)
            .zip(frame.triangle.chunks(rows * w as usize))
            .enumerate()
        {
            scope.spawn(move || {
                for (j, (n, &t)) in normals.iter_mut().zip(ids).enumerate() {
                    if t == NO_TRIANGLE {
                        continue;
                    }
                    let i = band * rows * w as usize + j;
                    let (x, y) = ((i % w as usize) as u32, (i / w as usize) as u32);
                    if let Some(v) = reference.normal_at(t, x, y) {
                        *n = v.as_vec3().to_array();
                    }
                }
            });
        }
    });
    Ok(out)
}

fn check_size(frame: &Frame, w: u32, h: u32) -> Result<()> {
    let pixels = w as usize * h as usize;
    if frame.triangle.len() != pixels || frame.depth.len() != pixels {
        return Err(Error::InvalidScene(format!(
            "frame buffers of {} ids and {} depths do not match its {w}x{h} image",
            frame.triangle.len(),
            frame.depth.len()
        )));
    }
    Ok(())
}

/// One output beside colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// Depth z/w ([`Frame::depth`]).
    Depth,
    /// World-space normals ([`normals`]).
    Normals,
    /// Triangle ids ([`Frame::triangle`]).
    Triangles,
    /// Object ids ([`object_ids`]).
    Objects,
    /// Material ids ([`material_ids`]).
    Materials,
}

impl Aov {
    /// Every output, in this order.
    pub const ALL: [Aov; 5] = [
        Aov::Depth,
        Aov::Normals,
        Aov::Triangles,
        Aov::Objects,
        Aov::Materials,
    ];

    /// What the output holds, in words.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Depth => "depth",
            Aov::Normals => "normals",
            Aov::Triangles => "triangle ids",
            Aov::Objects => "object ids",
            Aov::Materials => "material ids",
        }
    }
}

/// The file format of an output, chosen by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PNG: depth as 16-bit grey, normals as RGB8, ids as RGBA8 (see the module docs).
    Png,
    /// NumPy `.npy` version 1.0: exact `<f4` or `<u4` arrays.
    Npy,
}

impl Format {
    /// The extensions accepted, for messages.
    pub const SUPPORTED: &'static str = ".png, .npy";

    /// The format for `path`'s extension (case-insensitive); an error naming the supported
    /// extensions otherwise.
    ///
    /// ```
    /// use fiatlux::aov::Format;
    /// assert_eq!(Format::from_path("a/depth.NPY".as_ref()).unwrap(), Format::Npy);
    /// assert!(Format::from_path("depth.exr".as_ref()).unwrap_err().to_string().contains(".npy"));
    /// ```
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("npy") => Ok(Format::Npy),
            _ => Err(Error::io(
                path,
                format!(
                    "unsupported output format (supported extensions: {})",
                    Format::SUPPORTED
                ),
            )),
        }
    }
}

/// Computes `aov` for `frame` (rendered from `scene`) and writes it to `path` in the format of
/// its extension.
pub fn write(aov: Aov, scene: &Scene, frame: &Frame, path: &Path) -> Result<()> {
    let format = Format::from_path(path)?;
    let (w, h) = frame.color.dimensions();
    check_size(frame, w, h)?;
    match aov {
        Aov::Depth => write_depth(path, format, w, h, &frame.depth),
        Aov::Normals => write_normals(path, format, w, h, &normals(scene, frame)?),
        Aov::Triangles => write_ids(path, format, w, h, &frame.triangle),
        Aov::Objects => write_ids(path, format, w, h, &object_ids(scene, frame)),
        Aov::Materials => write_ids(path, format, w, h, &material_ids(scene, frame)),
    }
}

fn io_error(path: &Path, cause: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Error {
    Error::io(path, cause)
}

fn check_len(path: &Path, len: usize, w: u32, h: u32, per_pixel: usize) -> Result<()> {
    if len != w as usize * h as usize * per_pixel {
        return Err(io_error(
            path,
            format!("{len} values do not make a {w}x{h} image"),
        ));
    }
    Ok(())
}

/// The 16-bit grey levels of a depth buffer in a depth PNG: finite depths mapped linearly
/// from the nearest (0) to the farthest (65534), 65535 for non-finite ones (background).
/// With a single visible depth every visible pixel is 0.
///
/// ```
/// let levels = fiatlux::aov::depth_levels(&[0.5, 0.25, f32::INFINITY, 0.75]);
/// assert_eq!(levels, [32767, 0, 65535, 65534]);
/// ```
pub fn depth_levels(depth: &[f32]) -> Vec<u16> {
    let visible = depth.iter().filter(|d| d.is_finite());
    let lo = visible.clone().fold(f64::INFINITY, |a, &d| a.min(d as f64));
    let hi = visible.fold(f64::NEG_INFINITY, |a, &d| a.max(d as f64));
    let range = hi - lo;
    depth
        .iter()
        .map(|&d| {
            if !d.is_finite() {
                u16::MAX
            } else if range > 0.0 {
                ((d as f64 - lo) / range * 65534.0).round() as u16
            } else {
                0
            }
        })
        .collect()
}

/// The RGB8 encoding of a unit normal in a normals PNG: `round(255 (0.5 + 0.5 n))` per axis
/// (clamped); the zero normal of the background is (0, 0, 0).
///
/// ```
/// assert_eq!(fiatlux::aov::normal_rgb([0.0, 1.0, -1.0]), [128, 255, 0]);
/// assert_eq!(fiatlux::aov::normal_rgb([0.0; 3]), [0, 0, 0]);
/// ```
pub fn normal_rgb(n: [f32; 3]) -> [u8; 3] {
    if n == [0.0; 3] {
        return [0; 3];
    }
    n.map(|c| crate::raster::to_unorm8(0.5 + 0.5 * c as f64))
}

/// Writes a depth buffer (row-major, `w` x `h`).
pub fn write_depth(path: &Path, format: Format, w: u32, h: u32, depth: &[f32]) -> Result<()> {
    check_len(path, depth.len(), w, h, 1)?;
    match format {
        Format::Png => {
            let img =
                image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, depth_levels(depth))
                    .ok_or_else(|| io_error(path, "image of the wrong size"))?;
            save_png(path, &img)
        }
        Format::Npy => {
            let data: Vec<u8> = depth.iter().flat_map(|d| d.to_le_bytes()).collect();
            write_npy(path, "<f4", &[h as usize, w as usize], &data)
        }
    }
}

/// Writes world-space normals (row-major, `w` x `h`).
pub fn write_normals(
    path: &Path,
    format: Format,
    w: u32,
    h: u32,
    normals: &[[f32; 3]],
) -> Result<()> {
    check_len(path, normals.len(), w, h, 1)?;
    match format {
        Format::Png => {
            let rgb: Vec<u8> = normals.iter().flat_map(|&n| normal_rgb(n)).collect();
            let img = image::RgbImage::from_raw(w, h, rgb)
                .ok_or_else(|| io_error(path, "image of the wrong size"))?;
            save_png(path, &img)
        }
        Format::Npy => {
            let data: Vec<u8> = normals
                .iter()
                .flatten()
                .flat_map(|c| c.to_le_bytes())
                .collect();
            write_npy(path, "<f4", &[h as usize, w as usize, 3], &data)
        }
    }
}

/// Writes a u32 id buffer (row-major, `w` x `h`).
pub fn write_ids(path: &Path, format: Format, w: u32, h: u32, ids: &[u32]) -> Result<()> {
    check_len(path, ids.len(), w, h, 1)?;
    let bytes: Vec<u8> = ids.iter().flat_map(|i| i.to_le_bytes()).collect();
    match format {
        Format::Png => {
            let img = image::RgbaImage::from_raw(w, h, bytes)
                .ok_or_else(|| io_error(path, "image of the wrong size"))?;
            save_png(path, &img)
        }
        Format::Npy => write_npy(path, "<u4", &[h as usize, w as usize], &bytes),
    }
}

fn save_png<P, C>(path: &Path, img: &image::ImageBuffer<P, C>) -> Result<()>
where
    P: image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| io_error(path, e))
}

/// A NumPy `.npy` file, format version 1.0: the magic `\x93NUMPY`, the version (1, 0), the
/// header length (u16, little-endian) and a Python dict literal padded with spaces and a
/// newline so that the data starts at a multiple of 64 bytes, then `data` (C order).
/// `descr` is the dtype, e.g. `<f4` or `<u4`.
///
/// ```
/// let bytes = fiatlux::aov::npy_bytes("<u4", &[1, 2], &[1, 0, 0, 0, 2, 0, 0, 0]);
/// assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
/// // The 61-character dict padded to 118 bytes: the data starts at byte 128.
/// assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), 118);
/// assert_eq!(bytes.len(), 128 + 8);
/// let header = std::str::from_utf8(&bytes[10..128]).unwrap();
/// assert!(header.starts_with("{'descr': '<u4', 'fortran_order': False, 'shape': (1, 2), }"));
/// assert!(header.ends_with('\n'));
/// ```
pub fn npy_bytes(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    // A one-element tuple needs its trailing comma in Python.
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + length (2) + header + '\n', padded to a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.div_ceil(64) * 64 - unpadded));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn write_npy(path: &Path, descr: &str, shape: &[usize], data: &[u8]) -> Result<()> {
    std::fs::write(path, npy_bytes(descr, shape, data)).map_err(|e| io_error(path, e))
}
