//! Tests of the 2D body surface elements: the integral identities the fluid coupling needs,
//! placement on the outline, sizes and bad input.

use super::*;

fn body(shape: Shape) -> BodyShape {
    BodyShape::new(shape).unwrap()
}

/// The closed shapes of the tests, with their smallest sizes.
fn solids() -> Vec<(&'static str, BodyShape)> {
    vec![
        ("disc", body(Shape::Ball { radius: 0.5 })),
        ("rectangle", body(Shape::Cuboid { half_extents: Vector::new(0.5, 0.25) })),
        ("capsule", body(Shape::Capsule { half_height: 0.5, radius: 0.25 })),
        ("stubby capsule", body(Shape::Capsule { half_height: 0.05, radius: 0.7 })),
        (
            "wedge",
            body(Shape::ConvexHull {
                points: vec![Vector::new(-0.25, 0.1443), Vector::new(0.25, 0.1443), Vector::new(0.0, -0.2887)],
            }),
        ),
        (
            "pentagon",
            body(Shape::ConvexHull {
                points: vec![
                    Vector::new(0.3, 0.1),
                    Vector::new(1.2, 0.0),
                    Vector::new(1.5, 0.8),
                    Vector::new(0.7, 1.3),
                    Vector::new(0.1, 0.9),
                    Vector::new(0.6, 0.6), // inside: not a vertex of the hull
                ],
            }),
        ),
    ]
}

/// Spacings from the body's size down to a fiftieth of it, including awkward ratios.
const DIVISORS: [f64; 6] = [1.0, 2.3, 5.0, 7.7, 20.0, 50.0];

#[test]
fn closed_outlines_integrate_linear_fields_exactly() {
    for (name, b) in solids() {
        let v = b.unit_mass_properties().unwrap().volume;
        for k in DIVISORS {
            let e = b.surface_elements(b.characteristic_size() / k).unwrap();
            let err = e.identity_errors(v);
            assert!(err.iter().all(|&x| x < 1e-12), "{name}, size/{k}: (a), (b), (c) = {err:?}");
            // The buoyancy in P = −ρ g z: Σ s z n = V e_z (the second row of the moment).
            let buoyancy: Vector = e.position.iter().zip(&e.normal).zip(&e.size).map(|((x, n), s)| n * x.y * *s).sum();
            assert!((buoyancy - Vector::new(0.0, v)).norm() < 1e-12 * v, "{name}: buoyancy {buoyancy:?}, V = {v}");
        }
    }
}

/// Signed distance to the outline and outward normal at the nearest point, for the analytic
/// shapes; for polygons, the distance of the element to its supporting line.
fn distance_and_normal(shape: &Shape, x: &Vector, n: &Vector, b: &BodyShape) -> (f64, Vector) {
    match shape {
        Shape::Ball { radius } => (x.norm() - radius, x.normalize()),
        Shape::Capsule { half_height, radius } => {
            let q = Vector::new(0.0, x.y.clamp(-half_height, *half_height));
            ((x - q).norm() - radius, (x - q).normalize())
        }
        _ => {
            let hull = b.parry().as_convex_polygon().map(|p| p.points().to_vec());
            let points: Vec<Vector> = match (hull, shape) {
                (Some(p), _) => p.iter().map(|p| Vector::new(p.x, p.y)).collect(),
                (None, Shape::Cuboid { half_extents: e }) => {
                    vec![Vector::new(-e.x, -e.y), Vector::new(e.x, -e.y), *e, Vector::new(-e.x, e.y)]
                }
                _ => unreachable!(),
            };
            // On the supporting line of its own normal: the normal is that of the edge the
            // element is on, and points out (being on the boundary is checked through parry).
            let support = points.iter().map(|p| p.dot(n)).fold(f64::MIN, f64::max);
            (x.dot(n) - support, *n)
        }
    }
}

#[test]
fn elements_lie_on_the_outline_with_outward_normals() {
    for (name, b) in solids() {
        let size = b.characteristic_size();
        let e = b.surface_elements(size / 7.7).unwrap();
        for k in 0..e.len() {
            let (d, n) = distance_and_normal(b.shape(), &e.position[k], &e.normal[k], &b);
            assert!(d.abs() < 1e-12 * size, "{name}: element {k} at {:?} is {d} off the outline", e.position[k]);
            assert!((e.normal[k] - n).norm() < 1e-12, "{name}: element {k} has normal {:?}, not {n:?}", e.normal[k]);
            assert!((e.normal[k].norm() - 1.0).abs() < 1e-15);
        }
        // Inside (or on) the shape: parry's point test, with a tolerance for the boundary.
        for x in &e.position {
            let c = b.unit_mass_properties().unwrap().local_com;
            let inside = |y: Vector| b.parry().contains_local_point(super::super::glue::to_parry(&y));
            assert!(inside(c + (x - c) * (1.0 - 1e-12)), "{name}: {x:?} is outside");
        }
    }
}

