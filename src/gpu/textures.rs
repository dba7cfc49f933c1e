//! The scene's texture maps as the shade stage reads them (`shaders/texture.glsl`): texture
//! coordinates per vertex, every texture's mip pyramid packed into one texel buffer with a
//! [`TexLevelGpu`] per level, and a [`MapGpu`] per material and map slot.  The conversion is
//! device-free; [`Textures::sync`] uploads it when it changes.

use super::buffer::Buffer;
use super::plan::Placement;
use super::recorder::Recorder;
use super::resources::Resources;
use super::upload::upload_staged;
use crate::abi::*;
use crate::scene::texture::{MapKind, Texture};
use crate::scene::{Material, Mesh, Object, Scene};
use crate::Result;
use ash::vk;
use std::sync::Arc;

/// Whether `object`'s maps apply: its material has one, is shaded per pixel, and its mesh has
/// texture coordinates.
pub(super) fn maps_apply(object: &Object, material: &Material) -> bool {
    material.maps.any() && !object.mesh.uvs.is_empty() && material.shading.per_pixel()
}

/// Whether any object of `scene` is drawn with texture maps.
pub(super) fn scene_textured(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| {
        scene
            .materials
            .get(o.material)
            .is_some_and(|m| maps_apply(o, m))
    })
}

/// Bit MAP_* set for each map kind that some object is drawn with.
pub(super) fn map_kinds_applied(scene: &Scene) -> u32 {
    scene
        .objects
        .iter()
        .filter_map(|o| scene.materials.get(o.material).filter(|m| maps_apply(o, m)))
        .fold(0, |bits, m| bits | map_bits(m))
}

/// MaterialGpu.mode.w of `material`: bit MAP_* per map it has.
pub(super) fn map_bits(material: &Material) -> u32 {
    MapKind::ALL
        .iter()
        .enumerate()
        .filter(|(_, &k)| material.maps.get(k).is_some())
        .fold(0, |bits, (i, _)| bits | 1 << i)
}

/// The distinct textures of the scene's materials, in order of first use.
fn textures(scene: &Scene) -> Vec<Arc<Texture>> {
    let mut out: Vec<Arc<Texture>> = Vec::new();
    for m in &scene.materials {
        for map in m.maps.maps.iter().flatten() {
            if !out.iter().any(|t| Arc::ptr_eq(t, &map.texture)) {
                out.push(map.texture.clone());
            }
        }
    }
    out
}

/// Bytes of the texture-coordinate buffer (one vec2 per vertex when some map applies).
pub(super) fn uv_bytes(scene: &Scene) -> u64 {
    if scene_textured(scene) {
        // At most (instances store theirs once).
        scene.vertex_count() as u64 * 8
    } else {
        16
    }
}

/// Bytes of the texel buffer: every texture's pyramid.
pub(super) fn texel_bytes(scene: &Scene) -> u64 {
    textures(scene)
        .iter()
        .map(|t| t.texel_count() as u64 * 4)
        .sum::<u64>()
        .max(16)
}

/// The texture data of a scene: the small per-frame parts (levels, maps) and the key of the
/// large ones (texels, texture coordinates), which are packed only when the key changes.
pub(super) struct TextureData {
    /// The textures packed, by identity: with `meshes`, the upload's cache key.
    textures: Vec<Arc<Texture>>,
    /// The distinct meshes in the order of the stored vertices, by identity, when some map
    /// applies (their texture coordinates are uploaded); empty otherwise.
    meshes: Vec<Arc<Mesh>>,
    levels: Vec<TexLevelGpu>,
    maps: Vec<MapGpu>,
}

impl TextureData {
    /// Packs the textures and maps of `scene`.
    pub(super) fn new(scene: &Scene) -> TextureData {
        let textures = textures(scene);
        let mut offset = 0;
        let mut levels = Vec::new();
        let mut first_level = Vec::with_capacity(textures.len());
        for t in &textures {
            first_level.push(levels.len() as u32);
            for level in &t.levels {
                levels.push(TexLevelGpu {
                    offset,
                    width: level.width,
                    height: level.height,
                    pad: 0,
                });
                offset += level.texels.len() as u32;
            }
        }
        let mut maps = Vec::with_capacity(scene.materials.len() * MAP_KINDS as usize);
        for m in &scene.materials {
            for kind in MapKind::ALL {
                maps.push(match m.maps.get(kind) {
                    None => MapGpu::default(),
                    Some(map) => {
                        let k = textures
                            .iter()
                            .position(|t| Arc::ptr_eq(t, &map.texture))
                            .expect("every map's texture is packed");
                        MapGpu {
                            transform: [map.scale.x, map.scale.y, map.offset.x, map.offset.y],
                            first_level: first_level[k],
                            levels: map.texture.levels.len() as u32,
                            flags: map.wrap[0].code() | map.wrap[1].code() << MAP_WRAP_V_SHIFT,
                            strength: map.strength,
                            width: map.texture.size().0,
                            height: map.texture.size().1,
                            cross_u: map.cross.x,
                            cross_v: map.cross.y,
                        }
                    }
                });
            }
        }
        let meshes = if scene_textured(scene) {
            // In the order of the stored vertices (scene_data's Geometry::build).
            scene.distinct_meshes().cloned().collect()
        } else {
            Vec::new()
        };
        TextureData {
            textures,
            meshes,
            levels,
            maps,
        }
    }

