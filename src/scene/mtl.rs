//! MTL material libraries of an OBJ file: reading and checking them for tobj, the warnings
//! about missing files, bad values and unsupported properties, and the conversion of their
//! materials to Phong [`Material`]s.

use super::asset_path;
use super::mtl_maps::{map_kind, parse_map};
use super::obj::BumpReading;
use super::obj_scan::{decode_text, parse_num};
use super::texture::{MapKind, MaterialMaps, Texture, TextureCache, TextureMap, Wrap};
use super::{Cutout, Material};
use glam::Vec3;
use std::cell::{Cell, RefCell};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The MTL loader handed to tobj: reads each library relative to the OBJ file, reports
/// problems as warnings and gives tobj a checked copy of the text.
pub(super) struct MtlLibraries {
    pub(super) dir: PathBuf,
    pub(super) warnings: RefCell<Vec<String>>,
    /// Property names already warned about, so each is reported once per OBJ file.
    pub(super) reported: RefCell<HashSet<String>>,
    pub(super) failed: Cell<bool>,
    /// Textures read so far: each file once, shared between materials.
    pub(super) textures: RefCell<TextureCache>,
    /// The maps of each material, by name.
    pub(super) maps: RefCell<HashMap<String, MaterialMaps>>,
    /// The constant alpha (`d`, or 1 - `Tr`) of each material that states one, by name, with
    /// the statement (`file line n: `d 0.5``) for a warning.
    pub(super) dissolve: RefCell<HashMap<String, (f32, String)>>,
    /// How `bump` / `map_Bump` images are read.
    pub(super) bump: BumpReading,
}

