//! Narrow phase: where two bodies touch, from an analytic sphere–sphere test or parry's
//! contact and contact-manifold queries.

use super::body::glue::from_parry;
use super::body::parry::math::Pose;
use super::body::parry::query::{self, ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use super::body::RigidBody;
use super::math::Vector;
use std::borrow::Cow;

/// One contact point between bodies `a` and `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Point half-way between the two surfaces, m.
    pub point: Vector,
    /// Unit normal from `a` towards `b`.
    pub normal: Vector,
    /// Signed separation along the normal: negative when the bodies overlap, m.
    pub distance: f64,
}

/// `body` where its periodic image shifted by `offset` lies (borrowed as it is when the
/// offset is zero): what the narrow phase of a pair that meets across a periodic boundary
/// tests against.
pub fn image_of(body: &RigidBody, offset: Vector) -> Cow<'_, RigidBody> {
    if offset == Vector::zeros() {
        return Cow::Borrowed(body);
    }
    let mut image = body.clone();
    image.state.com += offset;
    Cow::Owned(image)
}

/// Deepest contact between `a` and `b` within `prediction` (one point; used by the soft model,
/// whose shapes touch at a single point). Spheres are handled analytically.
pub fn deepest_contact(a: &RigidBody, b: &RigidBody, prediction: f64) -> Option<ContactPoint> {
    if let (Some(ra), Some(rb)) = (a.shape.ball_radius(), b.shape.ball_radius()) {
        return ball_ball(&a.state.com, ra, &b.state.com, rb, prediction);
    }
    if let Some(found) = super::round_pairs::round_pair_contact(a, b, prediction) {
        return found;
    }
    if let (Some(r), Some((p, n))) = (a.shape.ball_radius(), half_space_plane(b)) {
        return ball_plane(&a.state.com, r, &p, &n, prediction);
    }
    if let (Some((p, n)), Some(r)) = (half_space_plane(a), b.shape.ball_radius()) {
        return ball_plane(&b.state.com, r, &p, &n, prediction).map(flipped);
    }
    if is_half_space(b) && !is_half_space(a) {
        return deepest_contact(b, a, prediction).map(flipped);
    }
    let c = query::contact(&a.parry_pose(), a.shape.parry(), &b.parry_pose(), b.shape.parry(), prediction).ok()??;
    let (p1, p2) = (from_parry(c.point1), from_parry(c.point2));
    Some(ContactPoint { point: 0.5 * (p1 + p2), normal: from_parry(c.normal1), distance: c.dist })
}

/// Whether the body is a half-space. parry 0.31 answers shape–half-space queries wrongly when
/// the half-space is the second shape (the depth comes out as if the normal were reversed;
/// measured in this module's tests), so queries always put the half-space first.
fn is_half_space(body: &RigidBody) -> bool {
    matches!(body.shape.shape(), super::body::Shape::HalfSpace { .. })
}

/// Point and outward unit normal of a half-space body's boundary plane, in the world frame.
fn half_space_plane(body: &RigidBody) -> Option<(Vector, Vector)> {
    match body.shape.shape() {
        super::body::Shape::HalfSpace { normal } => Some((body.origin(), body.state.rotation * normal)),
        _ => None,
    }
}

/// Contact of a ball of radius `r` at `x` with the half-space behind the plane through `p` of
/// outward normal `n`: distance `(x − p)·n − r`, normal from the ball to the plane (−n).
#[inline]
fn ball_plane(x: &Vector, r: f64, p: &Vector, n: &Vector, prediction: f64) -> Option<ContactPoint> {
    let height = (x - p).dot(n);
    let distance = height - r;
    (distance <= prediction).then(|| ContactPoint { point: x - n * (r + 0.5 * distance), normal: -n, distance })
}

/// The same contact seen from the other body.
fn flipped(c: ContactPoint) -> ContactPoint {
    ContactPoint { normal: -c.normal, ..c }
}

/// Contact between spheres (discs in 2D) of radii `ra`, `rb` centred at `xa`, `xb` (4.31).
#[inline]
pub fn ball_ball(xa: &Vector, ra: f64, xb: &Vector, rb: f64, prediction: f64) -> Option<ContactPoint> {
    let d = xb - xa;
    let dist2 = d.norm_squared();
    let reach = ra + rb + prediction;
    if dist2 > reach * reach {
        return None;
    }
    let dist = dist2.sqrt();
    let normal = if dist > 0.0 { d / dist } else { Vector::from_fn(|k, _| if k == 0 { 1.0 } else { 0.0 }) };
    let distance = dist - ra - rb;
    Some(ContactPoint { point: xa + normal * (ra + 0.5 * distance), normal, distance })
}

/// Reusable buffers for manifold queries.
#[derive(Default)]
pub struct ManifoldScratch {
    manifolds: Vec<ContactManifold<(), ()>>,
}

fn world(pose: &Pose, sub: Option<&Pose>, p: super::body::parry::math::Vector) -> Vector {
    let p = match sub {
        Some(s) => s.transform_point(p),
        None => p,
    };
    from_parry(pose.transform_point(p))
}

