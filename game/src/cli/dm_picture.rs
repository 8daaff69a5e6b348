//! `game dm-picture`: one receiver's discontinuity mesh as SVG and PNG: cells shaded by
//! irradiance, edges coloured by kind (penumbra, umbra, internal, D0, construction,
//! refinement).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use glam::DVec2;
use shadow_dm::{DmOptions, EdgeKind, FaceId, ReceiverResult, Scene};

use crate::common;

/// Arguments of `game dm-picture`.
#[derive(clap::Args, Clone, Debug)]
pub struct DmPictureArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// The receiving object (default: the one with the largest receiving face).
    #[arg(long)]
    pub object: Option<String>,
    /// The face of that object (default: its largest receiving face).
    #[arg(long)]
    pub face: Option<u32>,
    /// Output path without extension: writes PATH.svg and PATH.png.
    #[arg(long, default_value = "out/dm")]
    pub out: PathBuf,
    /// Width of the PNG in pixels.
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
    /// No refinement.
    #[arg(long)]
    pub no_refine: bool,
}

/// Edge kinds in drawing order (later ones on top).
const DRAW_ORDER: [EdgeKind; 7] = [
    EdgeKind::Construction,
    EdgeKind::Internal,
    EdgeKind::Penumbra,
    EdgeKind::Umbra,
    EdgeKind::LightPlane,
    EdgeKind::D0,
    EdgeKind::Boundary,
];

/// Colour of an edge kind (RGB) and its stroke width in the SVG.
pub fn kind_style(k: EdgeKind) -> ([u8; 3], f64) {
    let w = match k {
        EdgeKind::Boundary => 2.0,
        EdgeKind::Penumbra | EdgeKind::Umbra | EdgeKind::LightPlane => 1.4,
        EdgeKind::Internal => 0.9,
        EdgeKind::D0 => 1.8,
        EdgeKind::Construction => 0.6,
        EdgeKind::Refinement => 0.4,
    };
    (engine::view::kind_color(k), w)
}

fn shade(e: f64, e_max: f64) -> [u8; 3] {
    let t = (e / e_max.max(1e-300)).clamp(0.0, 1.0);
    // Dark blue-grey to warm white.
    let c0 = [25.0, 28.0, 45.0];
    let c1 = [255.0, 244.0, 215.0];
    let s = t.powf(1.0 / 2.2);
    [0, 1, 2].map(|i| (c0[i] + (c1[i] - c0[i]) * s) as u8)
}

struct Raster {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Raster {
    fn tri(&mut self, p: [DVec2; 3], c: [[f64; 3]; 3]) {
        let lo = p[0].min(p[1]).min(p[2]);
        let hi = p[0].max(p[1]).max(p[2]);
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        if area.abs() < 1e-12 {
            return;
        }
        let (x0, x1) = (
            lo.x.floor().max(0.0) as usize,
            (hi.x.ceil() as usize).min(self.w - 1),
        );
        let (y0, y1) = (
            lo.y.floor().max(0.0) as usize,
            (hi.y.ceil() as usize).min(self.h - 1),
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                let q = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let w0 = (p[1] - q).perp_dot(p[2] - q) / area;
                let w1 = (p[2] - q).perp_dot(p[0] - q) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 >= -1e-9 && w1 >= -1e-9 && w2 >= -1e-9 {
                    let i = 3 * (y * self.w + x);
                    for (k, px) in self.rgb[i..i + 3].iter_mut().enumerate() {
                        *px = (w0 * c[0][k] + w1 * c[1][k] + w2 * c[2][k]).clamp(0.0, 255.0) as u8;
                    }
                }
            }
        }
    }

    fn line(&mut self, a: DVec2, b: DVec2, c: [u8; 3], width: f64) {
        let len = (b - a).length().max(1e-9);
        let steps = (len * 2.0).ceil() as usize + 1;
        let r = (width * 0.5).max(0.5);
        for s in 0..=steps {
            let p = a + (b - a) * (s as f64 / steps as f64);
            let (x0, x1) = ((p.x - r).floor() as i64, (p.x + r).ceil() as i64);
            let (y0, y1) = ((p.y - r).floor() as i64, (p.y + r).ceil() as i64);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
                        continue;
                    }
                    let d = DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - p;
                    if d.length() <= r {
                        let i = 3 * (y as usize * self.w + x as usize);
                        self.rgb[i..i + 3].copy_from_slice(&c);
                    }
                }
            }
        }
    }
}

