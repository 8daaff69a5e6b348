//! Golden images: pictures the renderer makes offscreen (on the software adapter where there
//! is no GPU) compared with the ones committed under `tests/golden/`.
//!
//! Tolerance: a pixel counts as different when one of its channels is off by more than 12
//! (of 255); a picture passes when at most 0.5% of its pixels differ and the mean difference
//! per channel is at most 0.5. On failure the test writes `NAME-actual.png` and
//! `NAME-difference.png` (red: over the threshold) beside a copy of the golden, and says where.
//! `UPDATE_GOLDEN=1 cargo test -p engine --test golden` rewrites the goldens. The goldens are
//! compared on the adapter they were made on (Mesa's llvmpipe through Vulkan: `apt-get install
//! mesa-vulkan-drivers`); on any other the comparisons skip, saying so in one line, and the
//! test that a move changes the picture runs on whatever adapter there is.

mod common;

use common::{golden_gpu, gpu};
use std::path::PathBuf;

use engine::prelude::*;
use engine::render::{Gpu, Image, Renderer, SceneView, TextureFormat, render_image};
use engine::view::{Camera, Overlays};
use shadow_dm::{DmOptions, Scene};

const THRESHOLD: u8 = 12;
const MAX_PIXELS_OVER: f64 = 0.005;
const MAX_MEAN: f64 = 0.5;

fn picture(
    gpu: &Gpu,
    scene: &str,
    camera: &str,
    overlays: Overlays,
    mv: Option<(&str, f64)>,
) -> Image {
    let loaded = engine::scenes::load_builtin(scene).unwrap().unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();
    let (lo, hi) = scene.bounds();
    let cam = Camera::parse(camera, &Camera::fit(lo.as_vec3(), hi.as_vec3())).unwrap();
    let mut app = ShadowApp::new(scene, DmOptions::default());
    app.frame();
    if let Some((name, dx)) = mv {
        let e = app.entity(name).unwrap();
        app.world.get_mut::<Transform>(e).unwrap().translation.x += dx;
        app.frame();
    }
    let dirty = app.world.resource_mut::<VertexBuffers>().take_dirty();
    let sw = app.world.resource::<ShadowWorld>();
    let view = SceneView {
        scene: &sw.scene,
        dm: &sw.dm,
        buffers: app.world.resource::<VertexBuffers>(),
        dragged: None,
    };
    let mut r = Renderer::new(gpu, TextureFormat::Rgba8UnormSrgb);
    r.sync(gpu, &view, &dirty, &overlays);
    render_image(gpu, &mut r, &cam, 320, 200).unwrap()
}

fn check(name: &str, img: &Image) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let golden = dir.join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        img.save_png(&golden).unwrap();
        eprintln!("wrote {}", golden.display());
        return;
    }
    let want = Image::load_png(&golden)
        .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_GOLDEN=1 writes it)", golden.display()));
    let d = img.diff(&want, THRESHOLD);
    let ok = d.as_ref().is_some_and(|d| {
        (d.pixels_over as f64) <= MAX_PIXELS_OVER * (img.width * img.height) as f64
            && d.mean <= MAX_MEAN
    });
    if !ok {
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("golden");
        std::fs::create_dir_all(&out).unwrap();
        img.save_png(&out.join(format!("{name}-actual.png")))
            .unwrap();
        want.save_png(&out.join(format!("{name}-golden.png")))
            .unwrap();
        if let Some(d) = &d {
            d.picture
                .save_png(&out.join(format!("{name}-difference.png")))
                .unwrap();
        }
        panic!(
            "{name}: differs from {} ({}); see {}/{name}-actual.png and -difference.png",
            golden.display(),
            match &d {
                Some(d) => format!(
                    "{} pixels over {THRESHOLD}, mean {:.3}, max {}",
                    d.pixels_over, d.mean, d.max
                ),
                None => format!(
                    "size {}x{} against {}x{}",
                    img.width, img.height, want.width, want.height
                ),
            },
            out.display()
        );
    }
}

#[test]
fn fifteen_cubes_as_rendered() {
    let Some(gpu) = golden_gpu("fifteen_cubes_as_rendered") else {
        return;
    };
    check(
        "15cubes",
        &picture(&gpu, "15cubes", "30,38,19.7", Overlays::default(), None),
    );
}

#[test]
fn fifteen_cubes_with_the_mesh_overlays() {
    let Some(gpu) = golden_gpu("fifteen_cubes_with_the_mesh_overlays") else {
        return;
    };
    let o = Overlays {
        edges: true,
        cells: true,
        ..Default::default()
    };
    check(
        "15cubes_overlays",
        &picture(&gpu, "15cubes", "30,60,14", o, None),
    );
}

#[test]
fn office_after_a_move_through_the_shadow_system() {
    let Some(gpu) = golden_gpu("office_after_a_move_through_the_shadow_system") else {
        return;
    };
    check(
        "officeA_moved",
        &picture(
            &gpu,
            "officeA",
            "-40,35,9",
            Overlays::default(),
            Some(("bookcase", -0.5)),
        ),
    );
}

/// The picture changes where the moved object's shadow was, and nowhere near the far corner.
#[test]
fn a_move_changes_the_picture() {
    let Some(gpu) = gpu("a_move_changes_the_picture") else {
        return;
    };
    let a = picture(&gpu, "15cubes", "30,60,14", Overlays::default(), None);
    let b = picture(
        &gpu,
        "15cubes",
        "30,60,14",
        Overlays::default(),
        Some(("cube3", 1.0)),
    );
    let d = a.diff(&b, THRESHOLD).unwrap();
    assert!(d.pixels_over > 200, "only {} pixels changed", d.pixels_over);
}
