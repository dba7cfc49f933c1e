//! Degenerate input: non-finite and degenerate geometry, scene parameters that make no
//! picture, lights on the surface, extreme material coefficients.

use crate::common::{lit, two_sided, Both, Bounds, Screen};
use crate::{diff, gpu, say};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::gpu::GpuRenderer;
use fiatlux::scene::{procedural, Camera, Light, Material, Mesh, Scene};
use glam::{Mat4, Vec3};

/// What both renderers do with a scene: Ok(the compared renders) when it is valid, or
/// Err(message) when validation, the GPU and the reference all refuse it with that message.
fn render_or_refuse(
    gpu: &mut GpuRenderer,
    name: &str,
    s: &Scene,
    w: u32,
    h: u32,
) -> Result<Both, String> {
    match s.validate() {
        Ok(()) => Ok(diff(gpu, name, s, w, h, Bounds::USUAL)),
        Err(v) => {
            let g = gpu
                .render(s, w, h)
                .err()
                .unwrap_or_else(|| panic!("{name}: the GPU rendered a scene validate() refuses"));
            let c = fiatlux::reference::render(s, w, h)
                .err()
                .unwrap_or_else(|| {
                    panic!("{name}: the reference rendered a scene validate() refuses")
                });
            assert_eq!(g.to_string(), v.to_string(), "{name}");
            assert_eq!(c.to_string(), v.to_string(), "{name}");
            Err(v.to_string())
        }
    }
}

fn triangle_mesh() -> Mesh {
    Mesh::from_triangles(
        vec![
            Vec3::new(-1.0, -0.8, 0.0),
            Vec3::new(1.0, -0.7, 0.0),
            Vec3::new(0.1, 0.9, 0.0),
            Vec3::new(0.5, 0.5, 0.2),
        ],
        vec![[0, 1, 2], [1, 3, 2]],
    )
    .unwrap()
}

