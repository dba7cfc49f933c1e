//! Texture maps of materials: images decoded once (PNG, JPEG, TGA, BMP through `image`) with
//! their mip pyramid, how a material applies them ([`TextureMap`], [`MaterialMaps`]) and the
//! filter the renderers sample them with ([`TextureFilter`]).
//!
//! The pyramid is data, built once here and read by both renderers, which each implement the
//! filters on their own (the GPU in `shaders/texture.glsl`, the reference in f64 in
//! `src/reference/texture.rs`).  Texels are 8-bit RGBA values taken as they are stored, with
//! no sRGB decoding: a texel value multiplies its coefficient exactly as a `Kd` of the same
//! value would, and `k_d` is written to the image without any transfer function too.

use crate::abi::MAX_TEXTURE_SIZE;
use glam::Vec2;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One level of a mip pyramid: `width` x `height` RGBA8 texels, row-major, row 0 at the top
/// of the image (v = 1).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureLevel {
    /// Width in texels, at least 1.
    pub width: u32,
    /// Height in texels, at least 1.
    pub height: u32,
    /// The texels, `width * height` of them.
    pub texels: Vec<[u8; 4]>,
}

/// A decoded image and its mip pyramid: level 0 is the image, each further level halves
/// both sides (rounding down, at least 1) down to 1 x 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// What the texture is called in messages (its file name).
    pub name: String,
    /// The pyramid, level 0 first.
    pub levels: Vec<TextureLevel>,
}

impl Texture {
    /// A texture from RGBA8 texels (row-major, row 0 at the top), with its pyramid.  Sides
    /// above [`MAX_TEXTURE_SIZE`] are halved until they fit (the second value says how often).
    ///
    /// ```
    /// use fiatlux::scene::texture::Texture;
    /// let (t, halved) = Texture::from_rgba("grey", 6, 3, vec![[128, 128, 128, 255]; 18]).unwrap();
    /// assert_eq!(halved, 0);
    /// let sides: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
    /// assert_eq!(sides, vec![(6, 3), (3, 1), (1, 1)]);
    /// assert!(Texture::from_rgba("bad", 2, 2, vec![[0; 4]; 3]).is_err());
    /// ```
    pub fn from_rgba(
        name: &str,
        width: u32,
        height: u32,
        texels: Vec<[u8; 4]>,
    ) -> Result<(Texture, u32), String> {
        if width == 0 || height == 0 || texels.len() as u64 != width as u64 * height as u64 {
            return Err(format!(
                "{name}: {} texels for a {width} x {height} image",
                texels.len()
            ));
        }
        let mut base = TextureLevel {
            width,
            height,
            texels,
        };
        let mut halved = 0;
        while base.width.max(base.height) > MAX_TEXTURE_SIZE {
            base = base.reduced();
            halved += 1;
        }
        let mut levels = vec![base];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = last.reduced();
            levels.push(next);
        }
        Ok((
            Texture {
                name: name.to_string(),
                levels,
            },
            halved,
        ))
    }

    /// Checks what the renderers rely on: at least one level, level k of
    /// max(1, side >> k) texels a side (the halving of [`Texture::from_rgba`]) with one texel
    /// each, sides at most [`MAX_TEXTURE_SIZE`], and the pyramid no longer than down to 1 x 1.
    pub fn check(&self) -> Result<(), String> {
        let Some(base) = self.levels.first() else {
            return Err(format!("texture {} has no level", self.name));
        };
        let (w, h) = (base.width, base.height);
        if w == 0 || h == 0 || w.max(h) > MAX_TEXTURE_SIZE {
            return Err(format!(
                "texture {} is {w} x {h}: sides must be 1..={MAX_TEXTURE_SIZE}",
                self.name
            ));
        }
        let full = 32 - w.max(h).leading_zeros();
        if self.levels.len() as u32 > full {
            return Err(format!(
                "texture {} has more levels than down to 1 x 1",
                self.name
            ));
        }
        for (k, l) in self.levels.iter().enumerate() {
            let want = ((w >> k).max(1), (h >> k).max(1));
            if (l.width, l.height) != want || l.texels.len() != l.width as usize * l.height as usize
            {
                return Err(format!(
                    "texture {} level {k} is {} x {} with {} texels, not {} x {}",
                    self.name,
                    l.width,
                    l.height,
                    l.texels.len(),
                    want.0,
                    want.1
                ));
            }
        }
        Ok(())
    }

    /// The mean colour of the image, 0..1 per channel: its pyramid's last, 1 x 1 level.
    pub fn mean_rgb(&self) -> [f32; 3] {
        let texel = self
            .levels
            .last()
            .and_then(|l| l.texels.first())
            .copied()
            .unwrap_or_default();
        [0, 1, 2].map(|c| texel[c] as f32 / 255.0)
    }

    /// The texture read as an alpha mask ([`MapKind::Alpha`]): itself when some texel of level
    /// 0 is not opaque (the image has an alpha channel in use), else a copy whose alpha is its
    /// red channel, every level, as grey-level `map_d` masks are meant.
    ///
    /// ```
    /// use fiatlux::scene::texture::Texture;
    /// use std::sync::Arc;
    /// let grey = Arc::new(Texture::from_rgba("m", 2, 1, vec![[0, 0, 0, 255], [200, 200, 200, 255]]).unwrap().0);
    /// assert_eq!(Texture::as_alpha_mask(&grey).levels[0].texels[1][3], 200);
    /// let rgba = Arc::new(Texture::from_rgba("c", 1, 1, vec![[9, 9, 9, 7]]).unwrap().0);
    /// assert!(Arc::ptr_eq(&Texture::as_alpha_mask(&rgba), &rgba));
    /// ```
    pub fn as_alpha_mask(texture: &Arc<Texture>) -> Arc<Texture> {
        if texture.levels[0].texels.iter().any(|t| t[3] != 255) {
            return texture.clone();
        }
        let mut mask = Texture::clone(texture);
        for level in &mut mask.levels {
            for t in &mut level.texels {
                t[3] = t[0];
            }
        }
        Arc::new(mask)
    }

    /// Side lengths of level 0.
    pub fn size(&self) -> (u32, u32) {
        (self.levels[0].width, self.levels[0].height)
    }

    /// Texels of all levels together.
    pub fn texel_count(&self) -> usize {
        self.levels.iter().map(|l| l.texels.len()).sum()
    }
}

