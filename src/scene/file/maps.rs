//! A material's texture maps as a scene file names them, loaded relative to the file.

use super::super::texture::{MapKind, MaterialMaps, TextureCache, TextureMap, Wrap};
use super::types::{MapFile, MaterialFile};
use crate::{Error, Result};
use std::path::Path;

impl MaterialFile {
    /// The maps named, each loaded relative to `dir` through `cache`; a file that cannot be
    /// used is a warning naming the material, which keeps its colour.
    pub(super) fn maps(
        &self,
        name: &str,
        dir: &Path,
        cache: &mut TextureCache,
        warnings: &mut Vec<String>,
    ) -> Result<MaterialMaps> {
        let mut maps = MaterialMaps::default();
        let all = [
            &self.diffuse_map,
            &self.ambient_map,
            &self.specular_map,
            &self.shininess_map,
            &self.bump_map,
            &self.normal_map,
            &self.alpha_map,
        ];
        for (kind, spec) in MapKind::ALL.into_iter().zip(all) {
            let Some(spec) = spec else { continue };
            let (file, options) = match spec {
                MapFile::File(f) => (f, None),
                MapFile::Options(o) => (&o.file, Some(o)),
            };
            let texture = match cache.load(&dir.join(file), warnings) {
                Ok(t) => t,
                Err(e) => {
                    warnings.push(format!(
                        "material `{name}`: \"{}\": {e}; the material keeps its colour",
                        kind.scene_key()
                    ));
                    continue;
                }
            };
            let mut map = TextureMap::new(texture);
            if let Some(o) = options {
                map.scale = o.scale.map_or(map.scale, glam::Vec2::from);
                map.offset = o.offset.map_or(map.offset, glam::Vec2::from);
                map.wrap = Wrap::both(o.clamp);
                map.strength = o.strength.unwrap_or(map.strength);
                let finite =
                    map.scale.is_finite() && map.offset.is_finite() && map.strength.is_finite();
                if !finite {
                    return Err(Error::InvalidScene(format!(
                        "material `{name}`: \"{}\" has a non-finite scale, offset or strength",
                        kind.scene_key()
                    )));
                }
            }
            if kind == MapKind::Alpha {
                map.texture = crate::scene::texture::Texture::as_alpha_mask(&map.texture);
            }
            maps.set(kind, Some(map));
        }
        Ok(maps)
    }

    /// The material's cut-out: with "alpha_map", "alpha" or "alpha_cutoff", at the cutoff
    /// (default 0.5) with the constant alpha (default 1).
    pub(super) fn cutout(&self) -> Option<crate::scene::Cutout> {
        (self.alpha_map.is_some() || self.alpha.is_some() || self.alpha_cutoff.is_some()).then(
            || crate::scene::Cutout {
                alpha: self.alpha.unwrap_or(1.0),
                cutoff: self.alpha_cutoff.unwrap_or(0.5),
            },
        )
    }
}
