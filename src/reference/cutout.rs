//! Cut-outs in the reference (`crate::raster`, step 6): the alpha test of a covered sample,
//! from the f64 ray-cast barycentrics, on the same texels and integer threshold as the GPU.

use super::texture::{nearest_alpha, RefMaps};
use crate::raster::ALPHA_TIE_UV;
use crate::scene::texture::MapKind;
use glam::DVec2;

/// The alpha tests of a scene's materials.
pub(super) struct Cutouts {
    /// Per material: its threshold (0: not a cut-out).
    thresholds: Vec<u32>,
}

impl Cutouts {
    /// The thresholds of `scene`'s materials; `None` when no material is a cut-out.
    pub(super) fn new(scene: &crate::scene::Scene) -> Option<Cutouts> {
        let thresholds: Vec<u32> = scene
            .materials
            .iter()
            .map(crate::raster::material_alpha_threshold)
            .collect();
        thresholds
            .iter()
            .any(|&t| t > 0)
            .then_some(Cutouts { thresholds })
    }

    /// Whether `material` is a cut-out (its threshold is above 0).
    pub(super) fn applies(&self, material: usize) -> bool {
        self.thresholds[material] > 0
    }

    /// Whether a sample of a triangle of `material` is kept, its texture coordinates there
    /// `uv` (`None` without texture coordinates) and its material's maps `maps` (`None` where no
    /// map applies).
    pub(super) fn keeps(&self, material: usize, maps: Option<&RefMaps>, uv: Option<DVec2>) -> bool {
        alpha(maps, uv) as u32 >= self.thresholds[material]
    }

    /// Whether the test of [`Cutouts::keeps`] changes within [`ALPHA_TIE_UV`] of `uv` (in each
    /// axis, relative to 1 + |uv|; the eight neighbours of a square that wide): the GPU's f32
    /// coordinates may decide it either way.
    pub(super) fn tie(&self, material: usize, maps: Option<&RefMaps>, uv: Option<DVec2>) -> bool {
        let Some(uv) = uv else {
            return false;
        };
        let keep = self.keeps(material, maps, Some(uv));
        let reach = (DVec2::ONE + uv.abs()) * ALPHA_TIE_UV;
        (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| DVec2::new(dx as f64, dy as f64)))
            .filter(|d| *d != DVec2::ZERO)
            .any(|d| self.keeps(material, maps, Some(uv + reach * d)) != keep)
    }
}

/// The alpha a sample tests: the alpha map's nearest level-0 texel, 255 without the map or
/// texture coordinates.
fn alpha(maps: Option<&RefMaps>, uv: Option<DVec2>) -> u8 {
    match (maps.and_then(|m| m.get(MapKind::Alpha)), uv) {
        (Some(map), Some(uv)) => nearest_alpha(map, uv),
        _ => 255,
    }
}