/// NaN, Inf and huge values in positions and normals, zero-length and non-unit normals.
#[test]
fn degenerate_non_finite_positions_and_normals() {
    let mut gpu = gpu();
    let (w, h) = (64, 48);
    type Edit = (&'static str, Box<dyn Fn(&mut Mesh)>);
    let mut edits: Vec<Edit> = vec![
        ("NaN position", Box::new(|m| m.positions[1].x = f32::NAN)),
        (
            "+Inf position",
            Box::new(|m| m.positions[2].y = f32::INFINITY),
        ),
        (
            "-Inf position",
            Box::new(|m| m.positions[0].z = f32::NEG_INFINITY),
        ),
        (
            "NaN normal",
            Box::new(|m| m.normals[1] = Vec3::new(f32::NAN, 0.0, 1.0)),
        ),
        (
            "Inf normal",
            Box::new(|m| m.normals[2] = Vec3::new(0.0, f32::INFINITY, 0.0)),
        ),
        (
            "zero-length normal",
            Box::new(|m| m.normals[0] = Vec3::ZERO),
        ),
        (
            "normal of length 2",
            Box::new(|m| m.normals[0] = Vec3::new(0.0, 0.0, 2.0)),
        ),
        ("index u32::MAX", Box::new(|m| m.triangles[1][2] = u32::MAX)),
        (
            "fewer normals than positions",
            Box::new(|m| {
                m.normals.pop();
            }),
        ),
    ];
    // Finite but overflowing in clip space: renderable, the triangles using it are dropped.
    edits.push((
        "position 3.4e38 (f32::MAX)",
        Box::new(|m| m.positions[3] = Vec3::splat(f32::MAX)),
    ));
    edits.push((
        "position 1e30",
        Box::new(|m| m.positions[3] = Vec3::new(1e30, -1e30, 0.0)),
    ));
    for (i, (name, edit)) in edits.iter().enumerate() {
        let mut mesh = triangle_mesh();
        edit(&mut mesh);
        let mesh_check = mesh.validate();
        let mut s = lit(Camera::default());
        let m = s.add_material(two_sided(Material::default()));
        s.add_object(mesh, Mat4::IDENTITY, m);
        match render_or_refuse(&mut gpu, &format!("nonfinite_{i}"), &s, w, h) {
            Ok(r) => {
                assert!(mesh_check.is_ok());
                say(
                    &format!("degenerate {name}"),
                    format!("rendered, {} px, {}", r.got.covered_pixels(), r.agreement),
                );
            }
            Err(e) => {
                let m =
                    mesh_check.expect_err("Scene::validate refused but Mesh::validate accepted");
                assert!(
                    e.contains("object 0")
                        && (e.contains("vertex")
                            || e.contains("triangle")
                            || e.contains("normals")),
                    "{e}"
                );
                say(
                    &format!("degenerate {name}"),
                    format!("refused by Mesh::validate, Scene::validate, GPU and CPU: {m}"),
                );
            }
        }
    }
    // Mesh::from_triangles refuses non-finite positions up front.
    let e =
        Mesh::from_triangles(vec![Vec3::ZERO, Vec3::NAN, Vec3::Y], vec![[0, 1, 2]]).unwrap_err();
    say(
        "degenerate NaN via Mesh::from_triangles",
        format!("refused: {e}"),
    );
}

/// Zero-area triangles and repeated indices beside one real triangle: drawn as nothing.
#[test]
fn degenerate_zero_area_and_repeated_indices() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let positions = vec![
        Vec3::new(-1.0, -0.8, 0.0),
        Vec3::new(1.0, -0.7, 0.0),
        Vec3::new(0.1, 0.9, 0.0),
        // Collinear.
        Vec3::new(-1.0, 0.0, 0.5),
        Vec3::new(0.0, 0.5, 0.5),
        Vec3::new(1.0, 1.0, 0.5),
        // All three equal.
        Vec3::new(0.2, 0.2, 0.6),
        Vec3::new(0.2, 0.2, 0.6),
        Vec3::new(0.2, 0.2, 0.6),
    ];
    let triangles = vec![
        [0, 1, 2],
        [3, 4, 5],
        [6, 7, 8],
        [0, 0, 1],
        [1, 2, 1],
        [2, 2, 2],
        [4, 4, 4],
    ];
    let mesh = Mesh::from_triangles(positions, triangles).unwrap();
    let mut s = lit(Camera::default());
    let m = s.add_material(two_sided(Material::plastic(Vec3::new(0.5, 0.7, 0.2))));
    s.add_object(mesh, Mat4::IDENTITY, m);
    let r = render_or_refuse(&mut gpu, "zero_area", &s, w, h)
        .expect("zero-area triangles are valid input");
    let stray = r
        .got
        .triangle
        .iter()
        .filter(|&&t| t != NO_TRIANGLE && t != 0)
        .count();
    say(
        "degenerate zero-area / repeated indices",
        format!("6 degenerate + 1 real triangle: rendered, {} drawn, {} px all from the real one ({stray} stray), {}", r.got.stats.triangles_drawn, r.got.covered_pixels(), r.agreement),
    );
    assert_eq!(stray, 0);
}

/// An empty mesh is refused; a scene without objects renders the background.
#[test]
fn degenerate_empty_mesh_and_scene() {
    let mut gpu = gpu();
    let (w, h) = (32, 24);
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::default());
    s.add_object(Mesh::default(), Mat4::IDENTITY, m);
    let e = render_or_refuse(&mut gpu, "empty_mesh", &s, w, h)
        .err()
        .expect("an empty mesh is refused");
    say("degenerate empty mesh", format!("refused: {e}"));
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::default());
    s.add_object(
        Mesh {
            positions: vec![Vec3::ZERO; 3],
            normals: vec![Vec3::Z; 3],
            triangles: vec![],
            polygon_edges: Vec::new(),
            uvs: Vec::new(),
        },
        Mat4::IDENTITY,
        m,
    );
    let e = render_or_refuse(&mut gpu, "no_triangles", &s, w, h)
        .err()
        .expect("a mesh without triangles is refused");
    say(
        "degenerate mesh with vertices but no triangles",
        format!("refused: {e}"),
    );
    let s = lit(Camera::default());
    let r = render_or_refuse(&mut gpu, "no_objects", &s, w, h).expect("an empty scene renders");
    assert_eq!(r.got.covered_pixels(), 0);
    say(
        "degenerate scene without objects",
        format!("rendered background only, {}", r.agreement),
    );
}