impl TextureLevel {
    /// The next level: sides halved (rounded down, at least 1), each texel the rounded mean
    /// of the box of texels it covers.  Texel x of the new level covers the old columns
    /// floor(x w / w') ..= ceil((x + 1) w / w') - 1, so that odd sides (any size works, not
    /// only powers of two) use every old texel; a 3-wide box shares its middle column with
    /// the neighbour.
    fn reduced(&self) -> TextureLevel {
        let (w, h) = (self.width, self.height);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let span = |i: u32, n: u32, old: u32| {
            let lo = (i as u64 * old as u64 / n as u64) as u32;
            let hi = ((i as u64 + 1) * old as u64).div_ceil(n as u64) as u32;
            lo..hi
        };
        let mut texels = Vec::with_capacity(nw as usize * nh as usize);
        for y in 0..nh {
            let rows = span(y, nh, h);
            for x in 0..nw {
                let cols = span(x, nw, w);
                let mut sum = [0u32; 4];
                let mut n = 0u32;
                for yy in rows.clone() {
                    for xx in cols.clone() {
                        let t = self.texels[(yy * w + xx) as usize];
                        for c in 0..4 {
                            sum[c] += t[c] as u32;
                        }
                        n += 1;
                    }
                }
                texels.push(sum.map(|s| ((s + n / 2) / n) as u8));
            }
        }
        TextureLevel {
            width: nw,
            height: nh,
            texels,
        }
    }
}

/// How texture maps are filtered, the same on both renderers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TextureFilter {
    /// The nearest texel of level 0.
    Nearest,
    /// Bilinear between the four nearest texels of level 0.
    Bilinear,
    /// Bilinear on the two mip levels around the pixel's footprint, blended linearly.
    #[default]
    Trilinear,
    /// Up to [`crate::abi::MAX_ANISOTROPY`] trilinear samples along the footprint's longer
    /// axis, on the level of its shorter one.
    Anisotropic,
}

impl TextureFilter {
    /// Every filter, from the cheapest.
    pub const ALL: [TextureFilter; 4] = [
        TextureFilter::Nearest,
        TextureFilter::Bilinear,
        TextureFilter::Trilinear,
        TextureFilter::Anisotropic,
    ];

