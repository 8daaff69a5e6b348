//! The validated scene: objects, faces and its area lights.

use rustc_hash::FxHashMap as HashMap;

use glam::DVec3;

use crate::geom::polygon;
use crate::geom::predicates::Sign;
use crate::geom::tolerances::Tolerances;
use crate::model::desc::SceneDesc;
use crate::model::error::{SceneError, TransformError};
use crate::model::validate::check_polygon;
use crate::model::{AreaLight, Face, FaceId, Object, ObjectId};

mod light_view;

pub(crate) use light_view::LightView;

/// A validated scene. Built with [`Scene::try_new`]; every face is finite, planar, convex and
/// non-degenerate, and there is at least one light, every one valid.
#[derive(Clone, Debug)]
pub struct Scene {
    objects: Vec<Object>,
    faces: Vec<Face>,
    lights: Vec<AreaLight>,
    tolerances: Tolerances,
    bounds: (DVec3, DVec3),
    /// Per light, which faces it reaches and which objects it is clear of.
    lit: Vec<LightFlags>,
}

/// What depends on one light: per face, whether the light is (at least partly) strictly in
/// front of it; per object, whether the light lies outside its bounding box.
#[derive(Clone, Debug, Default)]
struct LightFlags {
    receives: Vec<bool>,
    clear: Vec<bool>,
}

impl Scene {
    /// Validates `desc` with the default tolerances.
    pub fn try_new(desc: &SceneDesc) -> Result<Scene, SceneError> {
        Scene::try_with_tolerances(desc, Tolerances::default())
    }

