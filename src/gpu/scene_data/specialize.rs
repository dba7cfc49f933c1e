//! The specialization key: which light kinds, terms and shading models a scene uses, so that
//! the lighting stages compile out the rest (`SPEC_*`, [`crate::gpu::Skips::specialization`]).

use crate::abi::*;
use crate::gpu::pipeline::SpecKey;
use crate::scene::{Light, Scene, Shading, ShadowSettings, TextureFilter};

/// The specialization key of `scene`: which light kinds, terms and models it uses; with
/// `depth_only`, of a shadow map's passes (no lights, wireframe, samples or shadows).
pub(crate) fn spec_key(scene: &Scene, depth_only: bool) -> SpecKey {
    let textured = crate::gpu::textures::scene_textured(scene);
    let no_lights: &[Light] = &[];
    let scene_lights = if depth_only {
        no_lights
    } else {
        &scene.lights[..]
    };
    let default_shadows = ShadowSettings::default();
    let shadows = if depth_only {
        &default_shadows
    } else {
        &scene.shadows
    };
    let lights = |f: fn(&Light) -> bool| scene_lights.iter().any(f);
    let materials = |f: &dyn Fn(&crate::scene::Material) -> bool| scene.materials.iter().any(f);
    let bits = [
        (SPEC_POINT, lights(|l| matches!(l, Light::Point { .. }))),
        (SPEC_SPOT, lights(|l| matches!(l, Light::Spot { .. }))),
        (
            SPEC_DIRECTIONAL,
            lights(|l| matches!(l, Light::Directional { .. })),
        ),
        (
            SPEC_SPECULAR,
            materials(&|m| m.specular != glam::Vec3::ZERO && m.shading != Shading::Pbr),
        ),
        (
            SPEC_ATTENUATION,
            lights(|l| match l {
                Light::Point {
                    attenuation, range, ..
                }
                | Light::Spot {
                    attenuation, range, ..
                } => *attenuation != glam::Vec3::X || range.is_some(),
                Light::Directional { .. } => false,
            }),
        ),
        (SPEC_FLAT, materials(&|m| m.shading == Shading::Flat)),
        (SPEC_GOURAUD, materials(&|m| m.shading == Shading::Gouraud)),
        (SPEC_PHONG, materials(&|m| m.shading.per_pixel())),
        (
            SPEC_TOON,
            materials(&|m| matches!(m.shading, Shading::Toon { .. })),
        ),
        (SPEC_WIRE, !depth_only && scene.wireframe.is_some()),
        (
            SPEC_BLINN,
            materials(&|m| m.blinn && m.shading != Shading::Pbr),
        ),
        (SPEC_PBR, materials(&|m| m.shading == Shading::Pbr)),
        (SPEC_TEXTURES, crate::gpu::textures::scene_textured(scene)),
        (
            SPEC_FILTER_NEAREST,
            textured && scene.texture_filter == TextureFilter::Nearest,
        ),
        (
            SPEC_FILTER_BILINEAR,
            textured && scene.texture_filter == TextureFilter::Bilinear,
        ),
        (
            SPEC_FILTER_TRILINEAR,
            textured && scene.texture_filter == TextureFilter::Trilinear,
        ),
        (
            SPEC_FILTER_ANISOTROPIC,
            textured && scene.texture_filter == TextureFilter::Anisotropic,
        ),
        (
            SPEC_LIGHTS_SSBO,
            scene_lights.len() > MAX_UBO_LIGHTS as usize,
        ),
        (SPEC_OBJECTS_VARY, scene.objects.len() != 1),
        (SPEC_MULTISAMPLE, !depth_only && scene.antialias.samples > 1),
        (SPEC_SHADOWS, !depth_only && scene.shadows.any(scene)),
        (SPEC_SHADOW_PCF_R1, shadows.radius() & 1 != 0),
        (SPEC_SHADOW_PCF_R2, shadows.radius() & 2 != 0),
        (
            SPEC_ALPHA_TEST,
            scene.objects.iter().any(|o| {
                scene
                    .materials
                    .get(o.material)
                    .is_some_and(|m| crate::raster::material_alpha_threshold(m) > 0)
            }),
        ),
    ];
    // The alpha map is read by fill alone, under SPEC_ALPHA_TEST: shade's map constants stop
    // below it.
    let kinds = crate::gpu::textures::map_kinds_applied(scene) & ((1 << MAP_SHADED_KINDS) - 1);
    mask(bits.map(|(id, on)| (on, 1u64 << id))) | (kinds as u64) << SPEC_MAP_FIRST
}

// The map constants SPEC_MAP_FIRST + k of shade's maps end before the next constant.
const _: () = assert!(SPEC_MAP_FIRST + MAP_SHADED_KINDS == SPEC_MULTISAMPLE);
const _: () = assert!(MAP_ALPHA == MAP_SHADED_KINDS && MAP_KINDS == MAP_SHADED_KINDS + 1);

/// The material every object draws with (ObjectGpu.material, which names an untextured copy
/// where a material's maps do not apply), if there are objects and they all draw with one:
/// then shade reads it from the uniforms (SPEC_MATERIALS_VARY off).
pub(crate) fn one_material(objects: &[ObjectGpu]) -> Option<u32> {
    let first = objects.first()?.material;
    objects.iter().all(|o| o.material == first).then_some(first)
}

/// The union of the masks whose flag is set.
pub(crate) fn mask<T, const N: usize>(flags: [(bool, T); N]) -> T
where
    T: Copy + Default + std::ops::BitOr<Output = T>,
{
    flags
        .iter()
        .filter(|(on, _)| *on)
        .fold(T::default(), |bits, &(_, bit)| bits | bit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{procedural, Camera, Material};
    use glam::{Mat4, Vec3};

    #[test]
    fn spec_key_names_what_the_scene_uses() {
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        scene.materials[m].specular = Vec3::ZERO;
        scene
            .lights
            .push(Light::directional(Vec3::NEG_Y, Vec3::ONE));
        let key = spec_key(&scene, false);
        assert_ne!(key & (1 << SPEC_DIRECTIONAL), 0);
        assert_eq!(key & (1 << SPEC_POINT), 0);
        assert_eq!(key & (1 << SPEC_SPECULAR), 0);
        assert_eq!(key & (1 << SPEC_ATTENUATION), 0);
        assert_eq!(key & (1 << SPEC_LIGHTS_SSBO), 0);
        scene
            .lights
            .push(Light::point(Vec3::Y, Vec3::ONE, Vec3::new(1.0, 0.0, 0.1)));
        let key = spec_key(&scene, false);
        assert_ne!(key & (1 << SPEC_POINT), 0);
        assert_ne!(key & (1 << SPEC_ATTENUATION), 0);
        for _ in 0..MAX_UBO_LIGHTS {
            scene
                .lights
                .push(Light::directional(Vec3::NEG_Y, Vec3::ONE));
        }
        assert_ne!(spec_key(&scene, false) & (1 << SPEC_LIGHTS_SSBO), 0);
    }
}