    /// Lower-case name, as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            TextureFilter::Nearest => "nearest",
            TextureFilter::Bilinear => "bilinear",
            TextureFilter::Trilinear => "trilinear",
            TextureFilter::Anisotropic => "anisotropic",
        }
    }

    /// The filter called `name` (see [`TextureFilter::name`]).
    pub fn from_name(name: &str) -> Option<TextureFilter> {
        TextureFilter::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// Which coefficient a map multiplies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MapKind {
    /// `map_Kd`: k_d, per channel.
    Diffuse,
    /// `map_Ka`: k_a, per channel.
    Ambient,
    /// `map_Ks`: k_s, per channel.
    Specular,
    /// `map_Ns`: the shininess n, by the red channel.
    Shininess,
    /// `bump` / `map_Bump`: a height map (red channel times the strength) that perturbs the
    /// normal (Blinn).
    Bump,
    /// `norm` / `map_Kn`: a tangent-space normal map.
    Normal,
    /// `map_d`, glTF's base-colour alpha: the alpha channel of a [`crate::scene::Cutout`]
    /// (the nearest level-0 texel at each sample decides its coverage).  It does not colour
    /// anything.
    Alpha,
}

impl MapKind {
    /// Every kind, in the order of [`MaterialMaps::maps`] (and of the GPU's MAP_* slots).
    pub const ALL: [MapKind; 7] = [
        MapKind::Diffuse,
        MapKind::Ambient,
        MapKind::Specular,
        MapKind::Shininess,
        MapKind::Bump,
        MapKind::Normal,
        MapKind::Alpha,
    ];

    /// The key of a scene file's material (`"diffuse_map"`, ...).
    pub fn scene_key(self) -> &'static str {
        match self {
            MapKind::Diffuse => "diffuse_map",
            MapKind::Ambient => "ambient_map",
            MapKind::Specular => "specular_map",
            MapKind::Shininess => "shininess_map",
            MapKind::Bump => "bump_map",
            MapKind::Normal => "normal_map",
            MapKind::Alpha => "alpha_map",
        }
    }

    /// Index into [`MaterialMaps::maps`].
    pub fn index(self) -> usize {
        MapKind::ALL.iter().position(|&k| k == self).unwrap_or(0)
    }
}

/// One map of a material: a shared texture and how texture coordinates reach it.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The texture, shared by every map that names the same file.
    pub texture: Arc<Texture>,
    /// `-s`: texture coordinates are multiplied by this (u, v) ...
    pub scale: Vec2,
    /// `-o`: ... then this is added.
    pub offset: Vec2,
    /// The off-diagonal terms of a rotated transform (KHR_texture_transform's rotation):
    /// u' = scale.x u + cross.x v + offset.x and v' = cross.y u + scale.y v + offset.y.  Zero
    /// for MTL and scene-file maps.
    pub cross: Vec2,
    /// How coordinates outside [0, 1] read the texture, for u and for v (`-clamp on`: both
    /// [`Wrap::Clamp`]; the default repeats).
    pub wrap: [Wrap; 2],
    /// Bump maps: `-bm`, the slope that a height step of 1 (the red channel, 0..1) from one
    /// level-0 texel to the next gives the surface.  Other maps: unused (1).
    pub strength: f32,
}

impl TextureMap {
    /// A map of `texture` with no transform, repeating, strength 1.
    pub fn new(texture: Arc<Texture>) -> TextureMap {
        TextureMap {
            texture,
            scale: Vec2::ONE,
            offset: Vec2::ZERO,
            cross: Vec2::ZERO,
            wrap: [Wrap::Repeat; 2],
            strength: 1.0,
        }
    }
}

impl PartialEq for TextureMap {
    /// Maps are equal when they share the texture (not only its texels) and the options.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.texture, &other.texture)
            && self.scale == other.scale
            && self.offset == other.offset
            && self.wrap == other.wrap
            && self.strength == other.strength
    }
}

/// How a texture coordinate outside [0, 1] reads a texture, per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// The texture repeats with period 1.
    #[default]
    Repeat,
    /// Coordinates take the edge texel.
    Clamp,
    /// The texture repeats mirrored every other period: coordinate t reads t mod 2 when that
    /// is at most 1, else 2 - (t mod 2) (GL's and glTF's MIRRORED_REPEAT).
    Mirror,
}

