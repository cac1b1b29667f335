//! Dilated circular discs (Hopkins 1996): the rigid-body shape of a 3D ice floe.
//!
//! A *dilated disc* is the Minkowski sum of a flat circular **core** disc of radius `R_c`
//! (`core_radius`) with a ball of radius `r` (`border_radius`): a slab of thickness `2r` and
//! outer radius `R_c + r` whose rim is half a torus. As for Hopkins' (1996) dilated elements, the
//! contact between two such bodies reduces to the distance between their cores minus `2r`. See
//! Hopkins (1996) and the thesis, §4.7 and §6.2.4.
//!
//! # Conventions
//!
//! The frame of this module has its origin at the centre of mass (the centre of the core) and
//! the axis of symmetry along its local **y** axis, so that the core lies in its x–z plane: the
//! convention of parry's `Cylinder` / `RoundCylinder`, so that [`DilatedDisc::parry_shape`] needs
//! no extra rotation. (`Shape::DilatedDisc` in `shape.rs`, whose axis is the body's local z,
//! turns this frame by +90° about x.)
//!
//! # Mass properties
//!
//! Parry's mass properties of a `RoundCylinder` are those of the inner cylinder alone (the border
//! radius is ignored; with the near-zero half height used here they are essentially zero), so
//! [`DilatedDisc::volume`], [`DilatedDisc::mass`] and [`DilatedDisc::principal_inertia`] are
//! computed in closed form; the derivations are in their documentation.
//!
//! # Contacts through parry
//!
//! [`DilatedDisc::parry_shape`] is the equivalent parry shape. The tests below measure how exact
//! `parry3d_f64::query::contact` (GJK, then EPA when penetrating) is for it (parry 0.31.1):
//!
//! * stacked parallel discs (face on face), a rim on a face (any tilt, including a disc standing
//!   on its edge): exact to rounding, `≲ 1e-13 (R_c + r)`, apart from the known `≤ 0.41 h`
//!   support overestimate of the shape itself (see [`DilatedDisc::parry_shape`]);
//! * coplanar discs with identical orientations, rims overlapping by up to `1.5 r`, and rim
//!   against rim out of plane: within `1e-10 (R_c + r)`; deeper coplanar overlaps come out too
//!   shallow (by `1e-6 r` at `1.8 r`, `2e-3 r` at `1.99 r`, and up to `0.13 r` at `D = 2R_c`,
//!   where the radial and the axial directions are equally deep);
//! * **not robust in the configuration floes meet most, coplanar discs turned about their axes
//!   by random angles**: 1–4 % of the rim-overlapping pairs and 1–2 % of the core-overlapping
//!   pairs come back wrong by `O(r)`, most of them with a depth of about **zero**, the others off
//!   by a few percent (when GJK stops on a segment or triangle through the origin, EPA's
//!   "stuck" test accepts the zero-distance starting faces at once);
//! * generic random poses with penetrating rims: accurate, typically `≲ 1e-8 r` (the shape's own
//!   overestimate), `1e-6 r` at worst;
//! * separated pairs within the prediction distance (GJK only): errors up to `1e-6 r` for
//!   metre-sized discs but `1e-2 r` for centimetre-sized ones (parry's tolerances are partly
//!   absolute).
//!
//! GJK on the bare flat cores (`query::distance` between two `Cylinder::new(0.0, R_c)`) is no
//! better: it always *over*-estimates the core distance, by up to `4e-5 r` for a unit disc and
//! `1e-2 r` for a centimetre one. An exact dilated-disc contact therefore needs floe's own
//! core-to-core (disc–disc) distance; the survey test prints all these statistics.

use super::parry::shape::SharedShape;
use std::f64::consts::PI;

/// Half height of the inner parry cylinder of [`DilatedDisc::parry_shape`], relative to the
/// outer radius `R_c + r`.
///
/// Parry accepts a zero half height (its `Cylinder::new` only asserts that the value is not
/// negative), but its EPA then fails systematically for coplanar discs whose cores overlap: it
/// reports a depth of 0 instead of `2r` (the inner Minkowski difference is flat, GJK stops on a
/// simplex through the origin and EPA accepts it at once). A relative half height of `1e-13`
/// already cures that for unit-sized bodies; `1e-9` keeps it cured down to bodies of size about
/// `1e-3` (parry's tolerances are partly absolute), while the shape error it introduces stays
/// below `(√2 − 1) · 1e-9 (R_c + r)`, see [`DilatedDisc::parry_shape`]. The sporadic failures for
/// discs turned about their axes (module documentation) do not depend on this value (tried from
/// `1e-10` to `1e-6`).
pub const PARRY_HALF_HEIGHT_REL: f64 = 1e-9;