fn world_vector(pose: &Pose, sub: Option<&Pose>, v: super::body::parry::math::Vector) -> Vector {
    let v = match sub {
        Some(s) => s.transform_vector(v),
        None => v,
    };
    from_parry(pose.transform_vector(v))
}

/// Every contact point between `a` and `b` within `prediction` (parry's contact manifolds:
/// up to 2 points per face pair in 2D, more in 3D), appended to `out`. Spheres are analytic.
pub fn manifold_contacts(
    a: &RigidBody,
    b: &RigidBody,
    prediction: f64,
    scratch: &mut ManifoldScratch,
    out: &mut Vec<ContactPoint>,
) {
    if let (Some(ra), Some(rb)) = (a.shape.ball_radius(), b.shape.ball_radius()) {
        out.extend(ball_ball(&a.state.com, ra, &b.state.com, rb, prediction));
        return;
    }
    let ball_and_plane =
        (a.shape.ball_radius().is_some() && is_half_space(b)) || (is_half_space(a) && b.shape.ball_radius().is_some());
    if let Some(found) = super::round_pairs::round_pair_contact(a, b, prediction) {
        out.extend(found);
        return;
    }
    if ball_and_plane {
        out.extend(deepest_contact(a, b, prediction));
        return;
    }
    if is_half_space(b) && !is_half_space(a) {
        let start = out.len();
        manifold_contacts(b, a, prediction, scratch, out);
        out[start..].iter_mut().for_each(|c| *c = flipped(*c));
        return;
    }
    let (pa, pb) = (a.parry_pose(), b.parry_pose());
    let pos12 = pa.inv_mul(&pb);
    scratch.manifolds.clear();
    let mut workspace = None;
    let found = DefaultQueryDispatcher.contact_manifolds(
        &pos12,
        a.shape.parry(),
        b.shape.parry(),
        prediction,
        &mut scratch.manifolds,
        &mut workspace,
    );
    if found.is_err() {
        // No manifold for this pair of shapes: fall back to the deepest point.
        out.extend(deepest_contact(a, b, prediction));
        return;
    }
    for m in &scratch.manifolds {
        let (s1, s2) = (m.subshape_pos1(), m.subshape_pos2());
        let normal = world_vector(&pa, s1, m.local_n1);
        let norm = normal.norm();
        if norm.is_nan() || norm <= 0.0 {
            continue;
        }
        let normal = normal / norm;
        for c in &m.points {
            let p1 = world(&pa, s1, c.local_p1);
            // local_p2 is in the frame of shape 2 (or its subshape).
            let p2 = {
                let p = match s2 {
                    Some(s) => s.transform_point(c.local_p2),
                    None => c.local_p2,
                };
                from_parry(pb.transform_point(p))
            };
            if c.dist <= prediction {
                out.push(ContactPoint { point: 0.5 * (p1 + p2), normal, distance: c.dist });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::body::math::Rotation;
    use super::super::body::{BodyShape, Motion, Shape};
    use super::*;
    use std::sync::Arc;

    fn ball(radius: f64, at: Vector) -> RigidBody {
        let shape = Arc::new(BodyShape::new(Shape::Ball { radius }).unwrap());
        RigidBody::new(shape, at, Rotation::identity(), Some(1000.0), None, Motion::Dynamic).unwrap()
    }

    fn plane(normal: Vector, at: Vector) -> RigidBody {
        let shape = Arc::new(BodyShape::new(Shape::HalfSpace { normal }).unwrap());
        RigidBody::new(shape, at, Rotation::identity(), None, None, Motion::Fixed).unwrap()
    }

    /// Ball against half-spaces of many orientations, in both argument orders, by both
    /// queries: distance = (x − p)·n − r, normal from the first body to the second.
    #[test]
    fn ball_against_half_space_in_both_orders() {
        let r = 0.05;
        let mut scratch = ManifoldScratch::default();
        for k in 0..24 {
            let angle = k as f64 * 0.37;
            let mut n = Vector::zeros();
            n[0] = angle.cos();
            n[super::super::math::DIM - 1] = angle.sin();
            let p = n * 0.01;
            for offset in [0.03, 0.055, -0.02] {
                let x = p + n * offset;
                let (b, w) = (ball(r, x), plane(n, p));
                let exact = offset - r;
                let c = deepest_contact(&b, &w, 0.1).unwrap();
                assert!((c.distance - exact).abs() < 1e-12, "{k} {offset}: {c:?}");
                assert!((c.normal + n).norm() < 1e-12, "normal from ball to plane: {c:?}");
                let c = deepest_contact(&w, &b, 0.1).unwrap();
                assert!((c.distance - exact).abs() < 1e-12 && (c.normal - n).norm() < 1e-12, "{c:?}");
                let mut out = Vec::new();
                manifold_contacts(&b, &w, 0.1, &mut scratch, &mut out);
                assert_eq!(out.len(), 1);
                assert!((out[0].distance - exact).abs() < 1e-12 && (out[0].normal + n).norm() < 1e-12, "{out:?}");
            }
        }
    }
}