/// Scene-level parameters that make no picture: refused with a message naming the cause.
#[test]
fn degenerate_scene_parameters_refused() {
    let mut gpu = gpu();
    let base = || {
        let mut s = lit(Camera::default());
        let m = s.add_material(Material::default());
        s.add_object(triangle_mesh(), Mat4::IDENTITY, m);
        s
    };
    type Edit = (&'static str, Box<dyn Fn(&mut Scene)>);
    let edits: Vec<Edit> = vec![
        (
            "singular transform (scale 0)",
            Box::new(|s| s.objects[0].transform = Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))),
        ),
        (
            "NaN transform",
            Box::new(|s| s.objects[0].transform.x_axis.x = f32::NAN),
        ),
        (
            "material index out of range",
            Box::new(|s| s.objects[0].material = 7),
        ),
        (
            "NaN light position",
            Box::new(|s| s.lights[0] = Light::point(Vec3::NAN, Vec3::ONE, Vec3::X)),
        ),
        (
            "attenuation all zero",
            Box::new(|s| s.lights[0] = Light::point(Vec3::Y, Vec3::ONE, Vec3::ZERO)),
        ),
        (
            "negative attenuation",
            Box::new(|s| s.lights[0] = Light::point(Vec3::Y, Vec3::ONE, Vec3::new(1.0, -1.0, 0.0))),
        ),
        (
            "negative shininess",
            Box::new(|s| s.materials[0].shininess = -1.0),
        ),
        (
            "NaN coefficient",
            Box::new(|s| s.materials[0].diffuse.y = f32::NAN),
        ),
        (
            "eye == target",
            Box::new(|s| s.camera.target = s.camera.eye),
        ),
        ("up parallel to view", Box::new(|s| s.camera.up = Vec3::Z)),
        ("near = 0", Box::new(|s| s.camera.near = 0.0)),
        ("far < near", Box::new(|s| s.camera.far = 0.01)),
        (
            "fov 180 degrees",
            Box::new(|s| s.camera.fov_y = std::f32::consts::PI),
        ),
        ("NaN ambient", Box::new(|s| s.ambient.x = f32::NAN)),
    ];
    let mut out = Vec::new();
    for (i, (name, edit)) in edits.iter().enumerate() {
        let mut s = base();
        edit(&mut s);
        let e = render_or_refuse(&mut gpu, &format!("scene_param_{i}"), &s, 32, 24)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        out.push(format!("{name} -> {e}"));
    }
    say(
        "degenerate scene parameters",
        format!(
            "{} refused by validate, GPU and CPU: {}",
            out.len(),
            out.join(" | ")
        ),
    );
}