/// A dilated circular disc: a flat core disc of radius [`core_radius`](Self::core_radius) in the
/// local x–z plane, dilated by a ball of radius [`border_radius`](Self::border_radius).
///
/// Its axis of symmetry is the local y axis; its thickness is `2 border_radius` and its outer
/// radius `core_radius + border_radius`. A zero core radius gives a ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DilatedDisc {
    /// Radius `R_c ≥ 0` of the flat core disc.
    pub core_radius: f64,
    /// Radius `r > 0` of the dilating ball: half the thickness, and the radius of the rounded rim.
    pub border_radius: f64,
}

impl DilatedDisc {
    /// Creates a dilated disc of core radius `core_radius` (`R_c`) and border radius
    /// `border_radius` (`r`).
    ///
    /// # Errors
    ///
    /// Returns a message naming the offending value if either value is not finite, if
    /// `border_radius ≤ 0` or if `core_radius < 0`. `core_radius = 0` is allowed (a ball).
    pub fn new(core_radius: f64, border_radius: f64) -> Result<Self, String> {
        if !core_radius.is_finite() {
            return Err(format!("dilated disc: core_radius must be finite, got {core_radius}"));
        }
        if !border_radius.is_finite() {
            return Err(format!("dilated disc: border_radius must be finite, got {border_radius}"));
        }
        if core_radius < 0.0 {
            return Err(format!("dilated disc: core_radius must be ≥ 0, got {core_radius}"));
        }
        if border_radius <= 0.0 {
            return Err(format!("dilated disc: border_radius must be > 0, got {border_radius}"));
        }
        Ok(Self { core_radius, border_radius })
    }

    /// Outer radius `R_c + r` (the radius of the bounding cylinder and of the bounding sphere).
    pub fn outer_radius(&self) -> f64 {
        self.core_radius + self.border_radius
    }

    /// Exact volume.
    ///
    /// Split the solid into the cylinder of radius `R_c` and height `2r`, of volume `2π R_c² r`,
    /// and the rim: the solid of revolution of the half disc `u ≥ 0, u² + y² ≤ r²` (`u = ρ − R_c`,
    /// area `π r²/2`, centroid at `u = 4r/(3π)`) about the y axis. By Pappus' theorem the rim has
    /// volume `2π (R_c + 4r/(3π)) · π r²/2 = π² R_c r² + (4/3) π r³`, hence
    ///
    /// ```text
    /// V = 2π R_c² r + π² R_c r² + (4/3) π r³ = π r (2 R_c² + π R_c r + (4/3) r²).
    /// ```
    ///
    /// With `R_c = 0` this is the ball `(4/3) π r³`; with `r ≪ R_c` the thin disc `2π R_c² r`.
    pub fn volume(&self) -> f64 {
        let (rc, r) = (self.core_radius, self.border_radius);
        PI * r * (2.0 * rc * rc + PI * rc * r + 4.0 / 3.0 * r * r)
    }

    /// Mass `density · V` for a uniform volumetric `density` (see [`volume`](Self::volume)).
    pub fn mass(&self, density: f64) -> f64 {
        density * self.volume()
    }

