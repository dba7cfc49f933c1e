//! One submission: the bands of the views it renders (the shadow maps a frame needs, then a
//! band of the camera's view), recorded into one command buffer with the frame's uploads, run,
//! and run again with larger buffers while some count overflowed.
//!
//! Each band of a view is one or more passes ([`Pass`]): one chunk is one pass; several are a
//! visibility pass over every chunk, then (for the camera) a pass that shades, chunk by chunk,
//! the pixels each chunk's triangles won.  Between views, the view's uniforms and objects are
//! copied into their device buffers from the frame's uploads.  After every pass its counters
//! are copied to host-visible memory, so that one wait tells whether any pass overflowed.

use super::context::Context;
use super::pipeline::Pipelines;
use super::plan::{frame_buffers, Capacities, PassSize, Placement};
use super::record::{Pass, PassBuffers, PassDesc, Recording, STAMPS_PER_PASS};
use super::recorder::Recorder;
use super::resources::{BindingTable, Descriptors, ReadBack, Resources, Uploads};
use super::scene_data::{Chunk, SceneData};
use super::shadows::ShadowMaps;
use super::skips::Skips;
use super::textures::{TextureFrame, Textures};
use crate::abi::*;
use crate::frame::{FrameStats, Outputs, Stage, StageTimes};
use crate::{raster, Error, Result};
use std::sync::Arc;

/// What a view renders into.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Target {
    /// The frame's colour, depth and ids.
    Camera,
    /// A shadow map whose texels start at `first` in shadow_maps[].
    Map { first: u32 },
}

/// One view of a frame: its scene data, the chunks it streams through and its bands.
pub(super) struct View {
    pub(super) data: SceneData,
    pub(super) chunks: Vec<Chunk>,
    pub(super) width: u32,
    pub(super) height: u32,
    /// Rows per band.
    pub(super) band: u32,
    pub(super) target: Target,
}

/// One band of a view: rows `y0 .. y0 + rows`.
#[derive(Clone, Copy)]
pub(super) struct Band<'a> {
    pub(super) view: &'a View,
    pub(super) y0: u32,
    pub(super) rows: u32,
}

impl Band<'_> {
    /// The passes of this band: (chunk, pass, clear).
    fn passes(&self) -> Vec<(&Chunk, Pass, bool)> {
        let v = self.view;
        let camera = v.target == Target::Camera;
        if v.chunks.len() == 1 {
            let pass = if camera { Pass::All } else { Pass::Visibility };
            return vec![(&v.chunks[0], pass, true)];
        }
        let mut passes: Vec<_> = v
            .chunks
            .iter()
            .enumerate()
            .map(|(k, c)| (c, Pass::Visibility, k == 0))
            .collect();
        if camera {
            passes.extend(
                v.chunks
                    .iter()
                    .enumerate()
                    .map(|(k, c)| (c, Pass::Shade, k == 0)),
            );
        }
        passes
    }

    fn size(&self) -> PassSize {
        let d = &self.view.data.frame;
        PassSize {
            width: self.view.width,
            rows: self.rows,
            samples: d.samples.max(1),
            vertices: d.vertex_count,
            triangles: d.triangle_count,
            gouraud: self.view.data.spec & (1 << SPEC_GOURAUD) != 0,
        }
    }
}

/// The data every view of a submission shares, uploaded once at its start.
pub(super) struct Shared<'a> {
    pub(super) materials: &'a [MaterialGpu],
    pub(super) lights: &'a [LightGpu],
    pub(super) shadow_views: &'a [ShadowViewGpu],
    pub(super) textures: &'a TextureFrame,
    /// Shadow-map slices (first texel, texels) to fill with "nothing drawn".
    pub(super) empty_maps: &'a [(u32, u32)],
}

/// What one pass reported.
pub(super) struct PassResult {
    /// Whether it was a pass of the camera's view (else of a shadow map).
    pub(super) camera: bool,
    pub(super) pass: Pass,
    pub(super) counters: Counters,
    pub(super) stage_ms: Option<StageTimes>,
}

/// The bound and the addressed variants of the pipelines.
pub(super) struct Variants {
    pub(super) bound: Pipelines,
    /// Created when a scene first needs it ([`super::pipeline::ADDRESSED`]).
    pub(super) addressed: Option<Pipelines>,
}

