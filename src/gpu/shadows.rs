//! Shadow maps on the compute path, a component that owns its buffers: the maps of every casting
//! light in slices of one persistent device buffer (`shadow_maps[]`), and their views.
//!
//! Each view ([`crate::scene::shadow`]) is rendered by the renderer's own vertex, setup,
//! binning and fill stages, depth only, at the map's size, in the same submission as the frame
//! that uses it; a small dispatch (`shadow_resolve.comp`) turns the view's depth|id words into
//! the map's texels on the device.  Nothing of a map goes through the host.
//!
//! A light's maps are kept, and reused by later frames, while the light's views (its position,
//! direction, the map size and the scene's bounds they are fitted to), the casting geometry
//! (every object's mesh, by identity, and transform) and the map's slice are unchanged; a frame
//! then renders no shadow pass.  A view whose frustum misses the scene's bounds (a cube face
//! looking away from everything) is not rendered: its slice is filled with "nothing drawn".

use super::buffer::Buffer;
use super::plan::Placement;
use super::resources::Resources;
use super::skips::Skips;
use crate::abi::*;
use crate::scene::shadow::{light_views, ShadowView};
use crate::scene::Scene;
use crate::{Error, Result};
use ash::vk;
use std::sync::Arc;

/// What a light's maps depend on.
#[derive(Clone, Debug, PartialEq)]
struct LightKey {
    views: Vec<([f32; 16], bool)>,
    size: u32,
    /// Every object's mesh (by address) and transform.
    casters: Vec<(usize, [f32; 16])>,
    /// The first texel of its slice, and the maps buffer it was rendered into.
    first: u32,
    buffer: u64,
}

/// One shadow view to render this frame: the view, its map's size and the first texel of its
/// slice.
pub(super) struct MapJob {
    pub(super) view: ShadowView,
    pub(super) size: u32,
    pub(super) first: u32,
}

/// What the frame needs from the shadow maps.
pub(super) struct ShadowFrame {
    /// Per light: its first view in shadow_views[], or NO_SHADOW.
    pub(super) first_view: Vec<u32>,
    /// FrameUniforms.shadow.
    pub(super) uniforms: [f32; 4],
    /// The contents of the views' uniform buffer.
    pub(super) views: Vec<ShadowViewGpu>,
    /// The views to render this frame.
    pub(super) jobs: Vec<MapJob>,
    /// Slices (first texel, texels) of views with nothing to render: filled with infinity.
    pub(super) empty: Vec<(u32, u32)>,
}

/// The shadow maps kept between frames, and their buffers.
#[derive(Default)]
pub(super) struct ShadowMaps {
    /// Per light, the key its maps in the buffer were rendered with.
    keys: Vec<Option<LightKey>>,
    /// The views' uniform buffer (BIND_SHADOW_VIEWS), MAX_SHADOW_VIEWS entries.
    views: Option<Buffer>,
    /// Every map's texels (BIND_SHADOW_MAPS), written on the device.
    maps: Option<Buffer>,
}