    /// Validates `desc` with the given tolerances.
    pub fn try_with_tolerances(desc: &SceneDesc, tol: Tolerances) -> Result<Scene, SceneError> {
        if desc.lights.is_empty() {
            return Err(SceneError::NoLight);
        }
        let lights = desc
            .lights
            .iter()
            .enumerate()
            .map(|(i, d)| check_light(i, d, &tol))
            .collect::<Result<Vec<_>, _>>()?;
        let mut objects = Vec::with_capacity(desc.objects.len());
        let mut faces = Vec::new();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for v in lights.iter().flat_map(|l| &l.vertices) {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        for (oi, od) in desc.objects.iter().enumerate() {
            let first_face = faces.len() as u32;
            let (object_faces, closed) =
                checked_faces(od, ObjectId(oi as u32), &tol, (&mut lo, &mut hi))?;
            let face_count = object_faces.len() as u32;
            faces.extend(object_faces);
            objects.push(Object {
                name: od.name.clone(),
                first_face,
                face_count,
                is_static: od.is_static,
                closed,
                transform: glam::DAffine3::IDENTITY,
                removed: false,
            });
        }
        let lit = vec![LightFlags::default(); lights.len()];
        let mut scene = Scene {
            objects,
            faces,
            lights,
            tolerances: tol,
            bounds: (lo, hi),
            lit,
        };
        scene.update_receiving((0..scene.faces.len() as u32).map(FaceId));
        for o in 0..scene.objects.len() {
            scene.update_light_clear(ObjectId(o as u32));
        }
        Ok(scene)
    }

    /// Whether each light is clear of object `id` (outside its bounding box).
    fn update_light_clear(&mut self, id: ObjectId) {
        let obj = &self.objects[id.0 as usize];
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for f in obj.face_ids() {
            let (a, b) = polygon::bounds(&self.faces[f.0 as usize].vertices);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let overlap = |l: &AreaLight| {
            let (llo, lhi) = polygon::bounds(&l.vertices);
            llo.x <= hi.x
                && llo.y <= hi.y
                && llo.z <= hi.z
                && lhi.x >= lo.x
                && lhi.y >= lo.y
                && lhi.z >= lo.z
        };
        let o = id.0 as usize;
        for (l, flags) in self.lights.iter().zip(&mut self.lit) {
            if flags.clear.len() <= o {
                flags.clear.resize(o + 1, true);
            }
            flags.clear[o] = !overlap(l);
        }
    }

    /// Which lights reach each of `faces` (a removed object's faces none).
    fn update_receiving(&mut self, faces: impl Iterator<Item = FaceId>) {
        let eps = self.tolerances.on_plane_rel * self.size();
        for f in faces {
            let face = &self.faces[f.0 as usize];
            let removed = self.objects[face.object.0 as usize].removed;
            for (l, flags) in self.lights.iter().zip(&mut self.lit) {
                if flags.receives.len() < self.faces.len() {
                    flags.receives.resize(self.faces.len(), false);
                }
                flags.receives[f.0 as usize] = !removed
                    && l.vertices.iter().any(|v| {
                        Sign::with_tolerance(face.plane.distance(*v), eps) == Sign::Positive
                    });
            }
        }
    }

    /// Adds an object (validated like the scene's own); its id is returned. On error nothing
    /// changes.
    pub fn try_insert_object(
        &mut self,
        od: &crate::model::desc::ObjectDesc,
    ) -> Result<ObjectId, SceneError> {
        let tol = self.tolerances;
        let oi = self.objects.len();
        let (mut lo, mut hi) = self.bounds;
        let (faces, closed) = checked_faces(od, ObjectId(oi as u32), &tol, (&mut lo, &mut hi))?;
        let first_face = self.faces.len() as u32;
        let n = faces.len() as u32;
        self.faces.extend(faces);
        self.objects.push(Object {
            name: od.name.clone(),
            first_face,
            face_count: n,
            is_static: od.is_static,
            closed,
            transform: glam::DAffine3::IDENTITY,
            removed: false,
        });
        self.bounds = (lo, hi);
        let id = ObjectId(oi as u32);
        self.update_receiving(self.objects[oi].face_ids());
        self.update_light_clear(id);
        Ok(id)
    }

    /// Removes an object: it keeps its id and faces but takes no part in shadows any more.
    /// Removing it again is an error.
    pub fn remove_object(&mut self, id: ObjectId) -> Result<(), TransformError> {
        let obj = self
            .objects
            .get_mut(id.0 as usize)
            .filter(|o| !o.removed)
            .ok_or(TransformError::UnknownObject(id.0))?;
        obj.removed = true;
        let ids: Vec<FaceId> = obj.face_ids().collect();
        self.update_receiving(ids.into_iter());
        Ok(())
    }

    /// Moves object `id` to `transform` (relative to its rest position): its faces are
    /// recomputed; the scene's bounds grow to hold them. A static, removed or unknown object,
    /// or a transform [`check_transform`] refuses, is an error, and then nothing changes.
    pub fn try_set_transform(
        &mut self,
        id: ObjectId,
        transform: glam::DAffine3,
    ) -> Result<(), TransformError> {
        let obj = self
            .objects
            .get(id.0 as usize)
            .filter(|o| !o.removed)
            .ok_or(TransformError::UnknownObject(id.0))?;
        if obj.is_static {
            return Err(TransformError::Static(obj.name.clone()));
        }
        check_transform(&obj.name, &transform)?;
        let ids: Vec<FaceId> = obj.face_ids().collect();
        let (mut lo, mut hi) = self.bounds;
        for &f in &ids {
            let face = &mut self.faces[f.0 as usize];
            face.vertices = face
                .rest
                .iter()
                .map(|p| transform.transform_point3(*p))
                .collect();
            let n = polygon::newell_normal(&face.vertices);
            face.area = 0.5 * n.length();
            face.plane = crate::geom::polygon::Plane::from_point_normal(
                polygon::centroid_of_vertices(&face.vertices),
                n / (2.0 * face.area),
            );
            face.diameter = polygon::diameter(&face.vertices);
            let (flo, fhi) = polygon::bounds(&face.vertices);
            lo = lo.min(flo);
            hi = hi.max(fhi);
        }
        self.objects[id.0 as usize].transform = transform;
        self.bounds = (lo, hi);
        self.update_light_clear(id);
        self.update_receiving(ids.into_iter());
        Ok(())
    }

    /// Replaces light `index` (moved, resized, turned, dimmed), validated like the scene's
    /// own: which faces receive light is recomputed. On error nothing changes. A
    /// discontinuity mesh of this scene must then be rebuilt
    /// ([`crate::DiscontinuityMesh::rebuild`]).
    pub fn try_set_light(
        &mut self,
        index: usize,
        desc: &crate::model::desc::LightDesc,
    ) -> Result<(), SceneError> {
        let count = self.lights.len();
        if index >= count {
            return Err(SceneError::NoSuchLight { index, count });
        }
        self.lights[index] = check_light(index, desc, &self.tolerances)?;
        let (mut lo, mut hi) = self.bounds;
        for v in &self.lights[index].vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        self.bounds = (lo, hi);
        self.update_receiving((0..self.faces.len() as u32).map(FaceId));
        for o in 0..self.objects.len() {
            self.update_light_clear(ObjectId(o as u32));
        }
        Ok(())
    }

    /// Light `index` as a description (what [`Scene::try_set_light`] takes).
    ///
    /// # Panics
    /// If there is no such light.
    pub fn light_desc(&self, index: usize) -> crate::model::desc::LightDesc {
        let l = &self.lights[index];
        crate::model::desc::LightDesc {
            vertices: l.vertices.clone(),
            radiance: l.radiance,
            color: l.color,
        }
    }

    /// The scene as light `index` lights it, borrowed: what each light's discontinuity mesh
    /// reads.
    ///
    /// # Panics
    /// If there is no such light.
    pub(crate) fn light_view(&self, index: usize) -> LightView<'_> {
        assert!(index < self.lights.len(), "no light {index}");
        LightView::new(self, index)
    }

    /// The tolerances of its shadow computations ([`Tolerances::shadows`] of its size).
    pub(crate) fn shadow_tolerances(&self) -> crate::geom::tolerances::ShadowTolerances {
        self.tolerances.shadows(self.size())
    }

    /// The tolerances of scan-converting its penumbrae ([`Tolerances::scanning`] of its
    /// size).
    pub(crate) fn scan_tolerances(&self) -> crate::geom::tolerances::ShadowTolerances {
        self.tolerances.scanning(self.size())
    }

    /// For tests: a 6 x 6 floor at y = 0 and `objects` under a square light of half-side
    /// `half` 3 above it, facing down, of radiance 10.
    #[cfg(test)]
    pub(crate) fn under_square_light(
        objects: Vec<crate::model::desc::ObjectDesc>,
        half: f64,
    ) -> Scene {
        use crate::model::desc::{LightDesc, ObjectDesc};
        let mut all = vec![ObjectDesc::square_floor(3.0)];
        all.extend(objects);
        Scene::try_new(&SceneDesc {
            objects: all,
            lights: vec![LightDesc::rectangle(
                DVec3::new(0.0, 3.0, 0.0),
                DVec3::new(half, 0.0, 0.0),
                DVec3::new(0.0, 0.0, half),
                10.0,
            )],
        })
        .unwrap()
    }

    /// All faces, grouped by object.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// One face.
    pub fn face(&self, id: FaceId) -> &Face {
        &self.faces[id.0 as usize]
    }

    /// All objects.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// One object.
    pub fn object(&self, id: ObjectId) -> &Object {
        &self.objects[id.0 as usize]
    }

    /// The object with this name, if any.
    pub fn object_by_name(&self, name: &str) -> Option<ObjectId> {
        self.objects
            .iter()
            .position(|o| o.name == name)
            .map(|i| ObjectId(i as u32))
    }

    /// The first light (the only one in a scene with one light; each light's mesh is built
    /// on a scene that has that light alone).
    pub fn light(&self) -> &AreaLight {
        &self.lights[0]
    }

    /// Every area light, in the description's order.
    pub fn lights(&self) -> &[AreaLight] {
        &self.lights
    }

    /// The tolerances the scene was validated with.
    pub fn tolerances(&self) -> &Tolerances {
        &self.tolerances
    }

    /// Axis-aligned bounds of all faces and the light.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.bounds
    }