/// What a submission records with and into: the renderer's parts, borrowed for one call.
pub(super) struct Submission<'a> {
    pub(super) ctx: &'a Arc<Context>,
    pub(super) res: &'a mut Resources,
    pub(super) variants: &'a mut Variants,
    pub(super) recorder: &'a mut Recorder,
    pub(super) descriptors: &'a mut Descriptors,
    pub(super) uploads: &'a mut Uploads,
    pub(super) readback: &'a mut ReadBack,
    pub(super) textures: &'a Textures,
    pub(super) shadows: &'a ShadowMaps,
    pub(super) skips: Skips,
}

impl Submission<'_> {
    /// Renders `bands` in one submission, growing the counted buffers until nothing
    /// overflows; returns each pass's result and whether the addressed variant ran.  A re-run
    /// changes nothing already drawn: each band clears what it draws into, depth is an atomic
    /// minimum, and shade writes the same colours again.
    pub(super) fn run(
        &mut self,
        bands: &[Band],
        shared: &Shared,
        outputs: Outputs,
    ) -> Result<(Vec<PassResult>, bool)> {
        let held = self.res.raster_capacity();
        let mut caps = bands
            .iter()
            .flat_map(|b| {
                let size = b.size();
                let tiles = size.tiles();
                let pixels = size.width as u64 * size.rows as u64;
                // As setup.comp decides: MICRO && !MULTISAMPLE (GENERAL has both bits).
                let spec = b.view.data.spec;
                let micro = spec & (1 << SPEC_MICRO) != 0 && spec & (1 << SPEC_MULTISAMPLE) == 0;
                b.passes().into_iter().map(move |(c, ..)| {
                    if micro {
                        Capacities::estimate_dense(c.span, tiles, pixels, held)
                    } else {
                        Capacities::estimate(c.span, tiles)
                    }
                })
            })
            .reduce(Capacities::max)
            .unwrap_or(Capacities::estimate(0, 0));
        // Each re-run sizes a buffer from an exact count; a raster overflow hides the true bin
        // count, so up to three runs can be needed.
        for _ in 0..4 {
            let (results, addressed) = self.record(bands, shared, caps, outputs)?;
            let grown = results
                .iter()
                .filter_map(|r| caps.grown(&r.counters))
                .reduce(Capacities::max);
            match grown {
                None => return Ok((results, addressed)),
                Some(g) => caps = g,
            }
        }
        Err(Error::InvalidScene(
            "intermediate buffers kept overflowing after growing".into(),
        ))
    }

    /// Sizes the buffers, writes the descriptor sets and uploads, records every band's passes
    /// with capacities `caps`, submits and waits.
    fn record(
        &mut self,
        bands: &[Band],
        shared: &Shared,
        caps: Capacities,
        outputs: Outputs,
    ) -> Result<(Vec<PassResult>, bool)> {
        let sizes: Vec<PassSize> = bands.iter().map(Band::size).collect();
        for (b, name, size, placement) in frame_buffers(&sizes, caps) {
            self.res.ensure(b, name, size, placement)?;
        }
        let most = |n: usize| n.max(1) as u64;
        let objects = bands.iter().map(|b| b.view.data.objects.len()).max();
        let upload = Placement::Upload;
        let each = |n: usize, t: usize| (most(n) * t as u64).max(16);
        self.res.ensure(
            BIND_OBJECTS,
            "objects",
            each(objects.unwrap_or(0), size_of::<ObjectGpu>()),
            upload,
        )?;
        let (m, l) = (shared.materials.len(), shared.lights.len());
        self.res.ensure(
            BIND_MATERIALS,
            "materials",
            each(m, size_of::<MaterialGpu>()),
            upload,
        )?;
        self.res.ensure(
            BIND_LIGHTS,
            "lights",
            each(l, size_of::<LightGpu>()),
            upload,
        )?;
        let ubo_lights = (MAX_UBO_LIGHTS as usize * size_of::<LightGpu>()) as u64;
        self.res
            .ensure(BIND_LIGHTS_UBO, "uniform lights", ubo_lights, upload)?;

        let table = BindingTable::new(self.res)
            .with(self.textures.bindings())
            .with(self.shadows.bindings());
        let addressed = table.needs_addresses(self.res.binding_range);
        if addressed && self.variants.addressed.is_none() {
            self.variants.addressed = Some(Pipelines::new(self.ctx, true)?);
        }
        let p = if addressed {
            self.variants.addressed.as_mut().expect("created above")
        } else {
            &mut self.variants.bound
        };
        // The lighting stages of every view, before recording (creating one borrows mutably).
        let lits = bands
            .iter()
            .map(|b| p.lit(b.view.data.spec))
            .collect::<Result<Vec<_>>>()?;
        self.descriptors
            .update(self.ctx, p.set, addressed, &table)?;
        let p: &Pipelines = p;

        // The uploads: what every view shares, then each band's uniforms and objects.
        self.uploads.clear();
        let ubo: Vec<LightGpu> = shared
            .lights
            .iter()
            .take(MAX_UBO_LIGHTS as usize)
            .copied()
            .collect();
        let shared_copies = [
            (
                self.uploads.stage(shared.materials),
                self.res.get(BIND_MATERIALS).raw,
            ),
            (
                self.uploads.stage(shared.lights),
                self.res.get(BIND_LIGHTS).raw,
            ),
            (self.uploads.stage(&ubo), self.res.get(BIND_LIGHTS_UBO).raw),
            (
                self.uploads.stage(shared.shadow_views),
                self.shadows.raw().0,
            ),
            (
                self.uploads.stage(&shared.textures.levels),
                self.textures.raw().0,
            ),
            (
                self.uploads.stage(&shared.textures.maps),
                self.textures.raw().1,
            ),
        ];
        let addr = |b: u32| table.address(b);
        let band_copies: Vec<_> = bands
            .iter()
            .map(|band| {
                let f = &band.view.data.frame;
                let (_, tiles_y) = raster::tile_grid(band.view.width, band.rows);
                let uniforms = FrameUniforms {
                    band_y0: band.y0,
                    band_rows: band.rows,
                    tiles_y,
                    raster_capacity: caps.raster,
                    large_capacity: caps.large,
                    bin_capacity: caps.bins,
                    addr_vertices: addr(BIND_VERTICES),
                    addr_indices: addr(BIND_INDICES),
                    addr_edges: addr(BIND_EDGES),
                    addr_clip: addr(BIND_CLIP),
                    addr_world: addr(BIND_WORLD),
                    addr_raster: addr(BIND_RASTER),
                    addr_tris: addr(BIND_TRIS),
                    addr_clip_list: addr(BIND_CLIP_LIST),
                    addr_gouraud: addr(BIND_GOURAUD),
                    addr_large: addr(BIND_LARGE),
                    addr_bins: addr(BIND_BINS),
                    addr_small: addr(BIND_SMALL),
                    addr_uvs: addr(BIND_UVS),
                    addr_texels: addr(BIND_TEXELS),
                    ..*f
                };
                (
                    self.uploads.stage(&[uniforms]),
                    self.uploads.stage(&band.view.data.objects),
                )
            })
            .collect();
        let staging = self.uploads.flush(self.ctx, &mut self.res.allocations)?;

        let passes: usize = bands.iter().map(|b| b.passes().len()).sum();
        let camera = bands.iter().find(|b| b.view.target == Target::Camera);
        let (color_bytes, depth_bytes) = camera.map_or((0, 0), |b| {
            let pixels = b.view.width as u64 * b.rows as u64;
            (pixels * 4, pixels * b.size().samples as u64 * 8)
        });
        let depth_at = color_bytes.next_multiple_of(8);
        let wanted = if outputs.depth || outputs.triangle {
            depth_at + depth_bytes
        } else {
            color_bytes
        };
        let in_place = self.res.read_in_place;
        self.readback.ensure(
            self.ctx,
            passes,
            wanted,
            in_place,
            &mut self.res.allocations,
        )?;
        // SAFETY: the recorder is idle (every submission is waited for).
        unsafe {
            self.recorder
                .ensure_stamps(passes as u32 * STAMPS_PER_PASS)?
        };

        let rec = Recording {
            ctx: self.ctx,
            rec: self.recorder,
            p,
            skips: self.skips,
        };
        let raw = |b: u32| self.res.get(b).raw;
        let buffers = PassBuffers {
            counters: raw(BIND_COUNTERS),
            tile_count: raw(BIND_TILE_COUNT),
            depth: raw(BIND_DEPTH),
            color: raw(BIND_COLOR),
        };
        let history = self.readback.counters.as_ref().expect("ensured").raw;
        let counters_size = size_of::<Counters>() as u64;
        let mut kinds = Vec::with_capacity(passes);
        // SAFETY (this block): one-time recording into the idle command buffer; every buffer
        // recorded stays alive until `submit` has waited for the fence.
        unsafe {
            self.recorder.begin("the frame")?;
            self.recorder.reset_stamps();
            for ((from, size), dst) in shared_copies {
                rec.copy(staging, from, dst, 0, size);
            }
            let maps = self.shadows.raw().1;
            for &(first, texels) in shared.empty_maps {
                // +infinity: "nothing drawn" (shadow_resolve.comp).
                rec.fill(maps, first as u64 * 4, texels as u64 * 4, 0x7F80_0000);
            }
            rec.barrier();
            let mut k = 0u32;
            for ((band, lit), ((u, u_size), (o, o_size))) in
                bands.iter().zip(&lits).zip(band_copies)
            {
                rec.copy(staging, u, raw(BIND_FRAME), 0, u_size);
                rec.copy(staging, o, raw(BIND_OBJECTS), 0, o_size);
                rec.barrier();
                let tiles = band.size().tiles();
                for (chunk, pass, clear) in band.passes() {
                    let desc = PassDesc {
                        chunk,
                        pass,
                        clear,
                        multisample: band.view.data.frame.samples > 1,
                        tiles,
                        background: band.view.data.background_rgba8,
                        lit: *lit,
                    };
                    rec.pass(&desc, buffers, k * STAMPS_PER_PASS);
                    rec.copy(
                        buffers.counters,
                        0,
                        history,
                        k as u64 * counters_size,
                        counters_size,
                    );
                    rec.barrier();
                    kinds.push((band.view.target == Target::Camera, pass));
                    k += 1;
                }
                if let Target::Map { first } = band.view.target {
                    let size = band.view.width;
                    rec.resolve_shadow(first + band.y0 * size, band.rows * size);
                    rec.barrier();
                }
            }
            if !in_place && camera.is_some() {
                let out = self.readback.outputs.as_ref().expect("ensured").raw;
                rec.copy(buffers.color, 0, out, 0, color_bytes);
                if wanted > color_bytes {
                    rec.copy(buffers.depth, 0, out, depth_at, depth_bytes);
                }
            }
            rec.host_barrier();
            self.recorder.submit("the frame")?;
        }
        let counters = self.readback.pass_counters(passes)?;
        let times = self.recorder.stamps_ms(passes as u32 * STAMPS_PER_PASS);
        let results = kinds
            .into_iter()
            .zip(counters)
            .enumerate()
            .map(|(k, ((camera, pass), counters))| PassResult {
                camera,
                pass,
                counters,
                stage_ms: times.as_ref().map(|ms| {
                    let base = k * STAMPS_PER_PASS as usize;
                    StageTimes::from_fn(|s| ms[base + s.index()])
                }),
            })
            .collect();
        Ok((results, addressed))
    }
}