    /// Principal moments of inertia `(I_axis, I_diameter)` about the centre of mass, for a uniform
    /// volumetric `density`: `I_axis` about the symmetry axis (local y), `I_diameter` about any
    /// diameter of the core (local x or z).
    ///
    /// With `ρ` the distance to the axis, `I_axis = density ∫ ρ² dV` and, since `∫ x² dV = ∫ z² dV
    /// = ½ ∫ ρ² dV` by symmetry, `I_diameter = density (½ ∫ ρ² dV + ∫ y² dV)`.
    ///
    /// *Cylinder* (radius `R_c`, height `2r`): `∫ ρ² dV = π R_c⁴ r` and `∫ y² dV = (2/3) π R_c² r³`.
    ///
    /// *Rim* (half disc `u ≥ 0, u² + y² ≤ r²` revolved, `ρ = R_c + u`, `dV = 2π ρ du dy`): with the
    /// half-disc moments `∫ 1 = π r²/2`, `∫ u = 2r³/3`, `∫ u² = π r⁴/8`, `∫ u³ = 4r⁵/15`,
    /// `∫ y² = π r⁴/8` and `∫ u y² = 2r⁵/15`,
    ///
    /// ```text
    /// ∫ ρ² dV = 2π ∫ (R_c + u)³ = π (π R_c³ r² + 4 R_c² r³ + (3π/4) R_c r⁴ + (8/15) r⁵),
    /// ∫ y² dV = 2π ∫ (R_c + u) y² = π ((π/4) R_c r⁴ + (4/15) r⁵).
    /// ```
    ///
    /// Summing,
    ///
    /// ```text
    /// I_axis     = density π r (R_c⁴ + π R_c³ r + 4 R_c² r² + (3π/4) R_c r³ + (8/15) r⁴),
    /// I_diameter = density π r (R_c⁴/2 + (π/2) R_c³ r + (8/3) R_c² r² + (5π/8) R_c r³ + (8/15) r⁴).
    /// ```
    ///
    /// With `R_c = 0` both are the ball's `(8/15) π density r⁵ = (2/5) m r²`. With `ε = r/R_c → 0`
    /// they tend to the thin disc's `m R_c²/2` and `m R_c²/4`, both with relative deviation
    /// `(π/2) ε + O(ε²)`.
    pub fn principal_inertia(&self, density: f64) -> (f64, f64) {
        let (rc, r) = (self.core_radius, self.border_radius);
        let (rc2, r2) = (rc * rc, r * r);
        let i_axis = rc2 * rc2 + PI * rc2 * rc * r + 4.0 * rc2 * r2 + 0.75 * PI * rc * r2 * r + 8.0 / 15.0 * r2 * r2;
        let i_diameter = 0.5 * rc2 * rc2
            + 0.5 * PI * rc2 * rc * r
            + 8.0 / 3.0 * rc2 * r2
            + 0.625 * PI * rc * r2 * r
            + 8.0 / 15.0 * r2 * r2;
        let scale = density * PI * r;
        (scale * i_axis, scale * i_diameter)
    }

    /// Half height, radius and border radius of the parry `RoundCylinder` used by
    /// [`parry_shape`](Self::parry_shape).
    fn parry_round_cylinder_parameters(&self) -> (f64, f64, f64) {
        let half_height = (PARRY_HALF_HEIGHT_REL * self.outer_radius()).min(0.5 * self.border_radius);
        (half_height, self.core_radius + half_height, self.border_radius - half_height)
    }

    /// The equivalent parry shape, axis along local y, for collision queries (not for mass
    /// properties: parry ignores the border radius there).
    ///
    /// A zero core radius gives `SharedShape::ball(r)`, for which parry's queries are analytic.
    /// Otherwise this is `SharedShape::round_cylinder(h, R_c + h, r − h)` with the tiny half height
    /// `h = `[`PARRY_HALF_HEIGHT_REL`]` · (R_c + r)`: parry accepts `h = 0`, but its EPA then
    /// reports zero depth for coplanar discs with overlapping cores (see
    /// [`PARRY_HALF_HEIGHT_REL`]). Shifting `h` from the border radius to the core radius keeps
    /// the thickness `2r` and the outer radius `R_c + r` exact: the support function in a unit
    /// direction `n` is `R_c |n_⊥| + r` for the ideal shape and
    /// `(R_c + h)|n_⊥| + h |n_y| + r − h` for this one, larger by `h (|n_⊥| + |n_y| − 1) ∈
    /// [0, (√2 − 1) h]`, exact along the axis and in the plane of the core.
    pub fn parry_shape(&self) -> SharedShape {
        if self.core_radius == 0.0 {
            return SharedShape::ball(self.border_radius);
        }
        let (half_height, radius, border_radius) = self.parry_round_cylinder_parameters();
        SharedShape::round_cylinder(half_height, radius, border_radius)
    }
}

#[cfg(test)]
mod tests {
    use super::super::parry::math::{Pose, Vector};
    use super::super::parry::query::{contact, distance};
    use super::super::parry::shape::Cylinder;
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn disc(core_radius: f64, border_radius: f64) -> DilatedDisc {
        DilatedDisc::new(core_radius, border_radius).unwrap()
    }

    fn rel_err(got: f64, want: f64) -> f64 {
        ((got - want) / want).abs()
    }

