//! Tests of the 3D body surface elements: the integral identities the fluid coupling needs,
//! placement on the surface, sizes and bad input.

use super::*;

fn body(shape: Shape) -> BodyShape {
    BodyShape::new(shape).unwrap()
}

fn hull(points: &[[f64; 3]]) -> BodyShape {
    body(Shape::ConvexHull { points: points.iter().map(|p| Vector::new(p[0], p[1], p[2])).collect() })
}

/// Deterministic pseudo-random numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The closed shapes of the tests, whether they are flat-faced, and their exact surface areas.
fn solids() -> Vec<(&'static str, BodyShape, bool, f64)> {
    let mut rng = Lcg(11);
    let cloud: Vec<[f64; 3]> = (0..40).map(|_| [rng.next(), 0.8 * rng.next(), 0.6 * rng.next() + 0.2]).collect();
    let disc_area = |rc: f64, r: f64| 2.0 * PI * rc * rc + 2.0 * PI * r * (PI * rc + 2.0 * r);
    let mut shapes = vec![
        ("ball", body(Shape::Ball { radius: 0.5 }), false, PI),
        ("box", body(Shape::Cuboid { half_extents: Vector::new(0.5, 0.25, 0.125) }), true, 1.75),
        ("cylinder", body(Shape::Cylinder { half_height: 0.5, radius: 0.25 }), false, 0.625 * PI),
        ("flat cylinder", body(Shape::Cylinder { half_height: 0.1, radius: 0.8 }), false, 1.6 * PI),
        ("capsule", body(Shape::Capsule { half_height: 0.5, radius: 0.25 }), false, 0.75 * PI),
        ("stubby capsule", body(Shape::Capsule { half_height: 0.02, radius: 0.5 }), false, 1.04 * PI),
        ("floe", body(Shape::DilatedDisc { core_radius: 1.0, border_radius: 0.25 }), false, disc_area(1.0, 0.25)),
        ("round disc", body(Shape::DilatedDisc { core_radius: 0.3, border_radius: 0.3 }), false, disc_area(0.3, 0.3)),
        ("pea", body(Shape::DilatedDisc { core_radius: 0.02, border_radius: 0.5 }), false, disc_area(0.02, 0.5)),
        ("disc ball", body(Shape::DilatedDisc { core_radius: 0.0, border_radius: 0.5 }), false, PI),
        ("tetrahedron", hull(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), true, 0.0),
        (
            "wedge",
            hull(&[[0., 0., 0.], [1., 0., 0.], [0., 0.5, 0.], [1., 0.5, 0.], [0., 0., 0.4], [1., 0., 0.4]]),
            true,
            0.0,
        ),
        (
            "octahedron",
            hull(&[[1., 0., 0.], [-1., 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.], [0., 0., -1.]]),
            true,
            0.0,
        ),
        ("cloud hull", hull(&cloud), true, 0.0),
    ];
    // Hull areas from parry's triangulation of its faces.
    for (_, b, _, area) in shapes.iter_mut().filter(|s| s.3 == 0.0) {
        let (v, t) = b.surface_mesh(3, 1.0);
        *area = t
            .iter()
            .map(|[i, j, k]| 0.5 * (v[*j as usize] - v[*i as usize]).cross(&(v[*k as usize] - v[*i as usize])).norm())
            .sum();
    }
    shapes
}

/// Spacings from the body's size down to a thirtieth of it, including awkward ratios.
const DIVISORS: [f64; 6] = [1.0, 2.3, 5.0, 7.7, 13.0, 30.0];

/// (a)–(c), and the buoyancy in a pressure field along a few random directions: with
/// `P = −ρ g (d·x)` the force is `−Σ s P n = ρ g V d`, i.e. `Σ s (d·x) n = V d`.
#[test]
fn closed_surfaces_integrate_linear_fields_exactly() {
    let mut rng = Lcg(3);
    for (name, b, flat, _) in solids() {
        let v = b.unit_mass_properties().unwrap().volume;
        let tol = if flat { 1e-12 } else { 1e-9 };
        for k in DIVISORS {
            let e = b.surface_elements(b.characteristic_size() / k).unwrap();
            let err = e.identity_errors(v);
            assert!(err[0] < 1e-12 && err[1] < tol && err[2] < tol, "{name}, size/{k}: (a), (b), (c) = {err:?}");
            for _ in 0..3 {
                let d = Vector::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5).normalize();
                let f: Vector =
                    e.position.iter().zip(&e.normal).zip(&e.size).map(|((x, n), s)| n * (d.dot(x) * s)).sum();
                assert!((f - d * v).norm() < tol * v, "{name}, size/{k}: buoyancy {f:?} along {d:?}, V = {v}");
            }
        }
    }
}

#[test]
fn total_sizes_are_the_surface_areas() {
    for (name, b, _, area) in solids() {
        for k in DIVISORS {
            let total = b.surface_elements(b.characteristic_size() / k).unwrap().total_size();
            assert!((total / area - 1.0).abs() < 1e-12, "{name}, size/{k}: {total} vs {area}");
        }
    }
}

