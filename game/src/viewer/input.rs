//! The viewer's input: orbit, pan and zoom, picking an object and dragging it on its plane.

use engine::prelude::{DragEnd, DragStart, Draggable, ShadowObject, Transform};
use engine::view::DragPlane;
use glam::{DVec3, Vec2, Vec3};
use shadow_dm::ObjectId;
use winit::event::MouseButton;

use super::app::Viewer;

/// An object being dragged.
pub(super) struct Grab {
    pub(super) entity: engine::bevy_ecs::entity::Entity,
    pub(super) object: ObjectId,
    pub(super) name: String,
    pub(super) plane: DragPlane,
    pub(super) start: DVec3,
}

impl Viewer {
    pub(super) fn size(&self) -> Vec2 {
        self.gfx.as_ref().map_or(Vec2::ONE, |g| {
            Vec2::new(g.config.width as f32, g.config.height as f32)
        })
    }

    pub(super) fn forward(&self) -> Vec3 {
        (self.camera.target - self.camera.eye()).normalize()
    }

    /// Mouse button pressed over the 3-D view.
    pub(super) fn press(&mut self, button: MouseButton) {
        let Some(px) = self.cursor else { return };
        match button {
            MouseButton::Left => {
                let (o, d) = self.camera.ray(px, self.size());
                let hit = self.picker.pick(o, d);
                let world = &mut self.scene.app.world;
                let found = hit.and_then(|h| {
                    let mut q = world.query::<(
                        engine::bevy_ecs::entity::Entity,
                        &ShadowObject,
                        Option<&Draggable>,
                    )>();
                    q.iter(world)
                        .find(|(_, o, _)| o.0 == h.object)
                        .map(|(e, _, dr)| (h, e, dr.is_some()))
                });
                match found {
                    Some((h, e, true)) => {
                        let start = world
                            .get::<Transform>(e)
                            .map_or(DVec3::ZERO, |t| t.translation);
                        let name = self.scene.scene().object(h.object).name.clone();
                        self.scene.app.send(DragStart(e));
                        self.log(&format!("grab {name}"));
                        self.grab = Some(Grab {
                            entity: e,
                            object: h.object,
                            name,
                            plane: DragPlane {
                                grab: h.point,
                                vertical: self.shift,
                            },
                            start,
                        });
                    }
                    Some((h, _, false)) => {
                        self.message = Some(format!(
                            "'{}' is static",
                            self.scene.scene().object(h.object).name
                        ));
                        self.orbiting = true;
                    }
                    None => self.orbiting = true,
                }
            }
            MouseButton::Right | MouseButton::Middle => self.panning = true,
            _ => {}
        }
    }

    pub(super) fn release(&mut self, button: MouseButton) {
        match button {
            MouseButton::Left => {
                self.orbiting = false;
                if let Some(g) = self.grab.take() {
                    self.scene.app.send(DragEnd(g.entity));
                    self.pending_release = true;
                    self.log(&format!("release {}", g.name));
                }
            }
            MouseButton::Right | MouseButton::Middle => self.panning = false,
            _ => {}
        }
    }

    pub(super) fn moved(&mut self, to: Vec2) {
        let from = self.cursor.replace(to);
        let d = from.map_or(Vec2::ZERO, |f| to - f);
        if let Some(g) = &self.grab {
            let (o, dir) = self.camera.ray(to, self.size());
            if let Some(off) = g.plane.offset(o, dir, self.forward()) {
                let t = g.start + off.as_dvec3();
                if let Some(mut tr) = self.scene.app.world.get_mut::<Transform>(g.entity)
                    && tr.translation != t
                {
                    tr.translation = t;
                }
            }
        } else if self.orbiting {
            self.camera.orbit(d);
        } else if self.panning {
            let h = self.size().y;
            self.camera.pan(d, h);
        }
    }
}
