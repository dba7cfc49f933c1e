//! The OBJ + MTL loader (`scene::obj::load_obj`): its corpus, its contract and how its mutants
//! are loaded.

use crate::worker::Verdict;
use crate::{check_error, fuzz, Case, Kind};
use fiatlux::scene::mesh::NormalKind;
use fiatlux::scene::obj::{LoadOptions, ObjModel};
use fiatlux::scene::procedural::SplitMix64;
use std::path::Path;

/// The MTL library the OBJ corpus refers to: every property the loader maps (Ka, Kd, Ks, Ns,
/// the texture maps with their options, naming a good, a corrupt and a missing image), the
/// one-value grey form, and some it only warns about.
const MTL: &str = "\
# materials for the fuzz corpus
newmtl red
Ka 0.1 0 0
Kd 0.9 0.1 0.1
Ks 0.5 0.5 0.5
Ns 32
map_Ka tex.png
map_Bump -bm nan tex.png
map_Kn -t 1 1 1 -imfchan r tex.png
Tr 0

newmtl blue
Ka 0 0 0.1
Kd 0.1 0.1 0.9 # trailing comment
Ks 1 1 1
Ns 200
d 0.5
illum 2
map_Kd -s 2 2 -o 0.5 0.5 -clamp on tex.png
bump -bm 0.3 tex.png
map_Ks -blendu off -mm 0 1 tex.png
norm bad.png
map_Ns missing.png
map_d tex.png

newmtl grey
Kd 0.5
";

/// A second library, for `mtllib` lines naming two files.
const MTL2: &str = "newmtl green\nKa 0 0.1 0\nKd 0.1 0.9 0.1\nKs 0 0 0\nNs 1\n";

/// Valid OBJ files covering the syntax the loader handles: v/vt/vn/f with every index form,
/// negative (relative) indices, quads, n-gons, objects and groups, materials, comments,
/// vertex colours and w, ignored elements, CRLF, a byte-order mark and a missing final line
/// break.
const OBJS: [&str; 9] = [
    // A triangle with texture coordinates and one shared normal.
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n",
    // A quad given with negative indices, followed by more vertices and relative faces.
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf -3 -2 -1\nf 1 -3 -1\n",
    // N-gons (pentagon, hexagon), v//vn corners, objects, groups and smoothing groups.
    "# n-gons\no pentagon\nv 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.8 0\nv -0.5 1 0\nvn 0 0 1\n\
     s 1\nf 1//1 2//1 3//1 4//1 5//1\no hexagon\ng ring\nv 3 0 0\nv 4 0 0\nv 4.5 0.8 0\n\
     v 4 1.6 0\nv 3 1.6 0\nv 2.5 0.8 0\ns off\nf 6 7 8 9 10 11\n",
    // A cube of quads with two materials from the MTL library.
    "mtllib m.mtl\no cube\nv -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\n\
     v -1 1 1\nv 1 1 1\nvn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0\nvn 0 0 1\nvn 0 0 -1\n\
     usemtl red\nf 2//1 4//1 8//1 6//1\nf 1//2 5//2 7//2 3//2\nf 3//3 7//3 8//3 4//3\n\
     usemtl blue\nf 1//4 2//4 6//4 5//4\nf 5//5 6//5 8//5 7//5\nusemtl grey\nf 1//6 3//6 4//6 2//6\n",
    // Vertex colours, w, a point, a polyline, a short face and an unknown material, CRLF.
    "mtllib m.mtl\r\nv 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 0 1 0 0 0 1\r\nv 1 1 0 2\r\n\
     p 1\r\nl 1 2 3\r\nf 1 2\r\nusemtl nosuch\r\nf 1 2 3\r\nf 2 4 3\r\n",
    // A byte-order mark, leading blanks, tabs, a comment after a face, no final line break.
    "\u{feff}  v 0 0 0\n\tv 1 0 0\nv 0 1 0 # third\nvt 0.5 0.5\n  f 1/1 2/1 3/1 # tex only\nf 3 2 1",
    // Two libraries on one mtllib line, materials switching inside one object.
    "mtllib m.mtl m2.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nusemtl green\n\
     f 1 2 3\nusemtl red\nf 1 3 4\nusemtl green\nf 1 4 5\n",
    // Texture coordinates in every form: `vt u`, `vt u v w`, relative indices, a position
    // with two texture coordinates, a face without them, under textured materials.
    "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0\nvt 1 0 0\nvt 1 1\nvt 0.25 0.75\n\
     usemtl blue\nf 1/1 2/2 3/3\nf 1/-1 3/-2 4/-4\nusemtl red\nf 1/2 2/3 4/4\nusemtl grey\nf 2 3 4\n",
    // Normals that need repairing (zero, unnormalised), a missing library, vn before v.
    "mtllib missing.mtl\nvn 0 0 0\nvn 0 0 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\n\
     f 1//1 2//2 3//2\nf 2//2 4//1 3//2\n",
];

