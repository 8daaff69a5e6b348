//! debug
use glam::DVec3;
use shadow_dm::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (scene, _) = engine::scene_io::load_scene(std::path::Path::new(&args[1])).unwrap();
    let p = DVec3::new(
        args[2].parse().unwrap(),
        args[3].parse().unwrap(),
        args[4].parse().unwrap(),
    );
    let refine = args.get(5).is_none();
    let mut opts = DmOptions::default();
    if !refine {
        opts.refine = None;
    }
    let dm = DiscontinuityMesh::build(&scene, opts);
    let reference = ExactReference::new(&scene);
    for r in dm.receivers() {
        let f = scene.face(r.face());
        if !f.contains(p) {
            continue;
        }
        let q = r.frame().to_2d(p);
        let c = r.locate(q);
        let cv = r.cell(c);
        let sp = SamplePoint {
            face: Some(r.face()),
            position: p,
            normal: f.plane.normal,
        };
        let exact = reference
            .irradiance_with_scratch(&sp, &mut Default::default())
            .0;
        let listed =
            reference.irradiance_with_occluders(&sp, cv.occluders().iter().map(|o| o.face));
        println!(
            "receiver {:?} cell {:?}: exact {exact:.5} from cell's list {listed:.5}",
            r.face(),
            c
        );
        for o in cv.occluders() {
            println!(
                "  occ {} face {:?} umbra {}",
                scene.object(o.object).name,
                o.face,
                o.umbra
            );
        }
        let poly = r.cell_polygon(c);
        println!(
            "  cell polygon {} verts, area {:.3e}",
            poly.len(),
            r.cell_area(c)
        );
        for v in &poly {
            let p3 = r.frame().to_3d(*v);
            let sp = SamplePoint {
                face: Some(r.face()),
                position: p3,
                normal: f.plane.normal,
            };
            println!(
                "    {:.4?} exact {:.5} list {:.5}",
                p3,
                reference
                    .irradiance_with_scratch(&sp, &mut Default::default())
                    .0,
                reference.irradiance_with_occluders(&sp, cv.occluders().iter().map(|o| o.face))
            );
        }
        // the triangle containing q
        for (t, tri) in r.triangles().iter().enumerate() {
            let [a, b, cc] = tri.map(|i| r.positions()[i as usize]);
            let s = |u: glam::DVec2, v: glam::DVec2, w: glam::DVec2| (v - u).perp_dot(w - u);
            let (d0, d1, d2) = (s(a, b, q), s(b, cc, q), s(cc, a, q));
            if d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0 {
                println!(
                    "  triangle {t} cell {:?} corners {:?} values {:?}",
                    r.triangle_cells()[t],
                    [a, b, cc].map(|x| r.frame().to_3d(x)),
                    r.corner_values()[t]
                );
            }
        }
    }
}