impl MtlLibraries {
    pub(super) fn load(&self, name: &Path) -> tobj::MTLLoadResult {
        // As written, or as another system's archive wrote it (asset_path).
        let text = name.to_string_lossy();
        let mut found = vec![asset_path::find(&self.dir, &text)];
        let full = found[0].0.clone();
        // `mtllib a.mtl b.mtl` names several files; tobj passes them on as one name.
        if !full.exists() {
            let parts: Vec<(PathBuf, Option<String>)> = text
                .split_whitespace()
                .map(|p| asset_path::find(&self.dir, p))
                .collect();
            if parts.len() > 1 && parts.iter().any(|(p, _)| p.exists()) {
                found = parts;
            }
        }
        let mut files = Vec::new();
        for (file, note) in found {
            if let Some(note) = note {
                self.warnings.borrow_mut().push(format!("`mtllib`: {note}"));
            }
            files.push(file);
        }
        // Checked texts of several files concatenate into one library.
        let mut text = String::new();
        let mut any = false;
        for file in &files {
            if let Some(checked) = self.read_checked(file) {
                text.push_str(&checked);
                any = true;
            }
        }
        if !any {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let mut reader = text.as_bytes();
        tobj::load_mtl_buf(&mut reader).inspect_err(|e| {
            self.warn(&full, &format!("parse error: {e}"));
        })
    }

    fn warn(&self, path: &Path, message: &str) {
        self.failed.set(true);
        self.warnings.borrow_mut().push(format!(
            "material library {}: {message}; its materials are replaced by the default",
            path.display()
        ));
    }

    /// The checked text of one MTL file, or `None` (with a warning) if it cannot be used.
    fn read_checked(&self, path: &Path) -> Option<String> {
        let bytes = std::fs::read(path)
            .map_err(|e| self.warn(path, &format!("cannot read it ({e})")))
            .ok()?;
        let text = decode_text(&bytes, "MTL")
            .map_err(|e| self.warn(path, &e))
            .ok()?;
        Some(self.check_mtl(text, path))
    }

    /// Keeps the lines tobj needs (newmtl, Ka, Kd, Ks, Ns) in a form it parses; reads the
    /// texture maps (relative to the MTL file) into `maps` (`map_d` as a cut-out's alpha map)
    /// and the constant alphas (`d`, `Tr`) into `dissolve`; warns about bad values, missing or
    /// unreadable textures and unsupported map options with file and line, and, once per name,
    /// about properties the renderer does not support.
    fn check_mtl(&self, text: &str, path: &Path) -> String {
        let mut out = String::with_capacity(text.len());
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut current: Option<String> = None;
        for (i, line) in text.lines().enumerate() {
            let number = i + 1;
            let data = line.split('#').next().unwrap_or("").trim();
            let mut words = data.split_whitespace();
            let Some(key) = words.next() else {
                out.push('\n');
                continue;
            };
            let values: Vec<&str> = words.collect();
            let bad = |what: &str| {
                self.warnings
                    .borrow_mut()
                    .push(format!("{file} line {number}: {what}; the default is used"));
            };
            match key {
                "newmtl" => {
                    let name = data["newmtl".len()..].trim();
                    if name.is_empty() {
                        bad("`newmtl` without a name");
                        out.push_str("newmtl (unnamed)");
                        current = Some("(unnamed)".to_string());
                    } else {
                        let _ = write!(out, "newmtl {name}");
                        current = Some(name.to_string());
                    }
                }
                "Ka" | "Kd" | "Ks" => {
                    let v: Vec<f32> = values.iter().map_while(|s| parse_num(s)).collect();
                    let rgb = match v.len() {
                        // "Kd r" means grey, as in the MTL specification.
                        1 => Some([v[0]; 3]),
                        n if n >= 3 => Some([v[0], v[1], v[2]]),
                        _ => None,
                    };
                    match rgb.filter(|c| c.iter().all(|x| x.is_finite())) {
                        Some([r, g, b]) => {
                            let _ = write!(out, "{key} {r} {g} {b}");
                        }
                        None => bad(&format!("`{data}` is not a finite RGB colour")),
                    }
                }
                "Ns" => match values.first().and_then(|s| parse_num(s)) {
                    Some(n) if n.is_finite() && n >= 0.0 => {
                        let _ = write!(out, "Ns {n}");
                    }
                    _ => bad(&format!("`{data}` is not a finite exponent >= 0")),
                },
                "d" | "Tr" => {
                    // Not passed on (tobj would only store it); kept for a `map_d` cut-out.
                    match (values.first().and_then(|s| parse_num(s)), &current) {
                        (Some(v), Some(material)) if (0.0..=1.0).contains(&v) => {
                            let alpha = if key == "Tr" { 1.0 - v } else { v };
                            let statement = format!("{file} line {number}: `{data}`");
                            self.dissolve
                                .borrow_mut()
                                .insert(material.clone(), (alpha, statement));
                        }
                        _ => bad(&format!(
                            "`{data}` is not an alpha in [0, 1] after a `newmtl`"
                        )),
                    }
                }
                _ if map_kind(key).is_some() => {
                    let kind = map_kind(key).expect("matched");
                    let Some(material) = current.clone() else {
                        bad(&format!("`{key}` before any `newmtl`"));
                        out.push('\n');
                        continue;
                    };
                    match parse_map(&values) {
                        Err(e) => {
                            self.warnings.borrow_mut().push(format!(
                                "{file} line {number}: `{key}`: {e}; material `{material}` keeps its colour"
                            ));
                        }
                        Ok(statement) => {
                            for option in &statement.unsupported {
                                self.warnings.borrow_mut().push(format!(
                                    "{file} line {number}: option `{option}` of `{key}` is not supported and is ignored"
                                ));
                            }
                            let mut warnings = Vec::new();
                            let (path, note) = asset_path::find(&dir, &statement.file);
                            warnings.extend(note);
                            let loaded = self.textures.borrow_mut().load(&path, &mut warnings);
                            for w in warnings {
                                self.warnings
                                    .borrow_mut()
                                    .push(format!("{file} line {number}: {w}"));
                            }
                            match loaded {
                                Err(e) => self.warnings.borrow_mut().push(format!(
                                    "{file} line {number}: `{key}`: {e}; material `{material}` keeps its colour"
                                )),
                                Ok(texture) => {
                                    let mean = texture.mean_rgb();
                                    let kind = if kind == MapKind::Bump
                                        && self.bump.is_normal_map(mean)
                                    {
                                        // A reading forced by the caller needs no warning.
                                        if self.bump == BumpReading::Auto {
                                            self.warnings.borrow_mut().push(format!(
                                                "{file} line {number}: `{key} {}` looks like a tangent-space normal map (mean colour {:.2} {:.2} {:.2}); it is used as one",
                                                statement.file, mean[0], mean[1], mean[2]
                                            ));
                                        }
                                        MapKind::Normal
                                    } else {
                                        kind
                                    };
                                    let texture = if kind == MapKind::Alpha {
                                        Texture::as_alpha_mask(&texture)
                                    } else {
                                        texture
                                    };
                                    let map = TextureMap {
                                        scale: statement.scale,
                                        offset: statement.offset,
                                        wrap: Wrap::both(statement.clamp),
                                        strength: statement.strength,
                                        ..TextureMap::new(texture)
                                    };
                                    self.maps
                                        .borrow_mut()
                                        .entry(material)
                                        .or_default()
                                        .set(kind, Some(map));
                                }
                            }
                        }
                    }
                }
                _ => {
                    // Not passed on: tobj would only store it (or fail on its value).
                    if self.reported.borrow_mut().insert(key.to_string()) {
                        self.warnings.borrow_mut().push(format!(
                            "{file} line {number}: MTL property `{key}` is not supported and is ignored"
                        ));
                    }
                }
            }
            out.push('\n');
        }
        out
    }
}

/// The material `m` with the maps its MTL statements gave it (`maps`, by material name) and
/// its constant alpha (`dissolve`): with a `map_d`, a cut-out at 0.5 of the map's alpha times
/// `d`.  A constant `d` below 1 without `map_d` is not read (the second value is the warning
/// saying so): as a cut-out it would remove the whole material, and `d 0` is a common
/// exporter's mistake.
pub(super) fn convert_material(
    m: &tobj::Material,
    maps: &HashMap<String, MaterialMaps>,
    dissolve: &HashMap<String, (f32, String)>,
) -> (Material, Option<String>) {
    let d = Material::default();
    let maps = maps.get(&m.name).cloned().unwrap_or_default();
    let stated = dissolve.get(&m.name);
    let alpha = stated.map(|s| s.0);
    let masked = maps.get(MapKind::Alpha).is_some();
    let ignored = stated.filter(|s| s.0 < 1.0 && !masked).map(|(_, statement)| {
        format!(
            "{statement}: constant transparency without `map_d` is not supported; material `{}` stays opaque",
            m.name
        )
    });
    let material = Material {
        cutout: masked.then(|| Cutout {
            alpha: alpha.unwrap_or(1.0),
            cutoff: 0.5,
        }),
        maps,
        name: m.name.clone(),
        ambient: m.ambient.map_or(d.ambient, Vec3::from),
        diffuse: m.diffuse.map_or(d.diffuse, Vec3::from),
        specular: m.specular.map_or(d.specular, Vec3::from),
        shininess: m.shininess.unwrap_or(d.shininess),
        ..d
    };
    (material, ignored)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::obj::load_obj;
    use crate::scene::obj::test_files::{load_text, TempDir, QUAD};

    #[test]
    fn materials_map_to_phong_coefficients() {
        let dir = TempDir::new("mtl");
        dir.write(
            "m.mtl",
            "newmtl red\nKa 0.1 0 0\nKd 0.9 0 0 # comment\nKs 0.5 0.5 0.5\nNs 20\n\
             newmtl grey\nKd 0.5\nnewmtl broken\nKa 1 2\nNs -1\n",
        );
        let obj = format!("mtllib m.mtl\n{QUAD}usemtl red\nf 1 2 3\nusemtl grey\nf 1 3 4\nusemtl broken\nf 2 3 4\n");
        let model = load_obj(&dir.write("m.obj", obj)).unwrap();
        assert_eq!(model.materials.len(), 3);
        let red = &model.materials[0];
        assert_eq!(red.name, "red");
        assert_eq!(red.ambient, Vec3::new(0.1, 0.0, 0.0));
        assert_eq!(red.diffuse, Vec3::new(0.9, 0.0, 0.0));
        assert_eq!(red.specular, Vec3::splat(0.5));
        assert_eq!(red.shininess, 20.0);
        let d = Material::default();
        let grey = &model.materials[1];
        assert_eq!(grey.diffuse, Vec3::splat(0.5));
        assert_eq!(
            (grey.ambient, grey.specular, grey.shininess),
            (d.ambient, d.specular, d.shininess)
        );
        let broken = &model.materials[2];
        assert_eq!((broken.ambient, broken.shininess), (d.ambient, d.shininess));
        assert_eq!(model.warnings.len(), 2, "{:?}", model.warnings);
        assert!(
            model.warnings[0].contains("m.mtl line 9"),
            "{:?}",
            model.warnings
        );
        let used: Vec<Option<usize>> = model.meshes.iter().map(|(_, m)| *m).collect();
        assert_eq!(used, vec![Some(0), Some(1), Some(2)]);
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let model = load_text(&format!("mtllib nowhere.mtl\n{QUAD}usemtl red\nf 1 2 3\n")).unwrap();
        assert_eq!(model.triangle_count(), 1);
        assert!(model.materials.is_empty());
        assert_eq!(model.meshes[0].1, None);
        assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
        assert!(
            model.warnings[0].contains("nowhere.mtl"),
            "{:?}",
            model.warnings
        );

        // A binary MTL file is a warning too.
        let dir = TempDir::new("binmtl");
        dir.write("b.mtl", b"newmtl x\n\x00\x01\x02");
        let model =
            load_obj(&dir.write("b.obj", format!("mtllib b.mtl\n{QUAD}f 1 2 3\n"))).unwrap();
        assert!(model.warnings[0].contains("b.mtl") && model.warnings[0].contains("not a text"));

        // An existing library with an unknown material name.
        let dir = TempDir::new("unknown");
        dir.write("u.mtl", "newmtl blue\nKd 0 0 1\n");
        let model = load_obj(&dir.write(
            "u.obj",
            format!("mtllib u.mtl\n{QUAD}usemtl red\nf 1 2 3\n"),
        ))
        .unwrap();
        assert_eq!(model.meshes[0].1, None);
        assert!(
            model
                .warnings
                .iter()
                .any(|w| w.contains("line 6") && w.contains("red")),
            "{:?}",
            model.warnings
        );
    }

    #[test]
    fn unsupported_mtl_properties_warn_once_each() {
        let dir = TempDir::new("unsupported");
        dir.write(
            "p.mtl",
            "newmtl a\nKd 1 1 1\nd 0.5\nillum 2\nmap_Kd a b.png\n\nnewmtl b\nd 0.25\nNi 1.5\nillum 1\ncrazy_unknown stuff\n",
        );
        let model =
            load_obj(&dir.write("p.obj", format!("mtllib p.mtl\n{QUAD}usemtl b\nf 1 2 3\n")))
                .unwrap();
        assert_eq!(model.materials.len(), 2);
        assert_eq!(model.meshes[0].1, Some(1));
        let mut names: Vec<&str> = model
            .warnings
            .iter()
            .map(|w| w.split('`').nth(1).unwrap_or(w))
            .collect();
        names.sort();
        assert_eq!(
            names,
            vec!["Ni", "crazy_unknown", "d 0.25", "d 0.5", "illum", "map_Kd"],
            "{:?}",
            model.warnings
        );
        assert!(model
            .warnings
            .iter()
            .any(|w| w.contains("p.mtl line 3") && w.contains("`d 0.5`")));
    }

    /// Archives made on other systems: an MTL library and maps named in another letter case,
    /// with backslashes or with an extension of which only a PNG ships, a normal map under
    /// `map_Bump`, and a `usemtl` before the first group.  Every map loads, with one warning
    /// naming each file used and one for the normal map, and none for the empty object.
    #[test]
    fn packs_from_other_systems_load_every_map() {
        use crate::scene::obj::{load_obj_with, BumpReading, LoadOptions};
        use crate::scene::MapKind;
        let dir = TempDir::new("wild");
        std::fs::create_dir_all(dir.0.join("Tex")).unwrap();
        // 4 x 4 texels of one colour, as PNG whatever the file's extension.
        let solid = |name: &str, rgb: [u8; 3]| {
            image::RgbImage::from_pixel(4, 4, image::Rgb(rgb))
                .save_with_format(dir.0.join(name), image::ImageFormat::Png)
                .unwrap();
        };
        solid("Tex/prozor1.JPG", [200, 100, 50]);
        solid("Tex/wood.png", [200, 100, 50]);
        solid("Tex/flat_n.png", [128, 128, 255]);
        solid("Tex/height.png", [90, 90, 90]);
        dir.write(
            "pack.mtl",
            "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd TEX\\PROZOR1.JPG\nmap_Bump Tex\\flat_n.tga\n\
             newmtl b\nmap_Kd tex/wood.tga\nbump Tex/height.png\n",
        );
        let obj = "mtllib Pack.MTL\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n\
                   usemtl a\ng quad\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 2/2 3/3\n";
        let path = dir.write("pack.obj", obj);
        let model = load_obj_with(&path, &LoadOptions::default()).unwrap();
        let w = model.warnings.join("\n");
        assert!(!w.contains("no faces"), "{w}");
        assert!(!w.contains("keeps its colour"), "a map was lost: {w}");
        assert!(w.contains("`Pack.MTL` not found; using `pack.mtl`"), "{w}");
        assert!(
            w.contains("using `Tex/prozor1.JPG`, in another letter case"),
            "{w}"
        );
        assert!(
            w.contains("using `Tex/flat_n.png`, with another extension"),
            "{w}"
        );
        assert!(w.contains("using `Tex/wood.png`"), "{w}");
        assert_eq!(w.matches("normal map").count(), 1, "{w}");
        assert_eq!(model.warnings.len(), 5, "{w}");
        let (a, b) = (&model.materials[0], &model.materials[1]);
        assert!(a.maps.get(MapKind::Diffuse).is_some());
        assert!(a.maps.get(MapKind::Normal).is_some() && a.maps.get(MapKind::Bump).is_none());
        assert!(b.maps.get(MapKind::Diffuse).is_some() && b.maps.get(MapKind::Bump).is_some());
        // Read as the MTL specification says, `map_Bump` is a height map whatever it holds.
        let height = LoadOptions {
            bump: BumpReading::Height,
            ..Default::default()
        };
        let model = load_obj_with(&path, &height).unwrap();
        let a = &model.materials[0];
        assert!(a.maps.get(MapKind::Bump).is_some() && a.maps.get(MapKind::Normal).is_none());
        assert!(!model.warnings.join("\n").contains("normal map"));
        let normal = LoadOptions {
            bump: BumpReading::Normal,
            ..Default::default()
        };
        let b = &load_obj_with(&path, &normal).unwrap().materials[1];
        assert!(b.maps.get(MapKind::Normal).is_some() && b.maps.get(MapKind::Bump).is_none());
    }

    #[test]
    fn texture_maps_are_read_shared_and_checked() {
        use crate::scene::MapKind;
        let dir = TempDir::new("maps");
        image::RgbaImage::from_pixel(6, 3, image::Rgba([200, 100, 50, 255]))
            .save(dir.0.join("wood.png"))
            .unwrap();
        image::RgbImage::from_pixel(4, 4, image::Rgb([128, 128, 255]))
            .save(dir.0.join("n.tga"))
            .unwrap();
        dir.write(
            "t.mtl",
            "newmtl a\nmap_Kd -s 2 3 -o 0.5 0 -clamp on wood.png\nbump -bm 0.5 wood.png\nnorm n.tga\nd 0\n\
             newmtl b\nmap_Kd wood.png\nmap_Ks -blendu off missing.png\nmap_d wood.png\n",
        );
        // Position 1 has two texture coordinates: it is split.
        let obj = "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\n\
                   usemtl a\nf 1/1 2/2 3/3\nf 1/4 3/3 4/1\nusemtl b\nf 1/1 2/2 3/3\n";
        let model = load_obj(&dir.write("t.obj", obj)).unwrap();
        let (a, b) = (&model.materials[0], &model.materials[1]);
        let kd = a.maps.get(MapKind::Diffuse).unwrap();
        assert_eq!(
            (kd.scale, kd.offset, kd.wrap),
            (
                glam::Vec2::new(2.0, 3.0),
                glam::Vec2::new(0.5, 0.0),
                Wrap::both(true)
            )
        );
        assert_eq!(a.maps.get(MapKind::Bump).unwrap().strength, 0.5);
        assert_eq!(a.maps.get(MapKind::Normal).unwrap().texture.size(), (4, 4));
        // One file, one texture, shared.
        assert!(std::sync::Arc::ptr_eq(
            &kd.texture,
            &b.maps.get(MapKind::Diffuse).unwrap().texture
        ));
        assert!(b.maps.get(MapKind::Specular).is_none());
        let w = model.warnings.join("\n");
        assert!(
            w.contains("t.mtl line 8")
                && w.contains("missing.png")
                && w.contains("keeps its colour"),
            "{w}"
        );
        assert!(w.contains("t.mtl line 8") && w.contains("`-blendu`"), "{w}");
        // `map_d` makes b a cut-out of the image's alpha (or grey level) at 0.5.
        assert!(b.maps.get(MapKind::Alpha).is_some(), "{w}");
        assert_eq!(b.cutout, Some(crate::scene::Cutout::at(0.5)));
        // An opaque image is a grey-level mask: its red channel is the alpha.
        let mask = &b.maps.get(MapKind::Alpha).unwrap().texture;
        assert_eq!(mask.levels[0].texels[0][3], 200);
        // a's `d 0` without `map_d` is not read, with one warning.
        assert_eq!(
            (w.matches("transparency").count(), a.cutout),
            (1, None),
            "{w}"
        );
        assert!(w.contains("t.mtl line 5"), "{w}");
        let mesh = &model.meshes[0].0;
        assert_eq!(mesh.uvs.len(), mesh.positions.len());
        assert_eq!(
            mesh.positions.len(),
            5,
            "position 1 is split for its two coordinates"
        );
        assert!(mesh.uvs.contains(&glam::Vec2::new(0.5, 0.5)));

        // A mesh without texture coordinates under a textured material: one warning.
        let obj = format!("mtllib t.mtl\n{QUAD}usemtl b\nf 1 2 3\n");
        let model = load_obj(&dir.write("n.obj", obj)).unwrap();
        assert!(model.meshes[0].0.uvs.is_empty());
        assert_eq!(
            model
                .warnings
                .iter()
                .filter(|w| w.contains("no texture coordinates"))
                .count(),
            1,
            "{:?}",
            model.warnings
        );
    }
}
