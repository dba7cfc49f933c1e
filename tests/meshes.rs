//! Differential tests on the real meshes in ../shared/meshes (skipped with a message when the
//! folder is absent).  The Stanford bunny is checked at 1920x1080, the others at 640x480.

mod common;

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

#[test]
fn stanford_bunny_1080p() {
    check_mesh("stanford_bunny/stanford-bunny.obj", 1920, 1080);
}

#[test]
fn armadillo() {
    check_mesh("armadillo_remeshed/armadillo.obj", 640, 480);
}

#[test]
fn spot() {
    check_mesh("spot/spot_triangulated.obj", 640, 480);
}

#[test]
fn spot_with_file_normals() {
    check_mesh("spot_lowres_normals/spot_low_resolution.obj", 640, 480);
}

#[test]
fn low_resolution_bunny() {
    check_mesh("bunny_lowres_npm/bunny.obj", 640, 480);
}

#[test]
fn teapot() {
    check_mesh("teapot/teapot.obj", 640, 480);
}

#[test]
fn cornell_box_with_materials() {
    check_mesh("cornell_box_mcguire/CornellBox-Original.obj", 640, 480);
}

#[test]
fn tobj_cornell_box() {
    check_mesh("tobj_cornell_box/cornell_box.obj", 640, 480);
}