/// Signed distance to the surface and outward normal there, for the analytic shapes; for
/// flat-faced ones the distance of the element to the supporting plane of its own normal.
fn distance_and_normal(b: &BodyShape, x: &Vector, n: &Vector) -> (f64, Vector) {
    let radial = |x: &Vector, q: Vector, r: f64| ((x - q).norm() - r, (x - q).normalize());
    match b.shape() {
        Shape::Ball { radius } => radial(x, Vector::zeros(), *radius),
        Shape::Capsule { half_height: h, radius } => radial(x, Vector::new(0.0, 0.0, x.z.clamp(-h, *h)), *radius),
        Shape::DilatedDisc { core_radius, border_radius } => {
            let rho = x.xy().norm();
            let scale = if rho > *core_radius { core_radius / rho } else { 1.0 };
            radial(x, Vector::new(x.x * scale, x.y * scale, 0.0), *border_radius)
        }
        Shape::Cylinder { half_height: h, radius } => {
            let (side, cap) = (x.xy().norm() - radius, x.z.abs() - h);
            if side > cap {
                (side, Vector::new(x.x, x.y, 0.0).normalize())
            } else {
                (cap, Vector::new(0.0, 0.0, x.z.signum()))
            }
        }
        _ => {
            let (v, _) = b.surface_mesh(3, 1.0);
            let support = v.iter().map(|p| p.dot(n)).fold(f64::MIN, f64::max);
            (x.dot(n) - support, *n)
        }
    }
}

#[test]
fn elements_lie_on_the_surface_with_outward_normals() {
    for (name, b, flat, _) in solids() {
        let size = b.characteristic_size();
        let e = b.surface_elements(size / 7.7).unwrap();
        let c = b.unit_mass_properties().unwrap().local_com;
        for k in 0..e.len() {
            let (x, n) = (e.position[k], e.normal[k]);
            let (d, want) = distance_and_normal(&b, &x, &n);
            assert!(d.abs() < 1e-12 * size, "{name}: element {k} at {x:?} is {d} off the surface");
            assert!((n - want).norm() < 1e-12, "{name}: element {k} has normal {n:?}, not {want:?}");
            // On a supporting plane and inside: on the face (the distances of the analytic
            // shapes say as much already).
            let inside = b.parry().contains_local_point(super::super::glue::to_parry(&(c + (x - c) * (1.0 - 1e-9))));
            assert!(inside || !flat, "{name}: element {k} at {x:?} is outside");
        }
    }
}

#[test]
fn sizes_follow_the_spacing_and_counts_scale() {
    for (name, b, _, _) in solids() {
        let size = b.characteristic_size();
        // A face smaller than (0.3 s)² is one element of its own size.
        let smallest_face = b.parry().as_convex_polyhedron().map_or(f64::INFINITY, |h| {
            let (p, adjacent) = (h.points(), h.vertices_adj_to_face());
            let face_area = |first: u32, count: u32| {
                let v: Vec<_> = (first..first + count).map(|i| from_parry(p[adjacent[i as usize] as usize])).collect();
                (0..v.len()).map(|i| v[i].cross(&v[(i + 1) % v.len()])).sum::<Vector>().norm() * 0.5
            };
            h.faces()
                .iter()
                .map(|f| face_area(f.first_vertex_or_edge, f.num_vertices_or_edges))
                .fold(f64::INFINITY, f64::min)
        });
        for k in DIVISORS {
            let s = size / k;
            let e = b.surface_elements(s).unwrap();
            let (lo, hi) =
                e.size.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &a| (lo.min(a.sqrt() / s), hi.max(a.sqrt() / s)));
            // The stubby capsule's side is lower than the spacing; everything else keeps
            // √area within 0.3–1.5 spacings.
            let floor = if name == "stubby capsule" { 0.0 } else { 0.3f64.min(smallest_face.sqrt() / s * 0.999) };
            assert!(hi <= 1.5 && lo >= floor, "{name}, size/{k}: √sizes {lo}–{hi} spacings");
        }
        let coarse = b.surface_elements(size / 10.0).unwrap().len() as f64;
        let fine = b.surface_elements(size / 20.0).unwrap().len() as f64;
        assert!((fine / coarse - 4.0).abs() < 0.6, "{name}: {coarse} then {fine} elements");
    }
}

