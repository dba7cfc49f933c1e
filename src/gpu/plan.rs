//! The frame plan: how a frame is cut up (bands, chunks) and what device memory it needs,
//! computed from plain numbers before any allocation, so that a scene the device cannot hold
//! is refused before anything is created, and so that the plan can be tested without a device.
//!
//! A frame renders one or more *views* into the same per-frame buffers: its camera, and the
//! shadow maps rendered in the same submission.  The per-frame buffers are sized for the
//! largest of them, buffer by buffer.

use super::scene_data::ChunkLimits;
use crate::abi::*;
use crate::{raster, Error, Result};

/// Sizes of the buffers whose contents the GPU counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Capacities {
    pub(super) raster: u32,
    pub(super) large: u32,
    pub(super) bins: u32,
}

impl Capacities {
    pub(super) fn estimate(triangles: u32, tiles: u32) -> Self {
        // Clipping rarely adds more than a few fan triangles; bins start at two tiles per
        // triangle plus one screen's worth.  Overflow costs one re-run, never a lost triangle.
        Capacities {
            raster: triangles + triangles / 8 + 64,
            large: triangles / 16 + 64,
            bins: triangles.saturating_mul(2).saturating_add(tiles).max(1024),
        }
    }

    /// The estimate for a pass whose setup takes the micro-triangle path (a dense view, at
    /// least MICRO_PIXELS_PER_TRIANGLE triangles per pixel): most triangles are then filled by
    /// setup and need no raster triangle or bin entry, so a quarter of the triangles (back
    /// faces are half of a closed mesh) plus one per four pixels is room for those that do;
    /// `held`, the raster triangles the buffers already hold, is kept, so that a view that
    /// needed more re-runs once, not every frame.  A raster buffer of 64 bytes a triangle
    /// sized for every triangle would exceed one 128 MiB binding from 1.9 M triangles and turn
    /// the addressed variant on (4.4 M triangles: 317 MB).
    pub(super) fn estimate_dense(triangles: u32, tiles: u32, pixels: u64, held: u32) -> Self {
        let full = Capacities::estimate(triangles, tiles);
        let dense = (triangles / 4).saturating_add((pixels / 4).min(u32::MAX as u64) as u32);
        let raster = dense.saturating_add(64).max(held).min(full.raster);
        Capacities {
            raster,
            large: (raster / 16 + 64).min(full.large),
            bins: raster
                .saturating_mul(2)
                .saturating_add(tiles)
                .max(1024)
                .min(full.bins),
        }
    }

    /// The larger of each capacity.
    pub(super) fn max(self, other: Capacities) -> Capacities {
        Capacities {
            raster: self.raster.max(other.raster),
            large: self.large.max(other.large),
            bins: self.bins.max(other.bins),
        }
    }

    /// Each capacity grown to at least the count the GPU reported, with an eighth to spare;
    /// `None` when nothing overflowed.
    pub(super) fn grown(self, counters: &Counters) -> Option<Capacities> {
        let needed = Capacities {
            raster: self.raster.max(counters.raster_count),
            large: self.large.max(counters.large_count),
            bins: self.bins.max(counters.bin_total),
        };
        (needed != self).then(|| Capacities {
            raster: needed.raster.saturating_add(needed.raster / 8),
            large: needed.large.saturating_add(needed.large / 8),
            bins: needed.bins.saturating_add(needed.bins / 8),
        })
    }
}

/// One pass's view of the per-frame buffers: the band of pixels it renders and the largest
/// chunk it streams through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PassSize {
    pub(super) width: u32,
    /// Rows of the band.
    pub(super) rows: u32,
    pub(super) samples: u32,
    /// Vertex slots and triangle ids of the largest chunk.
    pub(super) vertices: u32,
    pub(super) triangles: u32,
    /// Whether the vertex stage writes Gouraud colours (the view's HAS_GOURAUD).
    pub(super) gouraud: bool,
}

impl PassSize {
    pub(super) fn tiles(&self) -> u32 {
        let (x, y) = raster::tile_grid(self.width, self.rows);
        x * y
    }
}

