//! `game info`: what a scene file holds.

use anyhow::Result;

use crate::common;

/// Runs `game info`.
pub fn run(arg: &str) -> Result<()> {
    let l = common::load(arg)?;
    let s = &l.scene;
    println!("{}", l.label);
    {
        let st = l.stats;
        println!(
            "  triangles: {} ({} degenerate dropped), merged into {} faces: merging saved {} faces",
            st.triangles,
            st.degenerate_triangles,
            st.faces,
            st.faces_saved()
        );
        if st.skipped_primitives > 0 {
            println!(
                "  skipped {} non-triangle primitives",
                st.skipped_primitives
            );
        }
    }
    let closed = s.objects().iter().filter(|o| o.closed).count();
    println!(
        "  objects: {} ({} closed solids, {} static)",
        s.objects().len(),
        closed,
        s.objects().iter().filter(|o| o.is_static).count()
    );
    println!(
        "  faces: {} ({} can receive light)",
        s.faces().len(),
        s.receivers().count()
    );
    for (i, light) in s.lights().iter().enumerate() {
        let name = if s.lights().len() == 1 {
            "light".to_string()
        } else {
            format!("light {i}")
        };
        println!(
            "  {name}: {} vertices, area {:.6}, radiance {}, normal {:.3}",
            light.vertices.len(),
            light.area,
            light.radiance,
            light.plane.normal
        );
    }
    let (lo, hi) = s.bounds();
    println!("  bounds: {lo:.3} .. {hi:.3}");
    Ok(())
}
