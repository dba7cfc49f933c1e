//! Materials and their textures: the rule onto pbr and Phong, images decoded once.

use super::super::texture::{MapKind, Texture, TextureCache, TextureMap, Wrap};
use super::super::{Cutout, Material, Pbr, Shading};
use super::data::resolve_uri;
use super::MAX_SHININESS;
use ::gltf::texture::WrappingMode;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// A glTF metallic-roughness material: [`Shading::Pbr`] with these parameters, and the
/// lecture's Phong coefficients that the other models (`--shading phong`, ...) use instead:
/// - k_d = base (1 - metallic): metals have no diffuse reflection;
/// - k_a = base: the ambient term stands in for image-based lighting, whose integral over a
///   uniform environment is close to the base colour for metals and dielectrics alike;
/// - k_s = 0.04 (1 - metallic) + base metallic, the Fresnel reflectance at normal incidence
///   (F0) of glTF's BRDF;
/// - Blinn's half-vector highlight with n = 2 / alpha^2 - 2 and alpha = roughness^2 (the
///   exponent whose lobe has the width of a Beckmann lobe of that alpha), in [1,
///   [`MAX_SHININESS`]].
///
/// ```
/// use fiatlux::scene::gltf::metallic_roughness;
/// use glam::Vec3;
/// let gold = metallic_roughness("gold", Vec3::new(1.0, 0.8, 0.3), 1.0, 0.5);
/// assert_eq!(gold.diffuse, Vec3::ZERO);
/// assert_eq!(gold.specular, Vec3::new(1.0, 0.8, 0.3));
/// assert_eq!(gold.shininess, 30.0); // 2 / 0.0625 - 2
/// assert!(gold.blinn);
/// assert_eq!(gold.shading, fiatlux::scene::Shading::Pbr);
/// assert_eq!((gold.pbr.metallic, gold.pbr.roughness), (1.0, 0.5));
/// ```
pub fn metallic_roughness(name: &str, base: Vec3, metallic: f32, roughness: f32) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let alpha = roughness.clamp(0.0, 1.0).powi(2);
    let shininess = if alpha > 0.0 {
        (2.0 / (alpha * alpha) - 2.0).clamp(1.0, MAX_SHININESS)
    } else {
        MAX_SHININESS
    };
    Material {
        blinn: true,
        shading: Shading::Pbr,
        pbr: Pbr {
            base_color: base,
            metallic,
            roughness: roughness.clamp(0.0, 1.0),
            emission: Vec3::ZERO,
        },
        ..Material::new(
            name,
            base,
            base * (1.0 - metallic),
            Vec3::splat(0.04 * (1.0 - metallic)) + base * metallic,
            shininess,
        )
    }
}

/// The project's material for a glTF material (see [`metallic_roughness`]).
pub(super) fn convert_material(
    m: &::gltf::Material,
    textures: &mut Textures,
    warnings: &mut Vec<String>,
) -> Material {
    let name = m.name().map_or_else(
        || format!("material {}", m.index().unwrap_or(0)),
        str::to_string,
    );
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, a] = pbr.base_color_factor();
    let (mut metallic, mut roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
    // A metallicRoughnessTexture scales the factors texel by texel (roughness in green,
    // metallic in blue); the Phong coefficients are per material, so its mean does.
    let mut unused = Vec::new();
    if let Some(info) = pbr.metallic_roughness_texture() {
        match textures.map(&info.texture(), info.tex_coord(), None) {
            Some(map) => {
                let [_, g, b] = map.texture.mean_rgb();
                (metallic, roughness) = (metallic * b, roughness * g);
                warnings.push(format!(
                    "material `{name}`: metallicRoughnessTexture is applied as its mean (metallic {metallic:.2}, roughness {roughness:.2})"
                ));
            }
            None => unused.push("metallicRoughnessTexture"),
        }
    }
    let mut material = metallic_roughness(&name, Vec3::new(r, g, b), metallic, roughness);
    material.two_sided = m.double_sided();
    let base_map = pbr
        .base_color_texture()
        .and_then(|info| textures.map(&info.texture(), info.tex_coord(), info.texture_transform()));
    if let Some(map) = &base_map {
        material.maps.set(MapKind::Diffuse, Some(map.clone()));
        material.maps.set(MapKind::Ambient, Some(map.clone()));
    }
    if let Some(normal) = m.normal_texture() {
        if normal.scale() != 1.0 {
            warnings.push(format!(
                "material `{name}`: the normal map's scale {} is ignored (read as 1)",
                normal.scale()
            ));
        }
        let map = textures.map(&normal.texture(), normal.tex_coord(), None);
        material.maps.set(MapKind::Normal, map);
    }
    if m.occlusion_texture().is_some() {
        unused.push("occlusionTexture");
    }
    material.pbr.emission = Vec3::from(m.emissive_factor());
    if m.emissive_texture().is_some() {
        unused.push("emissiveTexture");
    }
    if !unused.is_empty() {
        warnings.push(format!(
            "material `{name}`: {} not applied yet",
            unused.join(", ")
        ));
    }
    // MASK: a cut-out of the base colour's alpha (factor times texture) at alphaCutoff.
    // BLEND has no order-independent rule here yet: it is cut at 0.5 instead, with a warning.
    let cutoff = match m.alpha_mode() {
        ::gltf::material::AlphaMode::Opaque => None,
        ::gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
        ::gltf::material::AlphaMode::Blend => {
            warnings.push(format!(
                "material `{name}`: alphaMode BLEND is not supported; it is rendered as a cut-out at alpha 0.5 (MASK)"
            ));
            Some(0.5)
        }
    };
    if let Some(cutoff) = cutoff {
        material.cutout = Some(Cutout { alpha: a, cutoff });
        material.maps.set(MapKind::Alpha, base_map);
    }
    material
}