    /// Diagonal of [`Scene::bounds`]: the length scale for scale-relative tolerances.
    pub fn size(&self) -> f64 {
        (self.bounds.1 - self.bounds.0).length()
    }

    /// Whether some light is (at least partly) strictly in front of face `id`, so that it can
    /// receive light (never a removed object's face).
    pub fn receives(&self, id: FaceId) -> bool {
        self.lit.iter().any(|l| l.receives[id.0 as usize])
    }

    /// Ids of the faces that can receive light (from some light).
    pub fn receivers(&self) -> impl Iterator<Item = FaceId> + '_ {
        (0..self.faces.len() as u32)
            .map(FaceId)
            .filter(|&f| self.receives(f))
    }

    /// Whether object `id`'s back faces may be dropped as occluders: it is closed and every
    /// light lies outside its bounding box (a light inside or through a solid is seen through
    /// its back faces).
    pub fn culls_back_faces(&self, id: ObjectId) -> bool {
        self.objects[id.0 as usize].closed && self.lit.iter().all(|l| l.clear[id.0 as usize])
    }
}

/// Validates light `index`.
fn check_light(
    index: usize,
    d: &crate::model::desc::LightDesc,
    tol: &Tolerances,
) -> Result<AreaLight, SceneError> {
    let checked =
        check_polygon(&d.vertices, tol).map_err(|error| SceneError::Light { index, error })?;
    if !(d.radiance.is_finite() && d.radiance > 0.0) {
        return Err(SceneError::LightRadiance {
            index,
            radiance: d.radiance,
        });
    }
    Ok(AreaLight {
        vertices: d.vertices.clone(),
        plane: checked.plane,
        area: checked.area,
        radiance: d.radiance,
        color: d.color,
    })
}

