//! Differential tests on the real meshes in ../shared/meshes (skipped with a message when the
//! folder is absent).  The Stanford bunny is checked at 1920x1080, the others at 640x480.

mod common;

use common::Bounds;

use fiatlux::scene::Scene;

fn check_mesh(relative: &str, w: u32, h: u32) {
    let Some(path) = common::shared_mesh(relative) else {
        return;
    };
    let (scene, warnings) = Scene::from_obj(&path, w as f32 / h as f32).unwrap();
    for warning in warnings {
        eprintln!("{relative}: warning: {warning}");
    }
    let name = relative.replace('/', "_");
    common::check(&name, &scene, w, h);
}

/// One test per mesh: `name: "folder/file.obj", width, height;` runs [`check_mesh`].
macro_rules! mesh_tests {
    ($($name:ident: $relative:literal, $w:literal, $h:literal;)*) => {
        $(
            #[test]
            fn $name() {
                check_mesh($relative, $w, $h);
            }
        )*
    };
}

mesh_tests! {
    stanford_bunny_1080p: "stanford_bunny/stanford-bunny.obj", 1920, 1080;
    armadillo: "armadillo_remeshed/armadillo.obj", 640, 480;
    spot: "spot/spot_triangulated.obj", 640, 480;
    spot_with_file_normals: "spot_lowres_normals/spot_low_resolution.obj", 640, 480;
    low_resolution_bunny: "bunny_lowres_npm/bunny.obj", 640, 480;
    teapot: "teapot/teapot.obj", 640, 480;
    cornell_box_with_materials: "cornell_box_mcguire/CornellBox-Original.obj", 640, 480;
    tobj_cornell_box: "tobj_cornell_box/cornell_box.obj", 640, 480;
}

#[test]
fn spot_quads_wireframe() {
    // The quadrangulated cow: its wireframe shows quads, over the shaded image and alone.
    let Some(path) = common::shared_mesh("spot/spot_quadrangulated.obj") else {
        return;
    };
    let (mut scene, _) = Scene::from_obj(&path, 640.0 / 480.0).unwrap();
    let mesh = &scene.objects[0].mesh;
    let bits: u32 = (0..mesh.triangles.len())
        .map(|t| mesh.polygon_edge_flags(t).count_ones())
        .sum();
    // Each quad is two triangles with two polygon edges each: its diagonal is not drawn.
    assert_eq!(bits as usize, 2 * mesh.triangles.len());
    let mut gpu = common::gpu();
    for alone in [false, true] {
        scene.wireframe = Some(fiatlux::scene::Wireframe {
            width: 1.0,
            color: glam::Vec3::new(0.1, 0.1, 0.1),
            alone,
        });
        common::check_with(
            &mut gpu,
            &format!("spot_wire_alone_{alone}"),
            &scene,
            640,
            480,
            Bounds::USUAL,
        );
    }
}