/// The OBJ corpus, each file with both MTL libraries beside it.
pub fn corpus() -> Vec<Case> {
    OBJS.iter()
        .map(|obj| Case {
            files: vec![
                ("model.obj", obj.as_bytes().to_vec()),
                ("m.mtl", MTL.as_bytes().to_vec()),
                ("m2.mtl", MTL2.as_bytes().to_vec()),
                ("tex.png", texture_png()),
                ("bad.png", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR broken".to_vec()),
            ],
        })
        .collect()
}

/// A small odd-sized PNG for the texture maps (mutants corrupt it too); the glTF corpus
/// uses it as well.
pub fn texture_png() -> Vec<u8> {
    let img = image::RgbaImage::from_fn(5, 3, |x, y| {
        image::Rgba([x as u8 * 50, y as u8 * 80, 128, 255])
    });
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)
        .expect("encode the corpus texture");
    bytes.into_inner()
}

/// Checks what `load_obj` returned for `path`: every mesh valid (the loader promises it), its
/// material index in range, the materials usable in a scene (`Scene::validate` rejects
/// non-finite coefficients, and `Scene::from_obj` passes them on), warnings naming the file.
pub fn check(path: &Path, result: fiatlux::Result<ObjModel>) -> Verdict {
    let model = match result {
        Ok(model) => model,
        Err(e) => return check_error(&e, |p| p == path),
    };
    if model.meshes.is_empty() {
        return Verdict::Violation("Ok without meshes".into());
    }
    for (i, (mesh, material)) in model.meshes.iter().enumerate() {
        if let Err(e) = mesh.validate() {
            return Verdict::Violation(format!("mesh {i} fails validate: {e}"));
        }
        if material.is_some_and(|m| m >= model.materials.len()) {
            return Verdict::Violation(format!(
                "mesh {i} uses material {material:?} of {}",
                model.materials.len()
            ));
        }
    }
    for m in &model.materials {
        let finite = m.ambient.is_finite()
            && m.diffuse.is_finite()
            && m.specular.is_finite()
            && m.shininess.is_finite()
            && m.shininess >= 0.0;
        if !finite {
            return Verdict::Violation(format!("material with unusable coefficients: {m:?}"));
        }
        for map in m.maps.maps.iter().flatten() {
            let usable = map.scale.is_finite()
                && map.offset.is_finite()
                && map.strength.is_finite()
                && !map.texture.levels.is_empty()
                && map.texture.levels.iter().all(|l| {
                    l.width >= 1 && l.height >= 1 && l.texels.len() == (l.width * l.height) as usize
                });
            if !usable {
                return Verdict::Violation(format!("material `{}` with an unusable map", m.name));
            }
        }
    }
    let prefix = format!("{}: ", path.display());
    if let Some(w) = model.warnings.iter().find(|w| !w.starts_with(&prefix)) {
        return Verdict::Violation(format!("warning does not name the file: {w:?}"));
    }
    Verdict::Loaded
}

/// How an OBJ mutant is loaded: mostly with the default options (what `load_obj` and scene
/// files without "normals" do), sometimes with normals recomputed, including crease angles
/// out of range and NaN, which `Mesh::compute_normals` documents as clamped.
pub fn options(rng: &mut SplitMix64) -> Option<LoadOptions> {
    let normals = match rng.below(12) {
        0 => NormalKind::Average,
        1 => NormalKind::AreaWeighted,
        2 => NormalKind::AngleWeighted,
        3 => NormalKind::Crease {
            degrees: *rng.pick(&[0.0, 30.0, 180.0, -10.0, 1e9, f32::NAN, f32::INFINITY]),
        },
        _ => return None,
    };
    Some(LoadOptions {
        normals: Some(normals),
        ..Default::default()
    })
}

#[test]
fn fuzz_obj_loader() {
    fuzz(Kind::Obj);
}