/// The faces of object `id` (described by `od`) validated, with their solids and neighbours
/// marked, and whether the object is closed; `lo`, `hi` grown to hold them.
fn checked_faces(
    od: &crate::model::desc::ObjectDesc,
    id: ObjectId,
    tol: &Tolerances,
    (lo, hi): (&mut DVec3, &mut DVec3),
) -> Result<(Vec<Face>, bool), SceneError> {
    let mut faces = Vec::with_capacity(od.faces.len());
    for (fi, fd) in od.faces.iter().enumerate() {
        let c = check_polygon(&fd.vertices, tol).map_err(|error| SceneError::Face {
            object: od.name.clone(),
            face: fi,
            error,
        })?;
        let (flo, fhi) = polygon::bounds(&fd.vertices);
        *lo = lo.min(flo);
        *hi = hi.max(fhi);
        faces.push(Face {
            rest: fd.vertices.clone(),
            vertices: fd.vertices.clone(),
            plane: c.plane,
            area: c.area,
            diameter: c.diameter,
            object: id,
            albedo: fd.albedo,
            solid: None,
            twins: Vec::new(),
            fans: Vec::new(),
        });
    }
    let closed = is_closed(&faces);
    mark_convex_solids(&mut faces, tol);
    mark_neighbours(&mut faces);
    Ok((faces, closed))
}

/// Sets [`Face::solid`] on the faces of one object: its edge-connected parts (edges matched
/// on exact coordinates at rest) that are closed and convex are numbered in face order.
/// Affine maps keep a solid convex, so this is decided once, at rest.
fn mark_convex_solids(faces: &mut [Face], tol: &Tolerances) {
    let key = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    // Union-find over faces sharing an undirected edge.
    let mut parent: Vec<usize> = (0..faces.len()).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut first: HashMap<([u64; 3], [u64; 3]), usize> = HashMap::default();
    for (i, f) in faces.iter().enumerate() {
        let n = f.rest.len();
        for k in 0..n {
            let (a, b) = (key(f.rest[k]), key(f.rest[(k + 1) % n]));
            let e = if a < b { (a, b) } else { (b, a) };
            let j = *first.entry(e).or_insert(i);
            let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
            parent[ri] = rj;
        }
    }
    // Parts in the order of their first face.
    let mut index: HashMap<usize, usize> = HashMap::default();
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for i in 0..faces.len() {
        let r = find(&mut parent, i);
        let k = *index.entry(r).or_insert_with(|| {
            parts.push(Vec::new());
            parts.len() - 1
        });
        parts[k].push(i);
    }
    let mut next = 0;
    for members in parts {
        let part: Vec<Face> = members.iter().map(|&i| faces[i].clone()).collect();
        if is_closed(&part) && is_convex(&part, tol) {
            for &i in &members {
                faces[i].solid = Some(next);
            }
            next += 1;
        }
    }
}