impl ShadowMaps {
    /// Decides which maps of `scene` this frame renders (those whose light, casters or slice
    /// changed), lays out the slices and makes room for them.  The keys are recorded as if
    /// the frame succeeds; [`ShadowMaps::forget`] undoes that when it does not.
    pub(super) fn plan(
        &mut self,
        res: &mut Resources,
        scene: &Scene,
        skips: Skips,
    ) -> Result<ShadowFrame> {
        let binding_range = res.binding_range;
        let s = &scene.shadows;
        let casters: Vec<(usize, [f32; 16])> = scene
            .objects
            .iter()
            .map(|o| (Arc::as_ptr(&o.mesh) as usize, o.transform.to_cols_array()))
            .collect();
        let all: Vec<Vec<ShadowView>> = (0..scene.lights.len())
            .map(|l| light_views(scene, l))
            .collect();
        let views_total: usize = all.iter().map(Vec::len).sum();
        if views_total > MAX_SHADOW_VIEWS as usize {
            return Err(Error::InvalidScene(format!(
                "{views_total} shadow map views, at most {MAX_SHADOW_VIEWS} are supported"
            )));
        }
        let per_view = s.map_size as u64 * s.map_size as u64;
        let texels = views_total as u64 * per_view;
        let bytes = texels * 4;
        if bytes > binding_range || texels > u32::MAX as u64 {
            return Err(Error::InvalidScene(format!(
                "the shadow maps need {} MiB, more than one storage buffer binding of {} MiB \
                 allows; use a smaller map_size or fewer casting lights",
                bytes >> 20,
                binding_range >> 20
            )));
        }
        // The bindings always hold a buffer: every pass binds them.
        let views_bytes = (MAX_SHADOW_VIEWS as usize * size_of::<ShadowViewGpu>()) as u64;
        let (up, gpu) = (Placement::Upload, Placement::Device);
        res.ensure_lent(
            &mut self.views,
            BIND_SHADOW_VIEWS,
            "shadow views",
            views_bytes,
            up,
        )?;
        res.ensure_lent(
            &mut self.maps,
            BIND_SHADOW_MAPS,
            "shadow maps",
            bytes.max(16),
            gpu,
        )?;
        let buffer = self.maps.as_ref().expect("grown").id;

        self.keys.resize_with(scene.lights.len(), || None);
        self.keys.truncate(scene.lights.len());
        let mut frame = ShadowFrame {
            first_view: Vec::with_capacity(all.len()),
            uniforms: [s.bias, s.normal_offset, s.radius() as f32, 0.0],
            views: Vec::with_capacity(views_total),
            jobs: Vec::new(),
            empty: Vec::new(),
        };
        let mut first = 0u32;
        for (light, views) in all.into_iter().enumerate() {
            if views.is_empty() {
                self.keys[light] = None;
                frame.first_view.push(NO_SHADOW);
                continue;
            }
            frame.first_view.push(frame.views.len() as u32);
            let key = LightKey {
                views: views
                    .iter()
                    .map(|v| (v.view_proj.to_cols_array(), v.empty))
                    .collect(),
                size: s.map_size,
                casters: casters.clone(),
                first,
                buffer,
            };
            let reuse = skips.shadow_cache && self.keys[light].as_ref() == Some(&key);
            for v in views {
                frame.views.push(view_gpu(&v, first, s.map_size));
                if !reuse {
                    if v.empty && skips.shadow_faces {
                        frame.empty.push((first, per_view as u32));
                    } else {
                        frame.jobs.push(MapJob {
                            view: v,
                            size: s.map_size,
                            first,
                        });
                    }
                }
                first += per_view as u32;
            }
            self.keys[light] = Some(key);
        }
        // Slot j names the j-th casting light (see ShadowViewGpu.caster).
        let casting: Vec<u32> = (0..frame.first_view.len() as u32)
            .filter(|&l| frame.first_view[l as usize] != NO_SHADOW)
            .collect();
        for (j, &l) in casting.iter().enumerate() {
            if j < frame.views.len() {
                frame.views[j].caster = l;
            }
        }
        frame.uniforms[3] = casting.len() as f32;
        Ok(frame)
    }

    /// Forgets every map: the frame that was to render them failed, so the buffer's contents
    /// are unknown and the next frame renders them all.
    pub(super) fn forget(&mut self) {
        self.keys.clear();
    }

    /// The buffers this component lends to the descriptor sets.
    pub(super) fn bindings(&self) -> impl Iterator<Item = (u32, &Buffer)> {
        [
            (BIND_SHADOW_VIEWS, &self.views),
            (BIND_SHADOW_MAPS, &self.maps),
        ]
        .into_iter()
        .filter_map(|(b, x)| x.as_ref().map(|x| (b, x)))
    }

    /// The views' uniform buffer and the maps' buffer.
    pub(super) fn raw(&self) -> (vk::Buffer, vk::Buffer) {
        let raw = |b: &Option<Buffer>| b.as_ref().expect("planned").raw;
        (raw(&self.views), raw(&self.maps))
    }

    pub(super) fn bytes(&self) -> u64 {
        self.bindings().map(|(_, b)| b.size).sum()
    }
}

/// The lookup's view of `v` (shadow.glsl), its slice starting at texel `first`.
fn view_gpu(v: &ShadowView, first: u32, size: u32) -> ShadowViewGpu {
    ShadowViewGpu {
        view_proj: v.view_proj.to_cols_array_2d(),
        texel: [
            v.texel,
            if v.ortho { 0.0 } else { 1.0 },
            // A and B of the perspective clip z = A z_view + B (shadow.glsl).
            v.camera.far / (v.camera.near - v.camera.far),
            v.camera.near * v.camera.far / (v.camera.near - v.camera.far),
        ],
        first,
        size,
        ..Default::default()
    }
}