/// Curved shapes of random proportions (aspect ratios up to 100) at random spacings: exact
/// sums and areas, and `√size` within 0.3–1.5 spacings wherever the surface allows it (the
/// side of a capsule lower than a third of the spacing is a strip of its own height).
#[test]
fn curved_shapes_of_any_proportions_stay_exact() {
    let mut rng = Lcg(5);
    for trial in 0..120 {
        let (p, q) = (10f64.powf(2.0 * rng.next() - 1.0), 10f64.powf(2.0 * rng.next() - 1.0));
        let (shape, area) = match trial % 4 {
            0 => (Shape::Ball { radius: p }, 4.0 * PI * p * p),
            1 => (Shape::Cylinder { half_height: p, radius: q }, 4.0 * PI * p * q + 2.0 * PI * q * q),
            2 => (Shape::Capsule { half_height: p, radius: q }, 4.0 * PI * p * q + 4.0 * PI * q * q),
            _ => (
                Shape::DilatedDisc { core_radius: p * (trial % 3) as f64, border_radius: q },
                2.0 * PI * (p * (trial % 3) as f64).powi(2) + 2.0 * PI * q * (PI * p * (trial % 3) as f64 + 2.0 * q),
            ),
        };
        let b = body(shape.clone());
        let v = b.unit_mass_properties().unwrap().volume;
        // At most about 10⁵ elements, to keep the test quick.
        let s = (b.characteristic_size() / (1.0 + 29.0 * rng.next())).max((area / 1e5).sqrt());
        let e = b.surface_elements(s).unwrap();
        let err = e.identity_errors(v);
        assert!(err[0] < 1e-12 && err[1] < 1e-9 && err[2] < 1e-9, "{shape:?}, s = {s}: {err:?}");
        assert!((e.total_size() / area - 1.0).abs() < 1e-11, "{shape:?}, s = {s}: area {} vs {area}", e.total_size());
        let low_side = matches!(shape, Shape::Capsule { half_height, .. } if 2.0 * half_height < s / 3.0);
        for &a in &e.size {
            assert!(a.sqrt() <= 1.5 * s && (a.sqrt() >= 0.3 * s || low_side), "{shape:?}, s = {s}: size {a}");
        }
    }
}

#[test]
fn bad_spacings_are_errors_that_name_the_value() {
    let b = body(Shape::DilatedDisc { core_radius: 1.0, border_radius: 0.1 });
    for s in [0.0, -0.1, f64::NAN, f64::INFINITY, 0.21, 1e-6] {
        let err = b.surface_elements(s).unwrap_err();
        assert!(err.contains(&format!("{s}")), "{s}: {err}");
    }
    assert!(b.surface_elements(0.2).is_ok(), "a spacing equal to the thickness is allowed");
}

#[test]
fn meshes_follow_the_fluid_convention_and_half_spaces_are_errors() {
    let v = vec![Vector::zeros(), Vector::new(1.0, 0.0, 0.0), Vector::new(0.0, 1.0, 0.0)];
    let e = body(Shape::TriMesh { vertices: v, indices: vec![[0, 1, 2]] }).surface_elements(0.1).unwrap();
    assert_eq!(e.len(), 225, "longest edge √2: n = 15, as floe-sph's wall_shapes::triangle");
    assert!((e.total_size() - 0.5).abs() < 1e-12);
    let centroid = e.position.iter().sum::<Vector>() / e.len() as f64;
    assert!((centroid - Vector::new(1.0 / 3.0, 1.0 / 3.0, 0.0)).norm() < 1e-12);
    assert!(e.normal.iter().all(|n| *n == Vector::z()), "(b − a) × (c − a)");
    // A closed mesh, wound outward, is exact like any flat-faced body.
    let cube = body(Shape::Cuboid { half_extents: Vector::new(0.5, 0.3, 0.2) });
    let (v, t) = cube.surface_mesh(3, 1.0);
    let mesh = body(Shape::TriMesh { vertices: v, indices: t });
    let err = mesh.surface_elements(0.05).unwrap().identity_errors(0.24);
    assert!(err.iter().all(|&x| x < 1e-12), "{err:?}");
    let err = body(Shape::HalfSpace { normal: Vector::z() }).surface_elements(0.1).unwrap_err();
    assert!(err.contains("wall"), "{err}");
}

/// Element counts at spacing = smallest size / 20, √size range, and the worst relative errors
/// of (a)–(c) over all spacings of the tests
/// (`cargo test -p floe-body -- --ignored --nocapture report`).
#[test]
#[ignore = "prints a table"]
fn report() {
    for (name, b, _, _) in solids() {
        let v = b.unit_mass_properties().unwrap().volume;
        let size = b.characteristic_size();
        let mut worst = [0.0f64; 3];
        let (mut lo_all, mut hi_all) = (f64::MAX, 0.0f64);
        for k in DIVISORS {
            let e = b.surface_elements(size / k).unwrap();
            let err = e.identity_errors(v);
            (0..3).for_each(|i| worst[i] = worst[i].max(err[i]));
            e.size
                .iter()
                .for_each(|a| (lo_all, hi_all) = (lo_all.min(a.sqrt() * k / size), hi_all.max(a.sqrt() * k / size)));
        }
        let s = size / 20.0;
        let t = std::time::Instant::now();
        let e = b.surface_elements(s).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let (lo, hi) =
            e.size.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &a| (lo.min(a.sqrt() / s), hi.max(a.sqrt() / s)));
        println!(
            "{name:>14}: {:7} elements at size/20 (size {size:.3}, √sizes {lo:.2}–{hi:.2} s, {ms:.1} ms, any spacing {lo_all:.2}–{hi_all:.2}); \
             max errors (a) {:.1e} (b) {:.1e} (c) {:.1e}",
            e.len(),
            worst[0],
            worst[1],
            worst[2]
        );
    }
}