/// Where a per-frame buffer lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Placement {
    /// Written and read by shaders only (device-local memory).
    Device,
    /// Written by shaders and read by the host after the frame: device-local memory, read
    /// in place where the device's memory is host visible, else copied once into host-visible
    /// memory at the end of the frame.
    Output,
    /// Written by the host before the frame (through the frame's upload copies).
    Upload,
}

/// The per-frame buffers: slot, name, bytes and placement, for passes of `sizes` (the
/// largest of each buffer) with capacities `caps`.  The one list both for allocating and for
/// the memory estimate that refuses a scene before any allocation.
pub(super) fn frame_buffers(
    sizes: &[PassSize],
    caps: Capacities,
) -> [(u32, &'static str, u64, Placement); 15] {
    let bytes = |n: u64, each: usize| n.saturating_mul(each as u64);
    let most = |f: &dyn Fn(&PassSize) -> u64| sizes.iter().map(f).max().unwrap_or(0);
    let pixels = most(&|s| s.width as u64 * s.rows as u64);
    let samples = most(&|s| (s.width as u64 * s.rows as u64).saturating_mul(s.samples as u64));
    let tiles = most(&|s| s.tiles() as u64);
    let v = most(&|s| s.vertices as u64);
    let gouraud = most(&|s| if s.gouraud { s.vertices as u64 } else { 0 });
    let t = most(&|s| s.triangles as u64);
    use Placement::*;
    [
        (
            BIND_FRAME,
            "frame",
            size_of::<FrameUniforms>() as u64,
            Upload,
        ),
        (BIND_CLIP, "clip positions", bytes(v, 16), Device),
        (
            BIND_WORLD,
            "world attributes",
            bytes(v, size_of::<VertexOut>()),
            Device,
        ),
        (
            BIND_GOURAUD,
            "Gouraud colours",
            bytes(gouraud, size_of::<GouraudColors>()).max(16),
            Device,
        ),
        (
            BIND_RASTER,
            "raster triangles",
            bytes(caps.raster as u64, size_of::<RasterTri>()),
            Device,
        ),
        (
            BIND_TRIS,
            "triangle table",
            bytes(t, size_of::<TriRecord>()),
            Device,
        ),
        (BIND_CLIP_LIST, "clip list", bytes(t, 4), Device),
        (
            BIND_COUNTERS,
            "counters",
            size_of::<Counters>() as u64,
            Device,
        ),
        (BIND_TILE_COUNT, "tile counts", bytes(tiles, 4), Device),
        (BIND_TILE_LIST, "non-empty tiles", bytes(tiles, 4), Device),
        (
            BIND_LARGE,
            "large triangles",
            bytes(caps.large as u64, 4),
            Device,
        ),
        (
            BIND_SMALL,
            "small triangles",
            bytes(caps.raster as u64, 4),
            Device,
        ),
        (BIND_BINS, "bins", bytes(caps.bins as u64, 8), Device),
        (BIND_DEPTH, "depth and id", bytes(samples, 8), Output),
        (BIND_COLOR, "colour", bytes(pixels, 4), Output),
    ]
}

/// Rows per band of a `width` x `height` view of `samples` samples.  The depth/id buffer
/// (8 bytes a sample) is the largest per-pixel buffer; a view whose buffer would not fit one
/// storage-buffer binding of `binding_range` bytes is rendered in horizontal bands of whole
/// tile rows, each a full pass over the scene (at most `rows_limit` rows, for tests).
/// Snapping and planes use the whole image's coordinates, so banding changes no pixel.
pub(super) fn band_height(
    width: u32,
    height: u32,
    samples: u32,
    binding_range: u64,
    rows_limit: Option<u32>,
) -> u32 {
    let max_pixels = binding_range / (8 * samples.max(1) as u64);
    let mut rows_fit = (max_pixels / width.max(1) as u64).min(height as u64) as u32;
    if let Some(rows) = rows_limit {
        rows_fit = rows_fit.min(rows);
    }
    if rows_fit >= height {
        height
    } else {
        (rows_fit / TILE_SIZE * TILE_SIZE).max(TILE_SIZE)
    }
}

/// The bands of a view of `height` rows, `band` rows each but the last: (first row, rows).
/// The one band loop of every view (camera and shadow maps).
pub(super) fn bands(height: u32, band: u32) -> impl Iterator<Item = (u32, u32)> {
    let band = band.max(1);
    (0..height.div_ceil(band)).map(move |k| {
        let y0 = k * band;
        (y0, band.min(height - y0))
    })
}

/// What the memory plan needs to know of the scene: counts and bytes, no meshes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct SceneSize {
    /// Vertices and triangles drawn (instances counted each time).
    pub(super) vertices: u64,
    pub(super) triangles: u64,
    /// Vertices and triangles stored (each distinct mesh once).
    pub(super) stored_vertices: u64,
    pub(super) stored_triangles: u64,
    /// Bytes of the texture coordinates and texels.
    pub(super) uv_bytes: u64,
    pub(super) texel_bytes: u64,
    /// Whether a material is shaded Gouraud (the vertex stage then writes colours).
    pub(super) gouraud: bool,
}