/// Runs `game dm-picture`.
pub fn run(a: &DmPictureArgs) -> Result<()> {
    let l = common::load(&a.scene)?;
    let scene = &l.scene;
    let rid = pick_receiver(scene, a).with_context(|| l.label.clone())?;
    for ext in ["svg", "png"] {
        common::prepare_output(&a.out.with_extension(ext))?;
    }
    let mut opts = DmOptions::default();
    if a.no_refine {
        opts.refine = None;
    }
    let dm = common::build_watched(scene, opts, None, &l.label)?;
    let r = dm.receiver(rid).expect("a receiver");
    let view = View::of(r, a.width);
    let edges = Edges::of(r);
    let obj = scene.object(scene.face(rid).object);
    let title = format!(
        "{} / face {} of {}: {} cells, {} triangles",
        obj.name,
        rid.0 - obj.first_face,
        l.label,
        r.cell_count(),
        r.triangles().len()
    );
    let svg_path = a.out.with_extension("svg");
    engine::scene_io::write_atomically(&svg_path, svg(r, &view, &edges, &title).as_bytes())
        .with_context(|| format!("{}: cannot write", svg_path.display()))?;
    let png_path = a.out.with_extension("png");
    png(r, &view, &edges)
        .save_png(&png_path)
        .with_context(|| format!("{}: cannot write", png_path.display()))?;
    println!(
        "{} and {}: {} / face {} of {}: {} cells, {} DM vertices, {} triangles",
        svg_path.display(),
        png_path.display(),
        obj.name,
        rid.0 - obj.first_face,
        l.label,
        r.cell_count(),
        r.dm_vertex_count(),
        r.triangles().len()
    );
    Ok(())
}

/// The receiver `--object` and `--face` pick (by default the largest receiving face), or an
/// error that says which faces do receive light.
fn pick_receiver(scene: &Scene, a: &DmPictureArgs) -> Result<FaceId> {
    let object = match &a.object {
        Some(name) => Some(common::canonical(scene, name)?),
        None => None,
    };
    let candidates: Vec<FaceId> = scene
        .receivers()
        .filter(|&f| match &object {
            Some(name) => scene.object(scene.face(f).object).name == *name,
            None => true,
        })
        .filter(|&f| match a.face {
            Some(k) => f.0 - scene.object(scene.face(f).object).first_face == k,
            None => true,
        })
        .collect();
    if let Some(&rid) = candidates
        .iter()
        .max_by(|x, y| scene.face(**x).area.total_cmp(&scene.face(**y).area))
    {
        return Ok(rid);
    }
    let which = match (&a.object, a.face) {
        (Some(o), Some(k)) => format!("face {k} of '{o}' receives no light"),
        (Some(o), None) => format!("no face of '{o}' receives light"),
        (None, Some(k)) => format!("no object has a face {k} that receives light"),
        (None, None) => "no face receives light".to_string(),
    };
    let lit = object.as_deref().and_then(|o| {
        let ob = scene.object(scene.object_by_name(o)?);
        let lit: Vec<String> = ob
            .face_ids()
            .filter(|&f| scene.receives(f))
            .map(|f| (f.0 - ob.first_face).to_string())
            .collect();
        (!lit.is_empty()).then(|| lit.join(", "))
    });
    match lit {
        Some(lit) => bail!("{which} (its lit faces: {lit})"),
        None => bail!("{which}"),
    }
}

/// Where the receiver's 2-D frame lands in the picture (y flipped, so that it is seen from
/// the receiver's front), the picture's size, and the brightest corner value.
struct View {
    lo: DVec2,
    margin: f64,
    scale: f64,
    w: f64,
    h: f64,
    e_max: f64,
}

impl View {
    fn of(r: &ReceiverResult, width: u32) -> View {
        let e_max = r
            .corner_values()
            .iter()
            .flatten()
            .copied()
            .fold(0.0, f64::max);
        let (lo, hi) = r.frame().bounds();
        let ext = hi - lo;
        let margin = 0.03 * ext.max_element();
        let w = width as f64;
        let scale = (w - 2.0) / (ext.x + 2.0 * margin);
        let h = ((ext.y + 2.0 * margin) * scale).ceil().max(1.0);
        View {
            lo,
            margin,
            scale,
            w,
            h,
            e_max,
        }
    }

    fn map(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            (p.x - self.lo.x + self.margin) * self.scale,
            self.h - (p.y - self.lo.y + self.margin) * self.scale,
        )
    }
}

/// The edges to draw: the discontinuity mesh's with their kinds, and refinement's.
struct Edges {
    dm: Vec<(DVec2, DVec2, EdgeKind)>,
    refinement: Vec<(DVec2, DVec2)>,
}