/// Sets [`Face::twins`] and [`Face::fans`] on the faces of one object (edges matched on exact
/// coordinates at rest; affine maps keep the topology).
fn mark_neighbours(faces: &mut [Face]) {
    let key = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    // Per directed edge (its ends' coordinates), the faces and edge indices running along it.
    type Ends = ([u64; 3], [u64; 3]);
    let mut directed: HashMap<Ends, Vec<(u32, u32)>> = HashMap::default();
    for (i, f) in faces.iter().enumerate() {
        let n = f.rest.len();
        for k in 0..n {
            let e = (key(f.rest[k]), key(f.rest[(k + 1) % n]));
            directed.entry(e).or_default().push((i as u32, k as u32));
        }
    }
    // The face and edge running the other way along edge `k` of face `i`, if it is the one.
    let twin = |i: usize, k: usize| -> Option<(u32, u32)> {
        let f = &faces[i];
        let n = f.rest.len();
        let (a, b) = (key(f.rest[k]), key(f.rest[(k + 1) % n]));
        match (directed.get(&(a, b)), directed.get(&(b, a))) {
            (Some(same), Some(back)) if same.len() == 1 && back.len() == 1 => Some(back[0]),
            _ => None,
        }
    };
    let mut all = Vec::with_capacity(faces.len());
    for i in 0..faces.len() {
        let n = faces[i].rest.len();
        let twins: Vec<Option<u32>> = (0..n).map(|k| twin(i, k).map(|t| t.0)).collect();
        // Around corner k: the edge leaving it in face j is edge m of j; its twin runs into
        // the corner, which is the next corner of the twin face.
        let fans: Vec<Option<Vec<u32>>> = (0..n)
            .map(|k| {
                let (mut j, mut m) = (i, k);
                let mut fan = Vec::new();
                for _ in 0..64 {
                    let (t, e) = twin(j, m)?;
                    fan.push(t);
                    if t as usize == i {
                        return Some(fan);
                    }
                    j = t as usize;
                    m = (e as usize + 1) % faces[j].rest.len();
                }
                None
            })
            .collect();
        all.push((twins, fans));
    }
    for (f, (twins, fans)) in faces.iter_mut().zip(all) {
        f.twins = twins;
        f.fans = fans;
    }
}