impl Wrap {
    /// Both axes clamped or both repeating, as MTL's `-clamp` and scene files say.
    pub fn both(clamp: bool) -> [Wrap; 2] {
        [if clamp { Wrap::Clamp } else { Wrap::Repeat }; 2]
    }

    /// The WRAP_* code of the GPU's MapGpu.flags.
    pub fn code(self) -> u32 {
        match self {
            Wrap::Repeat => crate::abi::WRAP_REPEAT,
            Wrap::Clamp => crate::abi::WRAP_CLAMP,
            Wrap::Mirror => crate::abi::WRAP_MIRROR,
        }
    }
}

/// The texture maps of a material, one optional map per [`MapKind`].  A map applies only
/// where the mesh has texture coordinates and the material is Phong- or toon-shaded (per
/// pixel); flat and Gouraud shading ignore maps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialMaps {
    /// Indexed by [`MapKind::index`].
    pub maps: [Option<TextureMap>; 7],
}

impl MaterialMaps {
    /// The map of `kind`, if any.
    pub fn get(&self, kind: MapKind) -> Option<&TextureMap> {
        self.maps[kind.index()].as_ref()
    }

    /// Sets the map of `kind`.
    pub fn set(&mut self, kind: MapKind, map: Option<TextureMap>) {
        self.maps[kind.index()] = map;
    }

    /// Whether the material has any map.
    pub fn any(&self) -> bool {
        self.maps.iter().any(Option::is_some)
    }

    /// Checks every map: finite scale, offset and strength, and a well-formed texture
    /// ([`Texture::check`]).
    pub fn check(&self) -> Result<(), String> {
        for (kind, map) in MapKind::ALL.iter().zip(&self.maps) {
            let Some(map) = map else { continue };
            if !(map.scale.is_finite()
                && map.offset.is_finite()
                && map.cross.is_finite()
                && map.strength.is_finite())
            {
                return Err(format!(
                    "has a {} with a non-finite scale, offset or strength",
                    kind.scene_key()
                ));
            }
            map.texture
                .check()
                .map_err(|e| format!("has a {}: {e}", kind.scene_key()))?;
        }
        Ok(())
    }
}

/// Textures read so far, by file, so that each file is decoded once and shared.
#[derive(Default)]
pub struct TextureCache {
    loaded: HashMap<PathBuf, Result<Arc<Texture>, String>>,
}

impl TextureCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The texture in file `path`, decoded on first use.  `warnings` gets one line when the
    /// image had to be downscaled.  An error says why the file cannot be used (missing,
    /// unreadable, corrupt or of an unsupported format); it is reported once per file, later
    /// calls return the same error.
    pub fn load(
        &mut self,
        path: &Path,
        warnings: &mut Vec<String>,
    ) -> Result<Arc<Texture>, String> {
        let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if let Some(done) = self.loaded.get(&key) {
            return done.clone();
        }
        let result = read_texture(path, warnings).map(Arc::new);
        self.loaded.insert(key, result.clone());
        result
    }
}

/// Decodes `path` into a [`Texture`].
fn read_texture(path: &Path, warnings: &mut Vec<String>) -> Result<Texture, String> {
    let shown = path.display();
    let reader = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open texture {shown}: {e}"))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read texture {shown}: {e}"))?;
    let decoded = reader
        .decode()
        .map_err(|e| format!("cannot decode texture {shown}: {e}"))?;
    let name = path
        .file_name()
        .map_or_else(|| shown.to_string(), |f| f.to_string_lossy().into_owned());
    Texture::from_image(&name, &shown.to_string(), &decoded, warnings)
}

