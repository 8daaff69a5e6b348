//! The viewer's panel: scene picker, light, overlays, the last frame's times and phases, a
//! frame-time graph, counts, screenshots.

use std::time::Duration;

use super::app::Viewer;

/// What the last frame did, for the panel.
#[derive(Default, Clone)]
pub(super) struct FrameInfo {
    pub(super) shadow_ms: f64,
    pub(super) upload_ms: f64,
    pub(super) render_ms: f64,
    pub(super) total_ms: f64,
    pub(super) relit: usize,
    pub(super) rebuilt: usize,
    pub(super) faces_uploaded: usize,
    pub(super) phases: shadow_dm::PhaseTimes,
}

impl Viewer {
    pub(super) fn ui(&mut self, ui: &mut egui::Ui) {
        egui::Panel::left("panel")
            .resizable(false)
            .default_size(300.0)
            .show(ui, |ui| {
                ui.heading("shadow_dm viewer");
                ui.label(&self.scene.label);
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(255, 90, 90), e);
                }
                if let Some(m) = &self.message {
                    ui.label(m);
                }
                ui.separator();
                let current = self.scene.label.clone();
                egui::ComboBox::from_id_salt("scene")
                    .selected_text("open a scene…")
                    .show_ui(ui, |ui| {
                        for f in &self.files {
                            let name = f.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
                            if ui.selectable_label(current.ends_with(&name), &name).clicked() {
                                self.load_request = Some(f.to_string_lossy().into_owned());
                            }
                        }
                    });
                ui.separator();
                let lights = self.scene.base_lights.len();
                let mut changed = false;
                if lights > 1 {
                    let name = |c: Option<usize>| {
                        c.map_or(format!("all {lights} lights"), |k| format!("light {k}"))
                    };
                    let mut picked = false;
                    egui::ComboBox::from_label("lights")
                        .selected_text(name(self.light_choice))
                        .show_ui(ui, |ui| {
                            for c in std::iter::once(None).chain((0..lights).map(Some)) {
                                picked |= ui
                                    .selectable_value(&mut self.light_choice, c, name(c))
                                    .changed();
                            }
                        });
                    if picked {
                        // The sliders start afresh for the light picked.
                        self.light_scale = 1.0;
                        self.light_offset = [0.0; 3];
                    }
                } else {
                    ui.label("light");
                }
                changed |= ui
                    .add(egui::Slider::new(&mut self.light_scale, 0.1..=2.0).text("size"))
                    .changed();
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    changed |= ui
                        .add(egui::Slider::new(&mut self.light_offset[k], -3.0..=3.0).text(*axis))
                        .changed();
                }
                if changed {
                    self.apply_light();
                }
                ui.separator();
                ui.label("overlays");
                ui.checkbox(&mut self.overlays.edges, "DM edges by kind");
                ui.checkbox(&mut self.overlays.cells, "cells: lit / penumbra / umbra");
                ui.checkbox(&mut self.overlays.refinement, "refinement vertices");
                ui.checkbox(&mut self.overlays.drag_shadow, "dragged object's extremal shadow");
                ui.separator();
                let l = &self.last;
                ui.label(format!(
                    "last frame {:.1} ms: shadow {:.1}, upload {:.1}, draw {:.1}",
                    l.total_ms, l.shadow_ms, l.upload_ms, l.render_ms
                ));
                match &self.pending {
                    Some(p) => ui.label(format!(
                        "pending off the frame: {} receivers ({} frames so far{})",
                        p.receivers,
                        p.frames,
                        p.frames_left
                            .map_or(String::new(), |n| format!(", about {n} to go"))
                    )),
                    None => ui.label("pending off the frame: none"),
                };
                if let Some(n) = self.lag {
                    ui.label(format!(
                        "shadows shown {n} frame{} behind their object (drag frames off the frame)",
                        if n == 1 { "" } else { "s" }
                    ));
                }
                let u = &self.last_update;
                let p = &u.phases;
                let ms = |d: Duration| d.as_secs_f64() * 1e3;
                ui.label(format!(
                    "last shadow update {:.2} ms: {} vertices re-lit, {} receivers rebuilt, {} faces uploaded",
                    u.shadow_ms, u.relit, u.rebuilt, u.faces_uploaded
                ));
                ui.label(format!(
                    "its phases (ms): volumes {:.2}, trees {:.2}, merge {:.2}, mesh {:.2}, illuminate {:.2}, refine {:.2}",
                    ms(p.make_svs),
                    ms(p.single_dm),
                    ms(p.merge_dms),
                    ms(p.mesh),
                    ms(p.illuminate),
                    ms(p.refine)
                ));
                let pts: Vec<[f64; 2]> = self
                    .history
                    .iter()
                    .enumerate()
                    .map(|(i, (t, _))| [i as f64, *t])
                    .collect();
                let shadow: Vec<[f64; 2]> = self
                    .history
                    .iter()
                    .enumerate()
                    .map(|(i, (_, s))| [i as f64, *s])
                    .collect();
                egui_plot::Plot::new("frame times")
                    .height(110.0)
                    .include_y(0.0)
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .legend(egui_plot::Legend::default())
                    .show(ui, |p| {
                        p.line(egui_plot::Line::new("frame ms", pts));
                        p.line(egui_plot::Line::new("shadow ms", shadow));
                    });
                let c = &self.counts;
                let scene = self.scene.scene();
                ui.label(format!(
                    "{} faces, {} receivers, {} cells",
                    scene.faces().len(),
                    c.receivers,
                    c.cells
                ));
                ui.label(format!(
                    "{} DM + {} refinement vertices, {} triangles",
                    c.dm_vertices, c.refinement_vertices, c.triangles
                ));
                ui.separator();
                if ui.button("screenshot (F12)").clicked() {
                    self.screenshot_request = true;
                }
                ui.small("left drag: orbit, or drag an object along the floor (Shift: up and down); right drag: pan; wheel: zoom; R: reset view");
            });
    }
}