/// Adds the counters and stage times of one submission's passes to `s`.  Counters of banded
/// frames are sums over bands: a triangle that reaches two bands is set up, and counted, in
/// both; a chunked frame counts its triangles in the visibility pass and its pixels in the
/// shading pass.  The shadow passes add only their time, to `shadow_ms`.
pub(super) fn add_results(s: &mut FrameStats, results: &[PassResult]) {
    for r in results {
        let c = &r.counters;
        if !r.camera {
            if let Some(t) = &r.stage_ms {
                *s.shadow_ms.get_or_insert(0.0) += t.total();
            }
            continue;
        }
        if r.pass != Pass::Shade {
            s.triangles_drawn += c.raster_count as u64 + c.micro_count as u64;
            s.culled_backface += c.culled_backface as u64;
            s.culled_frustum += c.culled_frustum as u64;
            s.culled_degenerate += c.culled_degenerate as u64;
            s.clipped += c.clipped as u64;
            s.bin_entries += c.bin_total as u64;
            s.tiles_nonempty += c.tiles_nonempty as u64;
        }
        s.pixels_shaded += c.pixels_shaded as u64;
        if let Some(t) = &r.stage_ms {
            let sum = s.stage_ms.get_or_insert_with(StageTimes::default);
            for stage in Stage::ALL {
                sum[stage] += t[stage];
            }
            s.gpu_ms = Some(sum.total());
        }
    }
}