/// A point light exactly on a lit plane, with a = 0: f_att = 1/d^2 is infinite at the light
/// and N.L is 0 along the plane; no NaN may reach the image.
#[test]
fn degenerate_light_on_surface_without_constant_attenuation() {
    let mut gpu = gpu();
    // Odd size: the centre pixel's ray goes exactly through the origin, a vertex.
    let (w, h) = (33, 33);
    let scr = Screen::new(w, h);
    let pts = [
        (16.5, 16.5),
        (0.0, 0.0),
        (33.0, 0.0),
        (33.0, 33.0),
        (0.0, 33.0),
    ];
    // Counter-clockwise on screen: front-facing for the one-sided material.
    let tris = [[0, 2, 1], [0, 3, 2], [0, 4, 3], [0, 1, 4]];
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let centre = mesh.positions[0];
    let mut out = Vec::new();
    for (name, light) in [
        ("at a vertex on the plane", centre),
        ("on the plane between vertices", scr.at(9.5, 20.5, 0.0)),
        ("1e-6 above the plane", centre + Vec3::new(0.0, 0.0, 1e-6)),
    ] {
        let mut s = scr.scene_with(mesh.clone(), Material::plastic(Vec3::new(0.9, 0.8, 0.7)));
        s.lights = vec![Light::point(light, Vec3::ONE, Vec3::new(0.0, 0.0, 1.0))];
        let r = diff(
            &mut gpu,
            &format!("light_on_surface_{}", name.split(' ').next().unwrap()),
            &s,
            w,
            h,
            Bounds::USUAL,
        );
        assert_eq!(
            r.got.covered_pixels(),
            (w * h) as usize,
            "{name}: the plane covers the view"
        );
        let i = (16 * w + 16) as usize;
        let (c, g) = (
            r.want.color.as_raw()[4 * i..4 * i + 3].to_vec(),
            r.got.color.as_raw()[4 * i..4 * i + 3].to_vec(),
        );
        out.push(format!(
            "{name}: centre px CPU {c:?} GPU {g:?}, {}",
            r.agreement
        ));
    }
    // A light exactly on a vertex of a lit sphere.
    let sphere = procedural::uv_sphere(1.5, 48, 24);
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.9, 0.8, 0.7)));
    let vertex = sphere.positions[sphere.positions.len() / 2 + 7];
    s.add_object(sphere, Mat4::IDENTITY, m);
    s.lights[0] = Light::point(vertex, Vec3::ONE, Vec3::new(0.0, 0.0, 1.0));
    let r = diff(
        &mut gpu,
        "light_on_sphere_vertex",
        &s,
        160,
        120,
        Bounds::USUAL,
    );
    out.push(format!(
        "on a sphere vertex {vertex}: {} px, {}",
        r.got.covered_pixels(),
        r.agreement
    ));
    say(
        "degenerate light on the surface, a = 0",
        format!("{w}x{h}: {}", out.join("; ")),
    );
}

/// A sphere of `material` before the default camera, lit by [`lit`]'s two lights.
fn lit_sphere(material: Material) -> Scene {
    let mut s = lit(Camera::default());
    let m = s.add_material(material);
    s.add_object(procedural::uv_sphere(1.5, 48, 24), Mat4::IDENTITY, m);
    s
}

/// Shininess 0 ((R.V)^0 = 1 even where R.V <= 0: pow(0, 0) is undefined in GLSL), 1 and 10000.
#[test]
fn degenerate_shininess_0_1_10000() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let mut out = Vec::new();
    for n in [0.0f32, 1.0, 10000.0] {
        let s = lit_sphere(Material::new(
            "shiny",
            Vec3::splat(0.1),
            Vec3::new(0.5, 0.3, 0.2),
            Vec3::splat(0.6),
            n,
        ));
        let r = diff(&mut gpu, &format!("shininess_{n}"), &s, w, h, Bounds::USUAL);
        out.push(format!("n = {n}: {}", r.agreement));
    }
    say(
        "degenerate shininess",
        format!("{w}x{h} sphere: {}", out.join("; ")),
    );
}

/// Coefficients outside [0, 1] are accepted; the result is clamped per channel.
#[test]
fn degenerate_coefficients_outside_unit_range() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let mut out = Vec::new();
    for (name, k) in [
        ("2.0", Vec3::splat(2.0)),
        ("-1.0", Vec3::splat(-1.0)),
        ("mixed", Vec3::new(2.0, -1.0, 0.5)),
    ] {
        let s = lit_sphere(Material::new(name, k, k, k, 16.0));
        let v = s.validate();
        let r = diff(
            &mut gpu,
            &format!("coefficients_{name}"),
            &s,
            w,
            h,
            Bounds::USUAL,
        );
        out.push(format!(
            "{name}: validate {}, {}",
            if v.is_ok() { "accepts" } else { "refuses" },
            r.agreement
        ));
    }
    say(
        "degenerate coefficients outside [0,1]",
        format!("{w}x{h}: {}", out.join("; ")),
    );
}