#[test]
fn sizes_follow_the_spacing_and_counts_scale() {
    for (name, b) in solids() {
        let size = b.characteristic_size();
        for k in DIVISORS {
            let s = size / k;
            let e = b.surface_elements(s).unwrap();
            let (lo, hi) = e.size.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            // The capsule's short sides and the pentagon's short edge are features of the
            // shape, shorter than the spacing; everything else keeps within 0.3–1.5 spacings.
            let short_feature = name == "stubby capsule";
            assert!(hi <= 1.5 * s && (lo >= 0.3 * s || short_feature), "{name}, size/{k}: sizes {lo}–{hi}, s = {s}");
        }
        // Exact lengths, except on a capsule's arcs (see `capsule`): O((s/r)²) there.
        let exact = match b.shape() {
            Shape::Capsule { half_height, radius } => 4.0 * half_height + 2.0 * PI * radius,
            Shape::Ball { radius } => 2.0 * PI * radius,
            _ => b
                .surface_mesh(3, 1.0)
                .1
                .iter()
                .map(|[i, j]| (b.surface_mesh(3, 1.0).0[*i as usize] - b.surface_mesh(3, 1.0).0[*j as usize]).norm())
                .sum(),
        };
        for k in DIVISORS {
            let total = b.surface_elements(size / k).unwrap().total_size();
            let tol =
                if let Shape::Capsule { radius, .. } = b.shape() { 0.1 * (size / k / radius).powi(2) } else { 1e-12 };
            assert!((total / exact - 1.0).abs() < tol, "{name}, size/{k}: length {total} vs {exact}");
        }
        let coarse = b.surface_elements(size / 10.0).unwrap().len() as f64;
        let fine = b.surface_elements(size / 20.0).unwrap().len() as f64;
        assert!((fine / coarse - 2.0).abs() < 0.2, "{name}: {coarse} then {fine} elements");
    }
}

#[test]
fn bad_spacings_are_errors_that_name_the_value() {
    let b = body(Shape::Ball { radius: 0.5 });
    for s in [0.0, -0.1, f64::NAN, f64::INFINITY, 1.01, 1e-12] {
        let err = b.surface_elements(s).unwrap_err();
        assert!(err.contains(&format!("{s}")), "{s}: {err}");
    }
    assert!(b.surface_elements(1.0).is_ok(), "a spacing equal to the diameter is allowed");
}

#[test]
fn walls_polylines_follow_the_fluid_convention_and_half_planes_are_errors() {
    let b =
        body(Shape::Polyline { vertices: vec![Vector::new(0.0, 0.0), Vector::new(2.0, 0.0), Vector::new(2.0, 1.0)] });
    let e = b.surface_elements(0.1).unwrap();
    assert_eq!(e.len(), 30);
    assert!((e.total_size() - 3.0).abs() < 1e-12);
    for k in 0..e.len() {
        let want = if e.position[k].y == 0.0 { Vector::new(0.0, 1.0) } else { Vector::new(-1.0, 0.0) };
        assert_eq!(e.normal[k], want, "left of the direction of travel");
    }
    let err = body(Shape::HalfSpace { normal: Vector::new(0.0, 1.0) }).surface_elements(0.1).unwrap_err();
    assert!(err.contains("wall"), "{err}");
}

/// Element counts at spacing = smallest size / 20 and the worst relative errors of (a)–(c)
/// over all spacings of the tests (`cargo test -p floe-body -- --ignored --nocapture report`).
#[test]
#[ignore = "prints a table"]
fn report() {
    for (name, b) in solids() {
        let v = b.unit_mass_properties().unwrap().volume;
        let size = b.characteristic_size();
        let mut worst = [0.0f64; 3];
        let (mut lo_all, mut hi_all) = (f64::MAX, 0.0f64);
        for k in DIVISORS {
            let e = b.surface_elements(size / k).unwrap();
            let err = e.identity_errors(v);
            (0..3).for_each(|i| worst[i] = worst[i].max(err[i]));
            e.size.iter().for_each(|x| (lo_all, hi_all) = (lo_all.min(x * k / size), hi_all.max(x * k / size)));
        }
        let e = b.surface_elements(size / 20.0).unwrap();
        let s = size / 20.0;
        if let Shape::Capsule { half_height, radius } = b.shape() {
            for k in DIVISORS {
                let arcs = b.surface_elements(size / k).unwrap().total_size() - 4.0 * half_height;
                println!("{name:>16}: size/{k}: arcs' length / 2πr − 1 = {:.1e}", arcs / (2.0 * PI * radius) - 1.0);
            }
        }
        let (lo, hi) = e.size.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &x| (lo.min(x / s), hi.max(x / s)));
        println!(
            "{name:>16}: {:6} elements at size/20 (size {size}, sizes {lo:.2}–{hi:.2} s, any spacing {lo_all:.2}–{hi_all:.2}); \
             max errors (a) {:.1e} (b) {:.1e} (c) {:.1e}",
            e.len(),
            worst[0],
            worst[1],
            worst[2]
        );
    }
}