impl SceneSize {
    /// The counts and bytes of `scene`.
    pub(super) fn of(scene: &crate::scene::Scene) -> SceneSize {
        let (sv, st) = scene.distinct_meshes().fold((0u64, 0u64), |(v, t), m| {
            (v + m.positions.len() as u64, t + m.triangles.len() as u64)
        });
        SceneSize {
            vertices: scene.vertex_count() as u64,
            triangles: scene.triangle_count() as u64,
            stored_vertices: sv,
            stored_triangles: st,
            uv_bytes: super::textures::uv_bytes(scene),
            texel_bytes: super::textures::texel_bytes(scene),
            gouraud: scene
                .materials
                .iter()
                .any(|m| m.shading == crate::scene::Shading::Gouraud),
        }
    }
}

/// What the memory plan needs to know of the device.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct MemoryLimits {
    /// The largest single allocation.
    pub(super) max_allocation: u64,
    /// Device memory a frame may use.
    pub(super) budget: u64,
}

/// One view of the frame, in pixels: its band (the first pass's rows) and samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ViewSize {
    pub(super) width: u32,
    pub(super) rows: u32,
    pub(super) samples: u32,
}

/// Plans the frame's device memory: `None` when the whole frame fits (one chunk), else the
/// chunk limits that fit beside the stored geometry; refuses a scene whose stored geometry and
/// smallest chunk cannot fit `limits.budget`, or whose buffers exceed the largest allocation.
/// The per-frame buffers counted are those of the first pass over the first band of every
/// view in `views`; a pass that needs more (bins grown after counting) can still fail later,
/// with a clear allocation error.  `max_chunk`: the most triangles a chunk may hold.
pub(super) fn plan_memory(
    scene: SceneSize,
    views: &[ViewSize],
    limits: MemoryLimits,
    max_chunk: Option<u32>,
) -> Result<Option<ChunkLimits>> {
    let SceneSize {
        vertices: v,
        triangles: t,
        stored_vertices: sv,
        stored_triangles: st,
        ..
    } = scene;
    let per_frame = |vertices: u64, triangles: u64| {
        let clamp = |n: u64| n.min(u32::MAX as u64) as u32;
        let sizes: Vec<PassSize> = views
            .iter()
            .map(|view| PassSize {
                width: view.width,
                rows: view.rows,
                samples: view.samples,
                vertices: clamp(vertices),
                triangles: clamp(triangles),
                gouraud: scene.gouraud,
            })
            .collect();
        let tiles = sizes.iter().map(PassSize::tiles).max().unwrap_or(0);
        let caps = Capacities::estimate(clamp(triangles), tiles);
        frame_buffers(&sizes, caps).map(|(_, name, size, _)| (name, size))
    };
    let stored = [
        ("vertices", sv.saturating_mul(size_of::<VertexIn>() as u64)),
        ("indices", st.saturating_mul(12)),
        ("polygon edges", st.saturating_mul(4)),
        ("texture coordinates", scene.uv_bytes),
        ("texels", scene.texel_bytes),
    ];
    let max = limits.max_allocation;
    let budget = limits.budget;
    let fits = |buffers: &[(&'static str, u64)]| {
        let too_large = buffers.iter().find(|(_, size)| *size > max).copied();
        let total = buffers.iter().fold(0u64, |a, (_, b)| a.saturating_add(*b));
        (too_large, total)
    };
    let with = |vertices: u64, triangles: u64| {
        let mut all = stored.to_vec();
        all.extend(per_frame(vertices, triangles));
        fits(&all)
    };
    if let Some((name, size)) = stored.iter().find(|(_, size)| *size > max) {
        return Err(Error::InvalidScene(format!(
            "buffer {name} would need {} MiB, more than the device's largest allocation \
             of {} MiB ({st} triangles, {sv} vertices stored)",
            size >> 20,
            max >> 20
        )));
    }
    let wanted = max_chunk.map(|c| c as u64);
    if wanted.is_none_or(|c| c >= t) {
        if let (None, total) = with(v, t) {
            if total <= budget {
                return Ok(None);
            }
        }
    }
    // Chunks: the largest whole number of blocks that fits, within any requested maximum.
    let block = super::scene_data::CHUNK_BLOCK as u64;
    let ratio = v as f64 / t.max(1) as f64;
    let vertices_for = |triangles: u64| (triangles as f64 * ratio * 1.25).ceil() as u64;
    let fits_chunk = |triangles: u64| {
        let (too_large, total) = with(vertices_for(triangles), triangles);
        too_large.is_none() && total <= budget
    };
    let mut blocks = wanted.unwrap_or(t).div_ceil(block).max(1);
    while blocks > 1 && !fits_chunk(blocks * block) {
        blocks = (blocks * 3 / 4).min(blocks - 1);
    }
    if !fits_chunk(blocks * block) {
        let (_, total) = with(vertices_for(block), block);
        let (width, rows) = views.first().map_or((0, 0), |v| (v.width, v.rows));
        return Err(Error::InvalidScene(format!(
            "the scene needs about {} MiB of device memory ({st} triangles and {sv} vertices \
             stored, {t} triangles drawn, chunks of {block} triangles, {width}x{rows} \
             pixels a pass), more than the {} MiB the device has",
            total.div_ceil(1 << 20),
            budget >> 20
        )));
    }
    let triangles = (blocks * block).min(u32::MAX as u64) as u32;
    Ok(Some(ChunkLimits {
        triangles,
        vertices: vertices_for(triangles as u64).min(u32::MAX as u64) as u32,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GIB: u64 = 1 << 30;
    const LAVAPIPE: MemoryLimits = MemoryLimits {
        max_allocation: 2 * GIB,
        budget: 2 * GIB,
    };

    fn mesh(triangles: u64) -> SceneSize {
        SceneSize {
            vertices: triangles / 2,
            triangles,
            stored_vertices: triangles / 2,
            stored_triangles: triangles,
            uv_bytes: 16,
            texel_bytes: 16,
            gouraud: false,
        }
    }

    fn view(width: u32, rows: u32, samples: u32) -> ViewSize {
        ViewSize {
            width,
            rows,
            samples,
        }
    }

    #[test]
    fn capacities_never_start_at_zero() {
        let c = Capacities::estimate(0, 0);
        assert!(c.raster > 0 && c.large > 0 && c.bins >= 1024);
        // The bin estimate saturates instead of overflowing for absurd tile counts.
        let c = Capacities::estimate(1000, u32::MAX);
        assert_eq!(c.bins, u32::MAX);
    }

    #[test]
    fn capacities_grow_past_what_overflowed_and_only_then() {
        let caps = Capacities::estimate(1000, 100);
        let fits = Counters {
            raster_count: caps.raster,
            bin_total: 10,
            ..Default::default()
        };
        assert_eq!(caps.grown(&fits), None);
        let over = Counters {
            bin_total: caps.bins * 3,
            ..fits
        };
        let grown = caps.grown(&over).expect("the bins overflowed");
        assert!(grown.bins >= caps.bins * 3 && grown.raster >= caps.raster);
        // A dense view's estimate is smaller, never larger, keeps what is held, and grows
        // the same way.
        let full = Capacities::estimate(4_000_000, 8160);
        let dense = Capacities::estimate_dense(4_000_000, 8160, 1920 * 1080, 0);
        assert!(dense.raster < full.raster / 2 && dense.bins < full.bins);
        assert!(dense.raster >= 1_000_000 + 1920 * 1080 / 4);
        let held = Capacities::estimate_dense(4_000_000, 8160, 1920 * 1080, 3_000_000);
        assert_eq!(held.raster, 3_000_000);
        let huge = Capacities::estimate_dense(1000, 1, 1 << 40, u32::MAX);
        assert_eq!(huge, Capacities::estimate(1000, 1));
    }

    #[test]
    fn bands_are_whole_tile_rows_within_one_binding() {
        // 1920 x 1080 at 8 bytes a sample: 16.6 MB, one band under 128 MiB.
        assert_eq!(band_height(1920, 1080, 1, 128 << 20, None), 1080);
        // 16 samples: 265 MB, bands of whole tile rows under 128 MiB.
        let rows = band_height(1920, 1080, 16, 128 << 20, None);
        assert!(rows < 1080 && rows.is_multiple_of(TILE_SIZE));
        assert!(1920 * rows as u64 * 16 * 8 <= 128 << 20);
        // A test limit, rounded down to whole tile rows, never below one tile row.
        assert_eq!(band_height(64, 48, 1, 128 << 20, Some(20)), TILE_SIZE);
        assert_eq!(band_height(64, 48, 1, 128 << 20, Some(1)), TILE_SIZE);
        let covered: Vec<_> = bands(50, 16).collect();
        assert_eq!(covered, [(0, 16), (16, 16), (32, 16), (48, 2)]);
        assert_eq!(bands(48, 48).count(), 1);
    }

    #[test]
    fn a_scene_that_fits_is_one_chunk() {
        let plan = plan_memory(mesh(70_000), &[view(1920, 1080, 1)], LAVAPIPE, None);
        assert_eq!(plan.unwrap(), None);
    }

    #[test]
    fn a_scene_beyond_the_budget_is_chunked_within_it() {
        let limits = MemoryLimits {
            max_allocation: 2 * GIB,
            budget: 600 << 20,
        };
        let plan = plan_memory(mesh(4_000_000), &[view(1280, 720, 1)], limits, None)
            .unwrap()
            .expect("chunked");
        assert!(plan.triangles < 4_000_000);
        assert_eq!(plan.triangles % super::super::scene_data::CHUNK_BLOCK, 0);
        // A requested maximum is honoured even when everything would fit.
        let capped = plan_memory(mesh(200_000), &[view(64, 48, 1)], LAVAPIPE, Some(40_000))
            .unwrap()
            .expect("chunked");
        assert!(capped.triangles <= 65_536);
    }

    #[test]
    fn shadow_views_count_towards_the_per_frame_buffers() {
        // A small camera view and a 4096-texel shadow map: the depth buffer is the map's.
        let sizes = [
            PassSize {
                width: 320,
                rows: 240,
                samples: 1,
                vertices: 10,
                triangles: 10,
                gouraud: false,
            },
            PassSize {
                width: 4096,
                rows: 4096,
                samples: 1,
                vertices: 10,
                triangles: 10,
                gouraud: false,
            },
        ];
        let buffers = frame_buffers(&sizes, Capacities::estimate(10, 1));
        let depth = buffers.iter().find(|b| b.0 == BIND_DEPTH).unwrap();
        assert_eq!(depth.2, 4096 * 4096 * 8);
        assert_eq!(depth.3, Placement::Output);
        let limits = MemoryLimits {
            max_allocation: 2 * GIB,
            budget: 100 << 20,
        };
        assert!(plan_memory(mesh(100), &[view(320, 240, 1)], limits, None).is_ok());
        let err = plan_memory(
            mesh(100),
            &[view(320, 240, 1), view(4096, 4096, 1)],
            limits,
            None,
        )
        .unwrap_err();
        assert!(err.to_string().contains("device memory"), "{err}");
    }

    #[test]
    fn stored_geometry_beyond_one_allocation_is_refused() {
        let limits = MemoryLimits {
            max_allocation: 64 << 20,
            budget: 2 * GIB,
        };
        let err = plan_memory(mesh(10_000_000), &[view(64, 48, 1)], limits, None).unwrap_err();
        assert!(err.to_string().contains("largest allocation"), "{err}");
    }
}