    /// Every texture's pyramid, level by level, in the order of `levels`.
    fn texels(&self) -> Vec<u32> {
        self.textures
            .iter()
            .flat_map(|t| &t.levels)
            .flat_map(|level| level.texels.iter().map(|&c| u32::from_le_bytes(c)))
            .collect()
    }

    /// Texture coordinates of every stored vertex (zero for meshes without).
    fn uvs(&self) -> Vec<[f32; 2]> {
        self.meshes
            .iter()
            .flat_map(|m| {
                (0..m.positions.len()).map(|i| m.uvs.get(i).map_or([0.0; 2], |uv| uv.to_array()))
            })
            .collect()
    }

    /// Whether `self` holds the same textures and meshes as `other`, by identity: O(objects),
    /// like the geometry cache (the meshes and textures are shared, never changed in place).
    fn same_upload(&self, other: &TextureData) -> bool {
        fn same<T>(a: &[Arc<T>], b: &[Arc<T>]) -> bool {
            a.len() == b.len() && a.iter().zip(b).all(|(a, b)| Arc::ptr_eq(a, b))
        }
        same(&self.textures, &other.textures) && same(&self.meshes, &other.meshes)
    }
}

/// Zero-sized data would make an empty buffer: every binding holds at least 16 bytes.
fn at_least_16(bytes: usize) -> u64 {
    (bytes as u64).max(16)
}

/// The texture buffers, a component that owns them: texture coordinates and texels (uploaded
/// through staging when the scene's textures or meshes change), levels and maps (small, staged
/// with the frame's uploads every frame).
#[derive(Default)]
pub(super) struct Textures {
    /// What the texture-coordinate and texel buffers hold (the upload's key only).
    key: Option<TextureData>,
    uvs: Option<Buffer>,
    texels: Option<Buffer>,
    levels: Option<Buffer>,
    maps: Option<Buffer>,
}

/// The small per-frame parts of the textures, for the frame's uploads.
pub(super) struct TextureFrame {
    pub(super) maps: Vec<MapGpu>,
    pub(super) levels: Vec<TexLevelGpu>,
}

impl Textures {
    /// Uploads the texture coordinates and texels of `scene` through staging unless the
    /// buffers hold them already; returns the maps and levels for the frame's uploads.
    pub(super) fn sync(
        &mut self,
        res: &mut Resources,
        recorder: &Recorder,
        scene: &Scene,
    ) -> Result<TextureFrame> {
        use std::mem::size_of_val;
        let data = TextureData::new(scene);
        fn one<T: Clone + Default>(v: &[T]) -> Vec<T> {
            if v.is_empty() {
                vec![T::default()]
            } else {
                v.to_vec()
            }
        }
        let frame = TextureFrame {
            maps: one(&data.maps),
            levels: one(&data.levels),
        };
        let maps = at_least_16(size_of_val(&frame.maps[..]));
        let levels = at_least_16(size_of_val(&frame.levels[..]));
        let up = Placement::Upload;
        res.ensure_lent(&mut self.maps, BIND_MAPS, "texture maps", maps, up)?;
        res.ensure_lent(
            &mut self.levels,
            BIND_TEX_LEVELS,
            "texture levels",
            levels,
            up,
        )?;
        let fresh = self.uvs.is_none() || self.texels.is_none();
        if !fresh && self.key.as_ref().is_some_and(|t| t.same_upload(&data)) {
            return Ok(frame);
        }
        self.key = None;
        let (uvs, texels) = (data.uvs(), data.texels());
        let uv_bytes = at_least_16(uvs.len() * 8);
        let texel_bytes = at_least_16(texels.len() * 4);
        let (uv_name, texel_name) = ("texture coordinates", "texels");
        res.ensure_lent(&mut self.uvs, BIND_UVS, uv_name, uv_bytes, up)?;
        res.ensure_lent(&mut self.texels, BIND_TEXELS, texel_name, texel_bytes, up)?;
        let ctx = res.ctx().clone();
        let raw = |b: &Option<Buffer>| b.as_ref().expect("grown").raw;
        upload_staged(
            &ctx,
            recorder,
            &[
                (bytemuck::cast_slice(&uvs), raw(&self.uvs)),
                (bytemuck::cast_slice(&texels), raw(&self.texels)),
            ],
            &mut res.allocations,
            "the texture upload",
        )?;
        // The key only: the texels are on the device now.
        self.key = Some(TextureData {
            levels: Vec::new(),
            maps: Vec::new(),
            ..data
        });
        Ok(frame)
    }

    /// The buffers this component lends to the descriptor sets.
    pub(super) fn bindings(&self) -> impl Iterator<Item = (u32, &Buffer)> {
        [
            (BIND_UVS, &self.uvs),
            (BIND_TEXELS, &self.texels),
            (BIND_TEX_LEVELS, &self.levels),
            (BIND_MAPS, &self.maps),
        ]
        .into_iter()
        .filter_map(|(b, x)| x.as_ref().map(|x| (b, x)))
    }

    /// The levels' and maps' buffers, for the frame's uploads.
    pub(super) fn raw(&self) -> (vk::Buffer, vk::Buffer) {
        let raw = |b: &Option<Buffer>| b.as_ref().expect("synced").raw;
        (raw(&self.levels), raw(&self.maps))
    }

    pub(super) fn bytes(&self) -> u64 {
        self.bindings().map(|(_, b)| b.size).sum()
    }
}