/// No vertex of `faces` lies in front of any face's plane (beyond the on-plane tolerance
/// of their size): with [`is_closed`], a convex solid with outward faces.
fn is_convex(faces: &[Face], tol: &Tolerances) -> bool {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for f in faces {
        let (a, b) = polygon::bounds(&f.rest);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    // Each corner once (a closed part repeats every corner in three faces or more).
    let key = |v: &DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    let mut corners: Vec<DVec3> = faces.iter().flat_map(|f| f.rest.iter().copied()).collect();
    corners.sort_by_key(key);
    corners.dedup_by_key(|v| key(v));
    // Plus the f32 noise of the coordinates: a rotated cube read from a file has faces flat to
    // only about 1e-7 of its coordinates.
    let eps = crate::geom::tolerances::CONVEX_SOLID_SLACK * tol.on_plane_rel * (hi - lo).length()
        + tol.f32_noise_rel * polygon::max_abs_coordinate(&corners);
    faces
        .iter()
        .all(|f| corners.iter().all(|v| f.plane.distance(*v) <= eps))
}

/// Every directed edge `a -> b` (matched on exact coordinates) has exactly one twin `b -> a`.
fn is_closed(faces: &[Face]) -> bool {
    if faces.len() < 4 {
        return false;
    }
    let key = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    let mut edges: HashMap<([u64; 3], [u64; 3]), i32> = HashMap::default();
    for f in faces {
        let n = f.vertices.len();
        for i in 0..n {
            let a = key(f.vertices[i]);
            let b = key(f.vertices[(i + 1) % n]);
            *edges.entry((a, b)).or_default() += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &count)| count == 1 && edges.get(&(b, a)) == Some(&1))
}

/// Whether `transform` can place an object (named `name` in the error): finite, and neither
/// flattening nor mirroring it. [`Scene::try_set_transform`] checks this first.
pub fn check_transform(name: &str, transform: &glam::DAffine3) -> Result<(), TransformError> {
    let m = transform.matrix3;
    if !(transform.translation.is_finite() && m.is_finite()) {
        return Err(TransformError::NotFinite(name.to_string()));
    }
    let det = m.determinant();
    let scale = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
    if !(det > crate::geom::tolerances::TRANSFORM_DET_REL * scale && scale > 0.0) {
        return Err(TransformError::Degenerate {
            object: name.to_string(),
            determinant: det,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::desc::{FaceDesc, LightDesc, ObjectDesc};

    fn light() -> LightDesc {
        LightDesc::rectangle(
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.5),
            10.0,
        )
    }

    #[test]
    fn refused_transforms_change_nothing() {
        let desc = SceneDesc {
            objects: vec![
                ObjectDesc::quad(
                    "floor",
                    [DVec3::ZERO, DVec3::Z, DVec3::new(1.0, 0.0, 1.0), DVec3::X],
                )
                .fixed(),
                ObjectDesc::cuboid("box", DVec3::splat(0.2), DVec3::splat(0.4)),
            ],
            lights: vec![light()],
        };
        let mut s = Scene::try_new(&desc).unwrap();
        let (floor, cube) = (ObjectId(0), ObjectId(1));
        let faces: Vec<Vec<DVec3>> = s.faces().iter().map(|f| f.vertices.clone()).collect();
        let up = glam::DAffine3::from_translation(DVec3::Y);
        assert!(matches!(
            s.try_set_transform(floor, up),
            Err(TransformError::Static(_))
        ));
        let nan = glam::DAffine3::from_translation(DVec3::NAN);
        assert!(matches!(
            s.try_set_transform(cube, nan),
            Err(TransformError::NotFinite(_))
        ));
        let flat = glam::DAffine3::from_scale(DVec3::new(1.0, 0.0, 1.0));
        assert!(matches!(
            s.try_set_transform(cube, flat),
            Err(TransformError::Degenerate { .. })
        ));
        let mirror = glam::DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        assert!(matches!(
            s.try_set_transform(cube, mirror),
            Err(TransformError::Degenerate { .. })
        ));
        assert!(matches!(
            s.try_set_transform(ObjectId(7), up),
            Err(TransformError::UnknownObject(7))
        ));
        let now: Vec<Vec<DVec3>> = s.faces().iter().map(|f| f.vertices.clone()).collect();
        assert_eq!(faces, now);
        s.remove_object(cube).unwrap();
        assert!(s.remove_object(cube).is_err(), "removed twice");
        assert!(
            s.try_set_transform(cube, up).is_err(),
            "a removed object moved"
        );
    }

    #[test]
    fn a_box_is_closed_and_a_card_is_not() {
        let mut bottomless = ObjectDesc::cuboid("bottomless", DVec3::ZERO, DVec3::ONE);
        bottomless.faces.remove(2);
        let desc = SceneDesc {
            objects: vec![
                ObjectDesc::cuboid("box", DVec3::ZERO, DVec3::ONE),
                ObjectDesc::quad(
                    "card",
                    [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 0.0, 1.0), DVec3::Z],
                ),
                bottomless,
            ],
            lights: vec![light()],
        };
        let s = Scene::try_new(&desc).unwrap();
        assert!(s.objects()[0].closed);
        assert!(!s.objects()[1].closed);
        assert!(!s.objects()[2].closed);
        // The light points down (-y): the box's top receives, its bottom does not.
        let top = s.face(FaceId(3));
        assert!(top.plane.normal.y > 0.9 && s.receives(FaceId(3)));
        assert!(!s.receives(FaceId(2)));
        assert!(s.light().plane.normal.y < -0.99);
    }

    #[test]
    fn errors_name_the_object_and_face() {
        let mut bad = ObjectDesc::cuboid("crate", DVec3::ZERO, DVec3::ONE);
        bad.faces[4].vertices[1].x = f64::INFINITY;
        let desc = SceneDesc {
            objects: vec![bad],
            lights: vec![light()],
        };
        let e = Scene::try_new(&desc).unwrap_err();
        assert!(matches!(&e, SceneError::Face { object, face: 4, .. } if object == "crate"));
        assert!(e.to_string().contains("'crate' face 4"), "{e}");

        let none = SceneDesc {
            objects: vec![],
            lights: vec![],
        };
        assert_eq!(Scene::try_new(&none).unwrap_err(), SceneError::NoLight);

        let mut degenerate = light();
        degenerate.vertices[2] = degenerate.vertices[1];
        degenerate.vertices[3] = degenerate.vertices[0];
        let desc = SceneDesc {
            objects: vec![],
            lights: vec![degenerate],
        };
        assert!(matches!(
            Scene::try_new(&desc),
            Err(SceneError::Light {
                error: PolygonError::ZeroArea { .. },
                ..
            })
        ));
        let mut dark = light();
        dark.radiance = f64::NAN;
        let desc = SceneDesc {
            objects: vec![ObjectDesc {
                name: "x".into(),
                faces: vec![FaceDesc::new(vec![DVec3::ZERO, DVec3::X, DVec3::Z])],
                is_static: false,
            }],
            lights: vec![dark],
        };
        assert!(matches!(
            Scene::try_new(&desc),
            Err(SceneError::LightRadiance { .. })
        ));
    }

    use crate::model::error::PolygonError;
}