/// The images of a file, decoded once each, and the maps made of them.
pub(super) struct Textures<'a> {
    /// The document's JSON, for the checks the crate's image accessor leaves out.
    json: &'a ::gltf::json::Root,
    dir: &'a Path,
    buffers: &'a [Vec<u8>],
    /// By image index: the texture, `None` when it could not be read (reported once).
    decoded: HashMap<usize, Option<Arc<Texture>>>,
    files: TextureCache,
    /// Problems with images and samplers, one sentence each.
    pub(super) warnings: Vec<String>,
}

impl<'a> Textures<'a> {
    pub(super) fn new(json: &'a ::gltf::json::Root, dir: &'a Path, buffers: &'a [Vec<u8>]) -> Self {
        Textures {
            json,
            dir,
            buffers,
            decoded: HashMap::new(),
            files: TextureCache::new(),
            warnings: Vec::new(),
        }
    }

    /// The map of `texture` read with texture coordinates `set` and an optional
    /// KHR_texture_transform; `None` when its image cannot be read or `set` is not 0.
    fn map(
        &mut self,
        texture: &::gltf::Texture,
        set: u32,
        transform: Option<::gltf::texture::TextureTransform>,
    ) -> Option<TextureMap> {
        let set = transform
            .as_ref()
            .and_then(|t| t.tex_coord())
            .unwrap_or(set);
        if set != 0 {
            self.warnings.push(format!(
                "texture {} uses TEXCOORD_{set}; only TEXCOORD_0 is read, so it is left out",
                texture.index()
            ));
            return None;
        }
        let image = texture.source();
        let decoded = match self.decoded.get(&image.index()) {
            Some(done) => done.clone(),
            None => {
                let result = self.decode(&image);
                let done = match result {
                    Ok(t) => Some(t),
                    Err(e) => {
                        self.warnings.push(format!(
                            "image {}: {e}; its maps are left out",
                            image.index()
                        ));
                        None
                    }
                };
                self.decoded.insert(image.index(), done.clone());
                done
            }
        };
        let mut map = TextureMap::new(decoded?);
        let sampler = texture.sampler();
        let wrap = |mode| match mode {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        };
        map.wrap = [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())];
        if let Some(tt) = transform {
            // The extension's uv' = T R S uv, R = [[cos r, sin r], [-sin r, cos r]], in glTF's
            // coordinates, whose v runs down the image; the project's runs up
            // (v_project = 1 - v_gltf on both sides), which turns it into
            //   u' =  c sx u - s sy v + (s sy + ox),
            //   v' =  s sx u + c sy v + (1 - c sy - oy).
            let [ox, oy] = tt.offset();
            let [sx, sy] = tt.scale();
            let (s, c) = tt.rotation().sin_cos();
            map.scale = Vec2::new(c * sx, c * sy);
            map.cross = Vec2::new(-s * sy, s * sx);
            map.offset = Vec2::new(s * sy + ox, 1.0 - c * sy - oy);
        }
        Some(map)
    }

    /// Decodes one image: from a file, a data URI or a bufferView.
    fn decode(&mut self, image: &::gltf::Image) -> std::result::Result<Arc<Texture>, String> {
        let name = image
            .name()
            .map_or_else(|| format!("image {}", image.index()), str::to_string);
        // The crate's `source()` unwraps these: an image needs a URI or a bufferView, and a
        // bufferView needs a mimeType.
        let json = &self.json.images[image.index()];
        match (&json.uri, &json.buffer_view, &json.mime_type) {
            (None, None, _) => return Err("has neither a uri nor a bufferView".into()),
            (_, Some(_), None) => return Err("names a bufferView but no mimeType".into()),
            _ => {}
        }
        match image.source() {
            ::gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                // The crate's buffer decoder reads data URIs of any media type (it pads the
                // bytes to 4 with zeros, which image decoders ignore after the image's end).
                let bytes =
                    ::gltf::buffer::Data::from_source(::gltf::buffer::Source::Uri(uri), None)
                        .map_err(|e| format!("its data URI cannot be decoded: {e}"))?;
                self.decode_bytes(&name, &bytes.0)
            }
            ::gltf::image::Source::Uri { uri, .. } => {
                let (path, note) = resolve_uri(self.dir, uri)?;
                self.warnings.extend(note);
                self.files.load(&path, &mut self.warnings)
            }
            ::gltf::image::Source::View { view, .. } => {
                let data = &self.buffers[view.buffer().index()];
                let bytes = data
                    .get(view.offset()..view.offset().saturating_add(view.length()))
                    .ok_or("its bufferView lies outside the buffer")?;
                self.decode_bytes(&name, bytes)
            }
        }
    }

    /// A texture from an encoded image in memory (PNG, JPEG, ...).
    fn decode_bytes(
        &mut self,
        name: &str,
        bytes: &[u8],
    ) -> std::result::Result<Arc<Texture>, String> {
        let decoded =
            image::load_from_memory(bytes).map_err(|e| format!("cannot decode `{name}`: {e}"))?;
        Texture::from_image(name, name, &decoded, &mut self.warnings).map(Arc::new)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shininess_follows_roughness_within_its_bounds() {
        let n = |r| metallic_roughness("m", Vec3::ONE, 0.0, r).shininess;
        assert_eq!(n(0.0), MAX_SHININESS);
        assert_eq!(n(1.0), 1.0);
        assert!(n(0.3) > n(0.6));
        let plastic = metallic_roughness("p", Vec3::new(0.5, 0.2, 0.1), 0.0, 1.0);
        assert_eq!(plastic.specular, Vec3::splat(0.04));
        assert_eq!(plastic.diffuse, Vec3::new(0.5, 0.2, 0.1));
    }
}