impl Texture {
    /// A texture from a decoded image (any pixel format, taken to RGBA8), called `name`;
    /// `warnings` gets one line, naming the image as `shown`, when it had to be downscaled.
    pub(crate) fn from_image(
        name: &str,
        shown: &str,
        decoded: &image::DynamicImage,
        warnings: &mut Vec<String>,
    ) -> Result<Texture, String> {
        let rgba = decoded.to_rgba8();
        let (w, h) = rgba.dimensions();
        let texels: Vec<[u8; 4]> = rgba.pixels().map(|p| p.0).collect();
        let (texture, halved) = Texture::from_rgba(name, w, h, texels)?;
        if halved > 0 {
            let (nw, nh) = texture.size();
            warnings.push(format!(
                "texture {shown} is {w} x {h}, larger than the {MAX_TEXTURE_SIZE} texels a side the renderer accepts: downscaled to {nw} x {nh}"
            ));
        }
        Ok(texture)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pyramid_of_odd_sides_averages_every_texel() {
        // 3 x 1: one texel of level 1 covers all three.
        let (t, _) = Texture::from_rgba(
            "t",
            3,
            1,
            vec![[0, 0, 0, 255], [90, 0, 0, 255], [180, 0, 0, 255]],
        )
        .unwrap();
        assert_eq!(t.levels.len(), 2);
        assert_eq!(t.levels[1].texels, vec![[90, 0, 0, 255]]);
        // 5 x 5: levels 2 x 2, then 1 x 1.
        let (t, _) = Texture::from_rgba("t", 5, 5, vec![[10, 20, 30, 40]; 25]).unwrap();
        assert_eq!(t.levels.len(), 3);
        assert!(t
            .levels
            .iter()
            .all(|l| l.texels.iter().all(|&x| x == [10, 20, 30, 40])));
    }

    #[test]
    fn malformed_textures_are_refused() {
        let (good, _) = Texture::from_rgba("t", 5, 3, vec![[1; 4]; 15]).unwrap();
        assert!(good.check().is_ok());
        let mut bad = good.clone();
        bad.levels[1].width = 3;
        assert!(bad.check().unwrap_err().contains("level 1"));
        let mut bad = good.clone();
        bad.levels[0].texels.pop();
        assert!(bad.check().is_err());
        let mut bad = good;
        bad.levels.clear();
        assert!(bad.check().is_err());
    }

    #[test]
    fn large_textures_are_downscaled() {
        let side = MAX_TEXTURE_SIZE * 4 + 3;
        let (t, halved) = Texture::from_rgba("big", side, 1, vec![[7; 4]; side as usize]).unwrap();
        assert_eq!(halved, 2);
        assert!(t.size().0 <= MAX_TEXTURE_SIZE);
    }

    #[test]
    fn files_are_read_once_and_errors_are_clear() {
        let dir = std::env::temp_dir().join(format!("fiatlux-tex-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("a.png");
        image::RgbaImage::from_pixel(4, 2, image::Rgba([1, 2, 3, 4]))
            .save(&png)
            .unwrap();
        let tga = dir.join("b.tga");
        image::RgbImage::from_pixel(3, 3, image::Rgb([9, 8, 7]))
            .save(&tga)
            .unwrap();
        let bmp = dir.join("c.bmp");
        image::RgbImage::from_pixel(2, 2, image::Rgb([5, 5, 5]))
            .save(&bmp)
            .unwrap();
        let jpg = dir.join("d.jpg");
        image::RgbImage::from_pixel(8, 8, image::Rgb([200, 100, 50]))
            .save(&jpg)
            .unwrap();
        let corrupt = dir.join("e.png");
        std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let mut cache = TextureCache::new();
        let mut warnings = Vec::new();
        let a = cache.load(&png, &mut warnings).unwrap();
        let again = cache
            .load(&dir.join(".").join("a.png"), &mut warnings)
            .unwrap();
        assert!(Arc::ptr_eq(&a, &again));
        assert_eq!(a.levels[0].texels[0], [1, 2, 3, 4]);
        assert_eq!(
            cache.load(&tga, &mut warnings).unwrap().levels[0].texels[4],
            [9, 8, 7, 255]
        );
        assert_eq!(cache.load(&bmp, &mut warnings).unwrap().size(), (2, 2));
        let j = cache.load(&jpg, &mut warnings).unwrap();
        assert!(j.levels[0].texels[0][0].abs_diff(200) < 4);
        let e = cache.load(&corrupt, &mut warnings).unwrap_err();
        assert!(e.contains("e.png") && e.contains("decode"), "{e}");
        let e = cache
            .load(&dir.join("missing.png"), &mut warnings)
            .unwrap_err();
        assert!(e.contains("missing.png"), "{e}");
        assert!(warnings.is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }
}