impl Edges {
    fn of(r: &ReceiverResult) -> Edges {
        let mut dm = Vec::new();
        let mut on_dm = std::collections::HashSet::new();
        for e in r.edges() {
            on_dm.insert((e.a.0, e.b.0));
            dm.push((e.from, e.to, e.kind));
        }
        let mut refinement = Vec::new();
        for t in r.triangles() {
            for k in 0..3 {
                let (x, y) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                if !on_dm.contains(&(x, y)) {
                    refinement.push((r.positions()[x as usize], r.positions()[y as usize]));
                }
            }
        }
        refinement.sort_by(|a, b| {
            (a.0.x, a.0.y, a.1.x, a.1.y)
                .partial_cmp(&(b.0.x, b.0.y, b.1.x, b.1.y))
                .unwrap()
        });
        refinement.dedup();
        Edges { dm, refinement }
    }

    /// Every edge in drawing order (refinement first, then the kinds in `DRAW_ORDER`).
    fn in_order(&self) -> impl Iterator<Item = (DVec2, DVec2, EdgeKind)> + '_ {
        let refine = self
            .refinement
            .iter()
            .map(|&(a, b)| (a, b, EdgeKind::Refinement));
        let dm = DRAW_ORDER
            .into_iter()
            .flat_map(|order| self.dm.iter().copied().filter(move |e| e.2 == order));
        refine.chain(dm)
    }
}

/// The legend's entries.
const LEGEND: [(&str, EdgeKind); 6] = [
    ("penumbra", EdgeKind::Penumbra),
    ("umbra", EdgeKind::Umbra),
    ("internal", EdgeKind::Internal),
    ("D0", EdgeKind::D0),
    ("construction", EdgeKind::Construction),
    ("refinement", EdgeKind::Refinement),
];

/// The SVG: flat-shaded triangles, the edges by kind, a legend.
fn svg(r: &ReceiverResult, view: &View, edges: &Edges, title: &str) -> String {
    let (w, h) = (view.w, view.h);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    let _ = writeln!(svg, "<title>{title}</title>");
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (t, tri) in r.triangles().iter().enumerate() {
        let v = r.corner_values()[t];
        let c = shade((v[0] + v[1] + v[2]) / 3.0, view.e_max);
        let p = tri.map(|i| view.map(r.positions()[i as usize]));
        let _ = writeln!(
            svg,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="rgb({},{},{})" stroke="rgb({},{},{})" stroke-width="0.3"/>"#,
            p[0].x, p[0].y, p[1].x, p[1].y, p[2].x, p[2].y, c[0], c[1], c[2], c[0], c[1], c[2]
        );
    }
    for (a, b, k) in edges.in_order() {
        let (c, sw) = kind_style(k);
        let (a, b) = (view.map(a), view.map(b));
        let _ = writeln!(
            svg,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="rgb({},{},{})" stroke-width="{sw}"/>"#,
            a.x, a.y, b.x, b.y, c[0], c[1], c[2]
        );
    }
    for (i, (name, k)) in LEGEND.iter().enumerate() {
        let (c, _) = kind_style(*k);
        let y = 18.0 + 16.0 * i as f64;
        let _ = writeln!(
            svg,
            r#"<rect x="8" y="{:.0}" width="14" height="4" fill="rgb({},{},{})"/><text x="28" y="{:.0}" font-family="sans-serif" font-size="12">{name}</text>"#,
            y - 4.0,
            c[0],
            c[1],
            c[2],
            y + 1.0
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// The PNG: Gouraud-shaded triangles, then the edges and the legend's swatches.
fn png(r: &ReceiverResult, view: &View, edges: &Edges) -> engine::render::Image {
    let (wi, hi) = (view.w as usize, view.h as usize);
    let mut img = Raster {
        w: wi,
        h: hi,
        rgb: vec![255; 3 * wi * hi],
    };
    for (t, tri) in r.triangles().iter().enumerate() {
        let v = r.corner_values()[t];
        let p = tri.map(|i| view.map(r.positions()[i as usize]));
        img.tri(p, [0, 1, 2].map(|k| shade(v[k], view.e_max).map(f64::from)));
    }
    for (a, b, k) in edges.in_order() {
        let (c, sw) = kind_style(k);
        img.line(view.map(a), view.map(b), c, sw);
    }
    for (i, (_, k)) in LEGEND.iter().enumerate() {
        let (c, _) = kind_style(*k);
        let y = 14.0 + 12.0 * i as f64;
        img.line(DVec2::new(8.0, y), DVec2::new(26.0, y), c, 4.0);
    }
    engine::render::Image {
        width: wi as u32,
        height: hi as u32,
        rgba: img
            .rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
    }
}
