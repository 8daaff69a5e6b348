//! An orbit camera: a target, two angles and a distance; rays through pixels for picking.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// A camera orbiting `target` (y up): `yaw` about the y axis, `pitch` above the horizontal
/// (radians), at `distance`, with vertical field of view `fov_y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point looked at.
    pub target: Vec3,
    /// Angle about the y axis (radians; 0 looks along -z).
    pub yaw: f32,
    /// Angle above the horizontal (radians).
    pub pitch: f32,
    /// Distance from the target.
    pub distance: f32,
    /// Vertical field of view (radians).
    pub fov_y: f32,
}

/// A `--camera` text that does not parse.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CameraError {
    /// Not 3 or 6 numbers.
    #[error(
        "camera '{0}': expected YAW,PITCH,DISTANCE or YAW,PITCH,DISTANCE,TX,TY,TZ (degrees, metres)"
    )]
    Format(String),
    /// A number out of range.
    #[error("camera '{0}': {1}")]
    Range(String, &'static str),
}

impl Camera {
    /// A view of the box `[lo, hi]` from above one corner, the whole box in sight.
    pub fn fit(lo: Vec3, hi: Vec3) -> Camera {
        let c = 0.5 * (lo + hi);
        let r = 0.5 * (hi - lo).length().max(1e-3);
        let fov_y = 50f32.to_radians();
        Camera {
            target: Vec3::new(c.x, lo.y + 0.35 * (hi.y - lo.y), c.z),
            yaw: 30f32.to_radians(),
            pitch: 38f32.to_radians(),
            distance: 1.15 * r / (0.5 * fov_y).sin(),
            fov_y,
        }
    }

    /// Parses `YAW,PITCH,DISTANCE` (degrees, metres; the target is `default`'s) or
    /// `YAW,PITCH,DISTANCE,TX,TY,TZ`.
    pub fn parse(s: &str, default: &Camera) -> Result<Camera, CameraError> {
        let v: Vec<f32> = s
            .split(',')
            .map(|x| x.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| CameraError::Format(s.into()))?;
        if !(v.len() == 3 || v.len() == 6) {
            return Err(CameraError::Format(s.into()));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(CameraError::Range(s.into(), "numbers must be finite"));
        }
        if v[1].abs() >= 90.0 {
            return Err(CameraError::Range(
                s.into(),
                "pitch must lie strictly between -90 and 90 degrees",
            ));
        }
        if v[2] <= 0.0 {
            return Err(CameraError::Range(s.into(), "distance must be positive"));
        }
        let mut c = *default;
        c.yaw = v[0].to_radians();
        c.pitch = v[1].to_radians();
        c.distance = v[2];
        if v.len() == 6 {
            c.target = Vec3::new(v[3], v[4], v[5]);
        }
        Ok(c)
    }

    /// Where the camera is.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * sy, sp, cp * cy)
    }

    /// World to clip space (depth 0..1, as wgpu wants).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = glam::camera::rh::view::look_at_mat4(self.eye(), self.target, Vec3::Y);
        let near = (0.01 * self.distance).max(1e-4);
        // wgpu's clip space: depth 0..1, y up (glam's "directx" convention).
        let proj = glam::camera::rh::proj::directx::perspective(
            self.fov_y,
            aspect.max(1e-6),
            near,
            100.0 * self.distance,
        );
        proj * view
    }

    /// The ray through pixel `px` (origin top left) of a `size` viewport: origin and unit
    /// direction.
    pub fn ray(&self, px: Vec2, size: Vec2) -> (Vec3, Vec3) {
        let ndc = Vec2::new(2.0 * px.x / size.x - 1.0, 1.0 - 2.0 * px.y / size.y);
        let inv = self.view_proj(size.x / size.y).inverse();
        let a = inv * Vec4::new(ndc.x, ndc.y, 0.0, 1.0);
        let b = inv * Vec4::new(ndc.x, ndc.y, 1.0, 1.0);
        let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
        (self.eye(), (b - a).normalize())
    }

    /// Where world point `p` lands in a `size` viewport (pixels, origin top left), if in front.
    pub fn project(&self, p: Vec3, size: Vec2) -> Option<Vec2> {
        let c = self.view_proj(size.x / size.y) * p.extend(1.0);
        (c.w > 0.0).then(|| {
            let n = c.truncate() / c.w;
            Vec2::new((n.x + 1.0) * 0.5 * size.x, (1.0 - n.y) * 0.5 * size.y)
        })
    }

    /// Orbits by a mouse motion of `d` pixels.
    pub fn orbit(&mut self, d: Vec2) {
        self.yaw -= 0.008 * d.x;
        self.pitch = (self.pitch + 0.008 * d.y).clamp(-1.5, 1.5);
    }

    /// Pans by a mouse motion of `d` pixels in a viewport `height` pixels high.
    pub fn pan(&mut self, d: Vec2, height: f32) {
        let fwd = (self.target - self.eye()).normalize();
        let right = fwd.cross(Vec3::Y).normalize_or_zero();
        let up = right.cross(fwd);
        let k = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height.max(1.0);
        self.target += k * (-d.x * right + d.y * up);
    }

    /// Zooms by `steps` wheel steps (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * (-0.12 * steps).exp()).max(1e-3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_through_a_projected_point_passes_through_it() {
        let c = Camera::fit(Vec3::new(-5.0, 0.0, -5.0), Vec3::new(5.0, 3.0, 5.0));
        let size = Vec2::new(800.0, 600.0);
        for p in [
            Vec3::ZERO,
            Vec3::new(2.0, 1.0, -3.0),
            Vec3::new(-4.0, 0.5, 4.0),
        ] {
            let px = c.project(p, size).unwrap();
            let (o, d) = c.ray(px, size);
            let t = (p - o).dot(d);
            assert!((o + t * d - p).length() < 1e-3 * c.distance, "{p}");
        }
        // The target is at the centre.
        let m = c.project(c.target, size).unwrap();
        assert!((m - 0.5 * size).length() < 1e-2);
    }

    #[test]
    fn camera_text_parses_or_says_why_not() {
        let d = Camera::fit(Vec3::ZERO, Vec3::ONE);
        let c = Camera::parse("90, 30, 12", &d).unwrap();
        assert!((c.yaw - 90f32.to_radians()).abs() < 1e-6 && c.distance == 12.0);
        assert_eq!(c.target, d.target);
        let c = Camera::parse("0,10,5,1,2,3", &d).unwrap();
        assert_eq!(c.target, Vec3::new(1.0, 2.0, 3.0));
        assert!(matches!(
            Camera::parse("1,2", &d),
            Err(CameraError::Format(_))
        ));
        assert!(matches!(
            Camera::parse("a,b,c", &d),
            Err(CameraError::Format(_))
        ));
        assert!(matches!(
            Camera::parse("0,95,3", &d),
            Err(CameraError::Range(..))
        ));
        assert!(matches!(
            Camera::parse("0,10,-3", &d),
            Err(CameraError::Range(..))
        ));
    }
}