    /// Composite Simpson rule with `2 · pairs` intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, pairs: usize) -> f64 {
        let h = 0.5 * (b - a) / pairs as f64;
        let mut sum = f(a) + f(b);
        for k in 0..pairs {
            sum += 4.0 * f(a + h * (2 * k + 1) as f64);
        }
        for k in 1..pairs {
            sum += 2.0 * f(a + h * (2 * k) as f64);
        }
        sum * h / 3.0
    }

    /// `(V, ∫ ρ² dV, ∫ y² dV)` by quadrature in cylindrical coordinates, independent of the
    /// closed forms: the solid is `|y| ≤ h(ρ)` with `h = r` for `ρ ≤ R_c` and
    /// `h = √(r² − (ρ − R_c)²)` on the rim, so with `dV = 2π ρ dρ dy`, the y integrals being
    /// `∫ dy = 2h` and `∫ y² dy = 2h³/3`. The rim uses `ρ = R_c + r sin θ`, `θ ∈ [0, π/2]`
    /// (`h = r cos θ`, `dρ = r cos θ dθ`), which removes the square-root endpoint singularity so
    /// that Simpson's rule converges at its full fourth order.
    fn quadrature_moments(d: &DilatedDisc) -> (f64, f64, f64) {
        let (rc, r) = (d.core_radius, d.border_radius);
        let n = 2000;
        let core = |w: fn(f64, f64) -> f64| simpson(|rho| 2.0 * PI * rho * w(rho, r), 0.0, rc, n);
        let rim = |w: fn(f64, f64) -> f64| {
            simpson(
                |t| {
                    let (rho, h) = (rc + r * t.sin(), r * t.cos());
                    2.0 * PI * rho * w(rho, h) * r * t.cos()
                },
                0.0,
                FRAC_PI_2,
                n,
            )
        };
        let vol: fn(f64, f64) -> f64 = |_, h| 2.0 * h;
        let rho2: fn(f64, f64) -> f64 = |rho, h| rho * rho * 2.0 * h;
        let y2: fn(f64, f64) -> f64 = |_, h| 2.0 * h * h * h / 3.0;
        (core(vol) + rim(vol), core(rho2) + rim(rho2), core(y2) + rim(y2))
    }

    #[test]
    fn new_validates_its_arguments() {
        assert!(DilatedDisc::new(1.0, 0.1).is_ok());
        assert!(DilatedDisc::new(0.0, 0.1).is_ok());
        for (rc, r, name) in [
            (f64::NAN, 0.1, "core_radius"),
            (f64::INFINITY, 0.1, "core_radius"),
            (-1.0, 0.1, "core_radius"),
            (1.0, f64::NAN, "border_radius"),
            (1.0, f64::NEG_INFINITY, "border_radius"),
            (1.0, 0.0, "border_radius"),
            (1.0, -0.1, "border_radius"),
        ] {
            let err = DilatedDisc::new(rc, r).unwrap_err();
            assert!(err.contains(name), "{err}");
            let bad = if name == "core_radius" { rc } else { r };
            assert!(err.contains(&format!("{bad}")), "{err}");
        }
    }

    #[test]
    fn volume_and_inertia_match_quadrature() {
        let density = 917.0;
        for (rc, r) in [(1.0, 0.1), (1.0, 1.0), (0.3, 2.0), (25.0, 0.4), (1.0, 1e-3), (1e-3, 1.0), (0.0, 0.7)] {
            let d = disc(rc, r);
            let (vol, rho2, y2) = quadrature_moments(&d);
            let (i_axis, i_diameter) = d.principal_inertia(density);
            let errs = [
                rel_err(d.volume(), vol),
                rel_err(d.mass(density), density * vol),
                rel_err(i_axis, density * rho2),
                rel_err(i_diameter, density * (0.5 * rho2 + y2)),
            ];
            assert!(errs.iter().all(|&e| e < 1e-10), "R_c = {rc}, r = {r}: relative errors {errs:?}");
        }
    }

    #[test]
    fn zero_core_radius_is_a_ball() {
        for r in [1e-3, 0.5, 1.0, 7.0] {
            let (d, density) = (disc(0.0, r), 2.5);
            let m = density * 4.0 / 3.0 * PI * r.powi(3);
            assert!(rel_err(d.volume(), 4.0 / 3.0 * PI * r.powi(3)) < 1e-12);
            assert!(rel_err(d.mass(density), m) < 1e-12);
            let (i_axis, i_diameter) = d.principal_inertia(density);
            assert!(rel_err(i_axis, 0.4 * m * r * r) < 1e-12);
            assert!(rel_err(i_diameter, 0.4 * m * r * r) < 1e-12);
        }
    }

    #[test]
    fn thin_limit_is_the_thin_disc() {
        // With ε = r / R_c, I / I_thin − 1 = (π/2) ε + c ε² + O(ε³) for both moments, where
        // I_thin = m R_c²/2 (axis) or m R_c²/4 (diameter), with c = 10/3 − π²/4 for the axis and
        // c = 14/3 − π²/4 for the diameter (expanding the closed forms); m → 2π R_c² r likewise.
        let rc = 3.0;
        let pi2 = PI * PI;
        for eps in [1e-2, 1e-3, 1e-4, 1e-5] {
            let d = disc(rc, eps * rc);
            let m = d.mass(1.0);
            let m_thin = 2.0 * PI * rc * rc * eps * rc;
            assert!(((m / m_thin - 1.0) / eps - FRAC_PI_2).abs() < eps);
            let (i_axis, i_diameter) = d.principal_inertia(1.0);
            let dev_axis = (i_axis / (0.5 * m * rc * rc) - 1.0) / eps;
            let dev_diameter = (i_diameter / (0.25 * m * rc * rc) - 1.0) / eps;
            let want_axis = FRAC_PI_2 + (10.0 / 3.0 - pi2 / 4.0) * eps;
            let want_diameter = FRAC_PI_2 + (14.0 / 3.0 - pi2 / 4.0) * eps;
            assert!((dev_axis - want_axis).abs() < 10.0 * eps * eps, "ε = {eps}: {dev_axis}");
            assert!((dev_diameter - want_diameter).abs() < 10.0 * eps * eps, "ε = {eps}: {dev_diameter}");
        }
    }

    #[test]
    fn parry_shape_has_the_right_extent() {
        for (rc, r) in [(1.0, 0.1), (40.0, 0.5), (0.02, 0.001), (0.0, 0.3)] {
            let d = disc(rc, r);
            let aabb = d.parry_shape().compute_local_aabb();
            let half = aabb.half_extents();
            let want = Vector::new(rc + r, r, rc + r);
            assert!((half - want).abs().max_element() < 1e-14 * (rc + r), "{half:?} vs {want:?}");
            assert!(aabb.center().abs().max_element() < 1e-14 * (rc + r));
        }
        assert!(disc(0.0, 0.3).parry_shape().as_ball().is_some());
        let shape = disc(2.0, 0.1).parry_shape();
        let round = shape.as_round_cylinder().unwrap();
        let h = PARRY_HALF_HEIGHT_REL * 2.1;
        assert!((round.inner_shape.half_height - h).abs() < 1e-15 * h);
        assert!((round.inner_shape.radius - (2.0 + h)).abs() < 1e-15);
        assert!((round.border_radius - (0.1 - h)).abs() < 1e-15);
    }

    /// `−dist` reported by parry's `contact` (prediction 0), i.e. the penetration depth; `None`
    /// when parry reports no contact.
    fn parry_depth(d: &DilatedDisc, pose1: &Pose, pose2: &Pose) -> Option<f64> {
        let shape = d.parry_shape();
        contact(pose1, shape.as_ref(), pose2, shape.as_ref(), 0.0).unwrap().map(|c| -c.dist)
    }

    /// The shapes and poses the exactness tests run on: a unit-ish disc, a floe-like one and a
    /// centimetre-sized one.
    const SHAPES: [(f64, f64); 3] = [(1.0, 0.1), (20.0, 0.5), (0.01, 0.002)];

    #[test]
    fn parry_contact_coplanar_side_by_side() {
        // Centres at distance D in the plane of the cores, 2R_c < D < 2(R_c + r): the rims overlap
        // by 2(R_c + r) − D. Within 1e-10 (R_c + r) for overlaps up to 1.5 r with both discs
        // unturned; deeper ones come out too shallow (by 1e-6 r at 1.8 r, 2e-3 r at 1.99 r, up
        // to 0.13 r at D = 2R_c exactly, where two directions are equally deep), and with the
        // discs turned about their axes some contacts are missed (see the survey).
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            for dir in [Vector::X, Vector::new(0.6, 0.0, 0.8), Vector::new(-0.28, 0.0, 0.96)] {
                for k in 1..=15 {
                    let overlap = 0.1 * k as f64 * r;
                    let dist = 2.0 * (rc + r) - overlap;
                    let pose1 = Pose::translation(0.3 * rc, -0.7 * rc, 0.2 * rc);
                    let pose2 = Pose::from_translation(pose1.translation + dir * dist);
                    let depth = parry_depth(&d, &pose1, &pose2).unwrap();
                    assert!((depth - overlap).abs() < 1e-9 * r, "R_c={rc} r={r} overlap={overlap}: {depth}");
                }
            }
        }
    }

    #[test]
    fn parry_contact_coplanar_with_overlapping_cores() {
        // For D < 2R_c the cores overlap and the minimal separating translation is along the axis:
        // the true penetration depth is the thickness 2r, not 2(R_c + r) − D.
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            for k in 0..19 {
                let dist = 0.1 * k as f64 * rc;
                let pose2 = Pose::translation(0.6 * dist, 0.0, 0.8 * dist);
                let depth = parry_depth(&d, &Pose::IDENTITY, &pose2).unwrap();
                assert!((depth - 2.0 * r).abs() < 1e-9 * r, "R_c={rc} r={r} D={dist}: {depth}");
            }
        }
    }

    #[test]
    fn parry_contact_stacked() {
        // Parallel discs, centres at axial distance D < 2r (and laterally offset by less than
        // 2R_c): depth 2r − D, exact to rounding (the thickness is exact, see `parry_shape`).
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            for k in 1..20 {
                let dist = 0.1 * k as f64 * r;
                for (offset, spin) in [(Vector::ZERO, 0.0), (Vector::new(0.5 * rc, 0.0, 0.3 * rc), 0.7)] {
                    let pose2 = Pose::new(Vector::new(0.0, dist, 0.0) + offset, Vector::new(0.0, spin, 0.0));
                    let depth = parry_depth(&d, &Pose::IDENTITY, &pose2).unwrap();
                    assert!((depth - (2.0 * r - dist)).abs() < 1e-12 * (rc + r), "R_c={rc} r={r} D={dist}: {depth}");
                }
            }
        }
    }

    #[test]
    fn parry_contact_edge_on_face() {
        // Disc 2 tilted by α about the x axis, centre at height H above the centre of disc 1. The
        // lowest core point of disc 2 is (0, H − R_c sin α, R_c cos α), inside the core of disc 1
        // when projected, so the core distance is H − R_c sin α and the depth 2r + R_c sin α − H.
        // α = 90° is a disc standing on its edge on the other one's face.
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            for alpha in [FRAC_PI_2, 1.0, 0.3, 0.1] {
                for k in 1..20 {
                    let overlap = 0.1 * k as f64 * r;
                    let height = 2.0 * r + rc * alpha.sin() - overlap;
                    let pose2 = Pose::new(Vector::new(0.0, height, 0.0), Vector::new(alpha, 0.0, 0.0));
                    let depth = parry_depth(&d, &Pose::IDENTITY, &pose2).unwrap();
                    // Disc 2 touches along a direction at angle α from its axis (|n_y| = cos α,
                    // |n_⊥| = sin α), where `parry_shape` overestimates by h (cos α + sin α − 1).
                    let tol = 1e-12 * (rc + r) + PARRY_HALF_HEIGHT_REL * (rc + r);
                    assert!((depth - overlap).abs() < tol, "R_c={rc} r={r} α={alpha} overlap={overlap}: {depth}");
                }
            }
        }
    }

    #[test]
    fn parry_contact_rim_to_rim() {
        // Disc 2 with its axis along x, centre (R_c + 0.6 t, R_c + 0.8 t, 0): its core spans
        // x = R_c + 0.6 t, and the closest core points are (R_c, 0, 0) and (R_c + 0.6 t, 0.8 t, 0),
        // at distance t. The overlap 2r − t is a torus-against-torus contact: EPA converges to
        // about 1e-11 (R_c + r) for overlaps up to 1.5 r here, worse for deeper ones (1e-5 r at
        // 1.9 r).
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            for k in 1..=15 {
                let overlap = 0.1 * k as f64 * r;
                let t = 2.0 * r - overlap;
                let pose2 = Pose::new(Vector::new(rc + 0.6 * t, rc + 0.8 * t, 0.0), Vector::new(0.0, 0.0, FRAC_PI_2));
                let depth = parry_depth(&d, &Pose::IDENTITY, &pose2).unwrap();
                // Both rims touch along n_⊥ = 0.6, n_y = 0.8 of their frames, where the support of
                // `parry_shape` exceeds the ideal one by 0.4 h each.
                let excess = 0.8 * PARRY_HALF_HEIGHT_REL * (rc + r);
                assert!(
                    (depth - overlap - excess).abs() < 1e-10 * (rc + r),
                    "R_c={rc} r={r} overlap={overlap}: {depth}"
                );
            }
        }
    }

    /// A flat disc of a reference computation: centre, unit normal, in-plane orthonormal basis and
    /// radius.
    struct FlatDisc {
        centre: Vector,
        normal: Vector,
        e1: Vector,
        e2: Vector,
        radius: f64,
    }

    impl FlatDisc {
        fn core_of(d: &DilatedDisc, pose: &Pose) -> Self {
            FlatDisc {
                centre: pose.translation,
                normal: pose.rotation * Vector::Y,
                e1: pose.rotation * Vector::X,
                e2: pose.rotation * Vector::Z,
                radius: d.core_radius,
            }
        }

        fn distance_to_point(&self, p: Vector) -> f64 {
            let q = p - self.centre;
            let h = q.dot(self.normal);
            let radial = (q - h * self.normal).length();
            if radial <= self.radius {
                h.abs()
            } else {
                (h * h + (radial - self.radius).powi(2)).sqrt()
            }
        }

        /// Minimum over the boundary circle of `self` of the distance to `other`: dense sampling
        /// and golden-section refinement of every sampled local minimum.
        fn rim_distance_to(&self, other: &FlatDisc) -> f64 {
            let f = |phi: f64| {
                other.distance_to_point(self.centre + self.radius * (phi.cos() * self.e1 + phi.sin() * self.e2))
            };
            let n = 720;
            let step = 2.0 * PI / n as f64;
            let samples: Vec<f64> = (0..n).map(|i| f(step * i as f64)).collect();
            let mut best = f64::INFINITY;
            for i in 0..n {
                let (prev, next) = (samples[(i + n - 1) % n], samples[(i + 1) % n]);
                if samples[i] > prev || samples[i] > next {
                    continue;
                }
                let (mut a, mut b) = (step * (i as f64 - 1.0), step * (i as f64 + 1.0));
                let g = 0.5 * (5f64.sqrt() - 1.0);
                for _ in 0..100 {
                    let (c, d) = (b - g * (b - a), a + g * (b - a));
                    if f(c) < f(d) {
                        b = d;
                    } else {
                        a = c;
                    }
                }
                best = best.min(f(0.5 * (a + b))).min(samples[i]);
            }
            best
        }

        /// Distance between two disjoint flat discs: at least one of the closest points lies on
        /// a boundary circle (two relative-interior closest points would force parallel planes,
        /// and then a boundary point does as well).
        fn distance_to(&self, other: &FlatDisc) -> f64 {
            self.rim_distance_to(other).min(other.rim_distance_to(self))
        }
    }

    /// Deterministic pseudo-random numbers in [0, 1) for the randomized surveys.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        fn unit_vector(&mut self) -> Vector {
            let z = 2.0 * self.next() - 1.0;
            let phi = 2.0 * PI * self.next();
            let s = (1.0 - z * z).sqrt();
            Vector::new(s * phi.cos(), s * phi.sin(), z)
        }

        /// A random pose of disc 2 relative to disc 1 at the origin whose cores are disjoint and
        /// at most `4r` apart, with its reference core distance.
        fn near_pose(&mut self, d: &DilatedDisc) -> (Pose, f64) {
            let core1 = FlatDisc::core_of(d, &Pose::IDENTITY);
            loop {
                let rotation = self.unit_vector() * (PI * self.next());
                let centre = self.unit_vector() * ((2.0 * d.core_radius + 2.0 * d.border_radius) * self.next());
                let pose = Pose::new(centre, rotation);
                let dist = core1.distance_to(&FlatDisc::core_of(d, &pose));
                if dist > 1e-6 * d.border_radius && dist < 4.0 * d.border_radius {
                    return (pose, dist);
                }
            }
        }
    }

    #[test]
    fn reference_disc_distance_is_right() {
        let d = disc(1.0, 0.1);
        let core1 = FlatDisc::core_of(&d, &Pose::IDENTITY);
        let rim = Pose::new(Vector::new(1.06, 1.08, 0.0), Vector::new(0.0, 0.0, FRAC_PI_2));
        assert!((core1.distance_to(&FlatDisc::core_of(&d, &rim)) - 0.1).abs() < 1e-14);
        let tilted = Pose::new(Vector::new(0.0, 0.5, 0.0), Vector::new(0.3, 0.0, 0.0));
        assert!((core1.distance_to(&FlatDisc::core_of(&d, &tilted)) - (0.5 - 0.3f64.sin())).abs() < 1e-14);
        let side = Pose::translation(2.5, 0.0, 0.0);
        assert!((core1.distance_to(&FlatDisc::core_of(&d, &side)) - 0.5).abs() < 1e-14);
    }

    /// `"median / 99th percentile / max"` of the errors, and how many exceed `gross`.
    fn summary(mut errs: Vec<f64>, gross: f64) -> String {
        errs.sort_by(f64::total_cmp);
        let n = errs.len();
        if n == 0 {
            return "no samples".into();
        }
        let count = errs.iter().filter(|&&e| e.is_nan() || e > gross).count();
        format!(
            "median {:.1e}, p99 {:.1e}, max {:.1e}; {count}/{n} above {gross:.0e}",
            errs[n / 2],
            errs[n * 99 / 100],
            errs[n - 1]
        )
    }

    /// Statistics of parry's queries on dilated discs in random configurations, printed (run with
    /// `cargo test -- --ignored --nocapture`); the numbers quoted in the module documentation
    /// come from here. Not an assertion, since they depend on parry's version.
    #[test]
    #[ignore = "survey of parry's accuracy, prints statistics"]
    fn parry_contact_survey() {
        let mut rng = Lcg(7);
        for (rc, r) in SHAPES {
            let d = disc(rc, r);
            let shape = d.parry_shape();
            println!("R_c = {rc}, r = {r} (errors in units of r):");
            // Coplanar, random spins, random overlap: expected depth min(2(R_c + r) − D, 2r).
            let (mut shallow, mut deep) = (vec![], vec![]);
            for _ in 0..5000 {
                let dist = 2.0 * (rc + r) * rng.next();
                let angle = 2.0 * PI * rng.next();
                let pose1 = Pose::new(Vector::ZERO, Vector::new(0.0, 2.0 * PI * rng.next(), 0.0));
                let pose2 = Pose::new(
                    Vector::new(dist * angle.cos(), 0.0, dist * angle.sin()),
                    Vector::new(0.0, 2.0 * PI * rng.next(), 0.0),
                );
                let want = (2.0 * (rc + r) - dist).min(2.0 * r);
                let got = contact(&pose1, shape.as_ref(), &pose2, shape.as_ref(), 0.0).unwrap().map(|c| -c.dist);
                let err = got.map_or(f64::INFINITY, |g| (g - want).abs() / r);
                if dist > 2.0 * rc {
                    shallow.push(err)
                } else {
                    deep.push(err)
                }
            }
            println!("  coplanar, rims overlapping:  {}", summary(shallow, 1e-3));
            println!("  coplanar, cores overlapping: {}", summary(deep, 1e-3));
            // Random poses, disjoint cores less than 4r apart: dist = core distance − 2r.
            let (mut pen, mut sep, mut core0, mut core9) = (vec![], vec![], vec![], vec![]);
            let flat_core = Cylinder::new(0.0, rc);
            let thin_core = Cylinder::new(PARRY_HALF_HEIGHT_REL * (rc + r), rc);
            for _ in 0..2000 {
                let (pose2, reference) = rng.near_pose(&d);
                let want = reference - 2.0 * r;
                let got =
                    contact(&Pose::IDENTITY, shape.as_ref(), &pose2, shape.as_ref(), 3.0 * r).unwrap().map(|c| c.dist);
                let err = got.map_or(f64::INFINITY, |g| (g - want).abs() / r);
                if want < 0.0 {
                    pen.push(err)
                } else {
                    sep.push(err)
                }
                let gjk = distance(&Pose::IDENTITY, &flat_core, &pose2, &flat_core).unwrap().distance;
                core0.push((gjk - reference) / r);
                let gjk = distance(&Pose::IDENTITY, &thin_core, &pose2, &thin_core).unwrap().distance;
                core9.push((gjk - reference).abs() / r);
            }
            let below = core0.iter().filter(|&&e| e < -1e-12).count();
            let core0 = core0.into_iter().map(f64::abs).collect();
            println!("  random, penetrating:         {}", summary(pen, 1e-3));
            println!("  random, separated:           {}", summary(sep, 1e-3));
            println!("  core GJK distance, h = 0:    {} ({below} below the reference)", summary(core0, 1e-3));
            println!("  core GJK distance, h = 1e-9: {}", summary(core9, 1e-3));
            // Zero half height, coplanar, overlapping cores.
            let flat = SharedShape::round_cylinder(0.0, rc, r);
            let got = contact(&Pose::IDENTITY, flat.as_ref(), &Pose::translation(rc, 0.0, 0.0), flat.as_ref(), 0.0)
                .unwrap()
                .map(|c| -c.dist);
            println!("  round_cylinder(0, R_c, r), coplanar at D = R_c: depth {got:?} (true {})", 2.0 * r);
        }
    }
}
