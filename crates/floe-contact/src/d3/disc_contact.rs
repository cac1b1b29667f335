//! Contact between two dilated circular discs, from floe's own exact distance between their cores.
//!
//! A *dilated disc* (Hopkins 1996; Robb 2012, §6.2.4) is a flat circular **core**, the set
//! `{c + u : u·a = 0, |u| ≤ R_c}` of centre `c`, unit axis `a` and radius `R_c ≥ 0`, dilated by a
//! ball of radius `r > 0` (`crates/floe-body/src/d3/dilated_disc.rs`; in a body's frame floe's
//! `Shape::DilatedDisc` has its axis along local z). Two dilated discs touch when the distance `d`
//! between their cores is below `r_A + r_B`; the overlap is `δ = r_A + r_B − d` and the normal lies
//! along the vector joining the closest points of the cores (METHOD-NOTES §10). parry's contact
//! between `RoundCylinder`s is wrong for 1–4 % of the coplanar overlapping pairs and GJK on the
//! bare cores over-estimates their distance (see `dilated_disc.rs`), so this module computes the
//! core-to-core distance itself: [`disc_disc_closest_points`] for the cores,
//! [`dilated_disc_contact`] for the bodies.
//!
//! # Distance between two filled discs
//!
//! Let `(x, y)` be a closest pair of discs `A` and `B`. Were both points strictly inside their
//! rims, `y − x` would be normal to both faces: the discs would be parallel, and a closest pair
//! with a point on a rim would exist as well. So one of the points may be taken on a rim, and the
//! distance is the smallest of the following candidates, each a true pair of points of the two
//! discs (so that every candidate bounds the distance from above) and each computed exactly:
//!
//! 1. **Intersection.** Two non-parallel planes meet along a line `L`; each disc cuts `L` in a
//!    chord (closed form) and the discs intersect exactly when the two chords overlap. Then
//!    `d = 0` and both closest points are the middle of the overlap of the chords.
//! 2. **Rim on face.** If `y` lies inside the rim of `B`, then `y − x ∥ b` and the height above the
//!    plane of `B` is stationary at `x` along the rim of `A`: `x` is one of the two support points
//!    of `A` along `±b` (the highest and lowest points of its rim), and `y` the closest point of `B`
//!    to it (project onto the plane, clamp the radius). The same with `A` and `B` exchanged.
//! 3. **Rim on rim.** Otherwise both points lie on the rims and `d` is the global minimum of the
//!    distance between the two circles. The smaller circle is parametrised by its angle `φ`; the
//!    squared distance from its point `X(φ)` to the other circle is `h(φ) = z² + (ρ − R)²`, where
//!    the height `z` and the in-plane offset of `X` in the other circle's frame are trigonometric
//!    polynomials of degree one in `φ`, evaluated without cancellation. `h` has at most four local
//!    minima (the stationarity condition is a polynomial of degree 8: Eberly, *Distance to Circles
//!    in 3D*, Geometric Tools); `h′` is sampled at 24 angles and every interval where it turns
//!    from negative to positive is refined by safeguarded Newton iterations on `h′` (from the
//!    secant point, bisection when a step leaves the bracket, analytic `h″`), three to five steps
//!    to machine precision. Parametrising the smaller circle keeps `h` free of narrow features:
//!    the cusp of `h` where `X` crosses the other circle's axis is a local maximum and lies about
//!    `R/R_small` radians away from any minimum. The one narrow feature left is a pair of minima
//!    closer than a sampling step, where the rims pass each other twice within a short arc — above
//!    all nearly parallel discs whose projections overlap in a thin lens, whose two corners are
//!    such minima. For nearly parallel circles the points where the projected rims cross are
//!    solved in closed form (first harmonic of `ρ²`) and refined by Newton's method as well.
//!
//! Parallel planes (`|a × b| ≤ 1e-12`, an error below `1e-12 (R_A + R_B)`) have a closed form: the
//! height between the planes and the in-plane gap between the rims.
//!
//! **Certificate.** For convex sets `d ≥ min_B y·n − max_A x·n = −σ(n)` for every unit `n` (a
//! separating plane; `σ` below), with `max_A x·n = c_a·n + R_a |a × n|` in closed form. At the
//! exact answer, with `n` along `y − x`, this lower bound equals `|y − x|`. The bound is evaluated
//! at the candidate's normal — the axis for a face contact, the cross product of the two rim
//! tangents for a rim pair (exact however short `y − x` is), else `y − x` itself — and at the four
//! face normals. A rim-on-face candidate that meets it to `1e-13 L` (`L = R_a + R_b + |c_b − c_a|`)
//! ends the search before the rim-on-rim stage (stacked discs, a rim resting on a face). A final
//! result that does not, or whose normal is too uncertain for the bound to tell, gets the thorough
//! search: 512 angles on both rims, each minimum found then searched again in windows 16 times
//! finer, four levels deep. Every answer is thus either proved exact to `1e-13 L` or comes from
//! the thorough search; in the tests it ran for 3 of 2700 random pairs (thin lenses, rims nearly
//! touching) and for none of the floe-like pairs of the timing test.
//!
//! # The contact
//!
//! For separated cores [`dilated_disc_contact`] returns the signed distance `s = d − r_A − r_B`,
//! the unit normal `n` from `A` to `B` along `y − x` (exactly `±a` or `±b` for a face contact) and
//! the point half-way between the two surfaces, `(x + y)/2 + (r_A − r_B)/2 n`.
//!
//! **Intersecting cores.** Let `σ(n) = max_A x·n − min_B y·n = (c_a − c_b)·n + R_a|a × n| +
//! R_b|b × n|` be the overlap of the projections of the cores on a unit `n`: translating `B` by
//! `σ(n) n` separates them. For separated cores `max_n −σ(n) = d`, reached at the closest-point
//! normal (separating-plane duality); for intersecting cores `min_n σ(n)` is the *penetration
//! depth*, the shortest translation that separates them, along the direction that separates
//! fastest. Hence `−min_n σ(n)` is one signed core distance for both cases: a 1-Lipschitz,
//! continuous function of the relative position, equal to `d` outside, whose minimiser continues
//! the closest-point normal into the overlap (the boundary of the Minkowski difference
//! `M = B ⊕ (−A)` is C¹ for non-parallel discs). When the cores intersect (or when `d < 1e-9 L`,
//! where the direction of `y − x` is lost in rounding) the contact uses it: `s = −min σ − r_A −
//! r_B`, the normal is the minimiser, the point is the middle of the overlap of the chords shifted
//! by `(r_A − r_B)/2 n`. The minimum is taken over
//!
//! * the four face normals `±a`, `±b` (closed form): push `B` out of the plane of `A`, or push
//!   the part of `A` that went through the face of `B` back through it — the penetrated face's
//!   normal, towards the side that needs the shorter push;
//! * the rim-on-rim directions `±(y − x)` (and the common normal of the two rim tangents) at every
//!   local minimum of the circle–circle distance (found as above, with windows three levels deep
//!   around each): rims that have passed through each other.
//!
//! This is the exact penetration depth: the boundary of `M` consists of the four flat faces
//! (distance `σ(±a)`, `σ(±b)` to the origin) and of sums of rim points, whose points nearest the
//! origin are local minima of the circle–circle distance. (The tests compare with a brute-force
//! minimisation of `σ` over the sphere for 300 intersecting pairs, to `3e-16 L`, and check that
//! the signed distance stays 1-Lipschitz, and the normal continuous, along 150 translations
//! through touching.) The normal is continuous except where two directions tie, for instance
//! half-way between pushing `B` out above or below the face of `A`.
//!
//! **Coplanar cores.** When both cores lie in one plane of normal `k` (to within
//! [`COPLANAR_TOLERANCE`]` L`: `|Δc·k| + R|a × b| ≤ 1e-12 L` for `k = b` or `k = a`), the minimal
//! penetration is out of the plane with zero core depth in both directions `±k`: a tie with no
//! preferred sign. There the contact uses the 2D disc model in the plane instead: normal along the
//! in-plane centre-to-centre direction `e` and `s = |Δc_in| − R_a − R_b − r_A − r_B`, also when the
//! cores overlap in the plane (`s < −r_A − r_B`). This continues the separated coplanar contact
//! with no jump in direction or size as the rims and then the cores overlap, keeps a planar
//! simulation planar, and agrees with the 2D soft contact of discs of radius `R_c + r`. The price
//! is unavoidable: tilting or lifting a pair whose cores overlap in the plane by more than
//! `1e-12 L` hands it to the penetration depth, which pushes the discs apart along their axes
//! (rafting) with a smaller depth. No stateless rule avoids a jump there, since for parallel discs
//! the normal must be `+k` just above the plane and `−k` just below. Such overlaps, deeper than
//! `r_A + r_B` (the whole thickness), should not happen in a valid simulation.
//!
//! # Properties
//!
//! No NaN for finite input (a zero axis counts as `z`, a negative or NaN radius as 0, concentric
//! coplanar discs get a fixed in-plane normal); the normal is a unit vector; swapping `A` and `B`
//! gives bit-for-bit the same distance and point and the opposite normal (the pair is put in a
//! canonical order first). All arithmetic is done with `c_a` at the origin, so the accuracy does
//! not depend on where the discs are.
//!
//! *Accuracy* (tests): against a brute-force reference (400 angles on each rim against the other
//! disc in closed form, golden-section refinement) on 2700 random pairs — generic, nearly and
//! exactly parallel, nearly and exactly coplanar, perpendicular, small against large, thin lenses
//! — the distance agrees to `3e-13 L`, and the certificate closes to `1e-12 L`. The common point
//! of intersecting discs is exact except for nearly parallel ones, where it is only as well
//! defined as the line where their planes meet (`ε L / |a × b|`, `1e-7 L` at worst in the tests).
//!
//! *Cost* per call in a release build (the `timing` test prints it; run it alone, as
//! `cargo test --release -p floe-contact disc_contact::tests::timing -- --nocapture`, since the
//! other tests run beside it; measured on a shared, loaded 2-core machine): exactly coplanar floes
//! ≈ 0.04 µs; generic poses within contact range ≈ 0.4 µs (most are certified after step 2);
//! stacked tilted floes ≈ 0.6 µs; tilted floes rim to rim ≈ 0.9 µs (the rim-on-rim search:
//! 24 samples and about five Newton steps); intersecting cores, which need the penetration depth,
//! ≈ 6 µs.

use super::math::Vector;

/// Tolerance, relative to `L = R_a + R_b + |c_b − c_a|`, under which two cores count as coplanar
/// in [`dilated_disc_contact`] (see the module documentation): `|Δc·k| + R |a × b| ≤
/// COPLANAR_TOLERANCE · L` with `k` the axis of one disc and `R` the core radius of the other.
pub const COPLANAR_TOLERANCE: f64 = 1e-12;

/// `|a × b|` at or below which the planes of the two discs are treated as parallel; the error
/// this makes is below `PARALLEL_SIN (R_a + R_b)`.
const PARALLEL_SIN: f64 = 1e-12;

/// Core distance, relative to `L`, below which the contact normal comes from the penetration
/// candidates rather than from the difference of two nearly equal points.
const TINY_DISTANCE: f64 = 1e-9;

/// Gap of the separating-plane certificate, relative to `L`, above which the thorough search
/// runs (see `Pair::certified`).
const CERTIFICATE_TOLERANCE: f64 = 1e-13;

/// Angles sampled on the smaller rim before the Newton refinement.
const SAMPLES: usize = 24;

/// Angles sampled on each rim by the thorough search.
const DENSE_SAMPLES: usize = 512;

/// Most local minima of the circle–circle distance kept (there are at most four).
const MAX_MINIMA: usize = 8;

/// Levels of finer windows around the minima in the thorough search: down to
/// `(3/16)^4 ≈ 1e-3` of its sampling step.
const WINDOW_DEPTH: usize = 4;

/// Levels of finer windows in the search for the rim pairs of the penetration depth: down to
/// `(3/16)^3 ≈ 7e-3` of its sampling step.
const PENETRATION_WINDOW_DEPTH: usize = 3;

/// A filled circular disc: centre, unit axis (normal of its plane), radius.
#[derive(Clone, Copy, Debug)]
struct Disc {
    c: Vector,
    n: Vector,
    r: f64,
}

impl Disc {
    /// The disc of centre `c`, axis `axis` (normalised; `z` when zero or not finite) and radius
    /// `r` (0 when negative or NaN).
    fn new(c: &Vector, axis: &Vector, r: f64) -> Self {
        Self { c: *c, n: unit_axis(axis), r: if r > 0.0 { r } else { 0.0 } }
    }

    /// Closest point of the disc to `p`, and whether it lies strictly inside the rim.
    #[inline]
    fn closest(&self, p: &Vector) -> (Vector, bool) {
        let w = p - self.c;
        let w_in = w - self.n * w.dot(&self.n);
        let rho2 = w_in.norm_squared();
        if rho2 < self.r * self.r {
            (self.c + w_in, true)
        } else if rho2 > 0.0 {
            (self.c + w_in * (self.r / rho2.sqrt()), false)
        } else {
            (self.c, false)
        }
    }

    /// The rim point furthest along `m` (the support point), `None` when `m` is along the axis.
    /// The projection of `m` onto the plane is formed as `n × (m × n)`, free of the cancellation of
    /// `m − (m·n) n` when `m` is nearly along `n`.
    #[inline]
    fn rim_towards(&self, m: &Vector) -> Option<Vector> {
        let t = self.n.cross(&m.cross(&self.n));
        let l = t.norm();
        (l > 0.0).then(|| self.c + t * (self.r / l))
    }

    /// Half the width `R |n × m|` of the disc along the unit vector `m`.
    #[inline]
    fn half_width(&self, m: &Vector) -> f64 {
        self.r * self.n.cross(m).norm()
    }
}

/// `v / |v|`, scaled first so that neither overflow nor underflow spoils it; `z` when `v` is zero
/// or not finite.
fn unit_axis(v: &Vector) -> Vector {
    let m = v.amax();
    if m > 0.0 && m.is_finite() {
        let w = v / m;
        w / w.norm()
    } else {
        Vector::z()
    }
}

/// An orthonormal basis `(u, v)` of the plane normal to the unit vector `n`, with `(u, v, n)`
/// right-handed (Duff et al. 2017, branchless).
#[inline]
fn plane_basis(n: &Vector) -> (Vector, Vector) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vector::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vector::new(b, sign + n.y * n.y * a, -n.y))
}

/// Overlap `σ(n) = max_A x·n − min_B y·n` of the projections of the two discs on the unit vector
/// `n`: translating `b` by `σ(n) n` separates them, and `−σ(n)` bounds their distance from below.
#[inline]
fn overlap(a: &Disc, b: &Disc, n: &Vector) -> f64 {
    (a.c - b.c).dot(n) + a.half_width(n) + b.half_width(n)
}

/// A candidate closest pair: `pa` on disc A, `pb` on disc B.
#[derive(Clone, Copy, Debug)]
struct Pair {
    pa: Vector,
    pb: Vector,
    dist: f64,
    /// Unit normal from A to B when known in closed form (a face or a stationary rim pair).
    normal: Option<Vector>,
    /// Estimated error of `normal`, rad.
    normal_error: f64,
    /// Whether the discs intersect (then `pa = pb` is a common point).
    intersect: bool,
    /// Whether the thorough search ran.
    dense: bool,
}

impl Pair {
    fn none() -> Self {
        Self {
            pa: Vector::zeros(),
            pb: Vector::zeros(),
            dist: f64::INFINITY,
            normal: None,
            normal_error: 0.0,
            intersect: false,
            dense: false,
        }
    }

    /// Keeps `(pa, pb)` if it is closer than the current pair.
    #[inline]
    fn offer(&mut self, pa: Vector, pb: Vector, normal: Option<Vector>, normal_error: f64) {
        let dist = (pb - pa).norm();
        if dist < self.dist {
            *self = Self { pa, pb, dist, normal, normal_error, intersect: false, dense: self.dense };
        }
    }

    /// Whether the separating-plane certificate proves the pair closest to within
    /// [`CERTIFICATE_TOLERANCE`]` L`: `|pb − pa|` exceeds the lower bound `−σ(n)` along its normal
    /// by no more than that, and the normal is known well enough for the bound to tell.
    ///
    /// A normal taken from a short difference `pb − pa` is only good to `δn ≈ 1e-14 L/d`, one
    /// from the rim tangents to `1e-15/sin γ` (`γ` the angle between them); the bound is flat at
    /// the optimum, so this blurs it by `R δn²/|axis × n|` for each disc, but by up to `R δn` near
    /// a face normal, where `σ` has a corner. Face normals are exact.
    fn certified(&self, a: &Disc, b: &Disc, scale: f64) -> bool {
        if !(self.dist > 0.0 && self.dist.is_finite()) {
            return false;
        }
        let tolerance = CERTIFICATE_TOLERANCE * scale;
        // The four face normals, exact: where the closest points sit on a face (nearly parallel
        // discs whose projections overlap) the best bound is one of them.
        let face = [a.n, -a.n, b.n, -b.n].iter().map(|n| -overlap(a, b, n)).fold(f64::NEG_INFINITY, f64::max);
        if self.dist - face <= tolerance {
            return true;
        }
        let n = self.normal.unwrap_or_else(|| (self.pb - self.pa) / self.dist);
        let gap = self.dist + overlap(a, b, &n);
        let dn = if self.normal.is_some() { self.normal_error } else { 1e-14 * scale / self.dist };
        let term = |disc: &Disc| if dn > 0.0 { disc.r * dn.min(dn * dn / disc.n.cross(&n).norm()) } else { 0.0 };
        let blur = term(a) + term(b);
        blur <= tolerance && gap <= tolerance + blur
    }
}

/// Squared distance `h(φ) = z² + (ρ − r₂)²` from the point `X(φ) = c₁ + r₁ (u₁ cos φ + v₁ sin φ)`
/// of circle 1 to circle 2, with `X − c₂ = p₀ + p₁ cos φ + p₂ sin φ` in circle 2's frame
/// `(u₂, v₂, n₂)`: `(x, y)` in its plane, `z` along its axis.
struct RimSearch {
    c1: Vector,
    u1: Vector,
    v1: Vector,
    r1: f64,
    c2: Vector,
    u2: Vector,
    v2: Vector,
    r2: f64,
    p0: Vector,
    p1: Vector,
    p2: Vector,
}

impl RimSearch {
    fn new(d1: &Disc, d2: &Disc) -> Self {
        let (u1, v1) = plane_basis(&d1.n);
        let (u2, v2) = plane_basis(&d2.n);
        let frame = |v: &Vector| Vector::new(v.dot(&u2), v.dot(&v2), v.dot(&d2.n));
        Self {
            c1: d1.c,
            u1,
            v1,
            r1: d1.r,
            c2: d2.c,
            u2,
            v2,
            r2: d2.r,
            p0: frame(&(d1.c - d2.c)),
            p1: frame(&u1) * d1.r,
            p2: frame(&v1) * d1.r,
        }
    }

    /// `(h, h′, h″)` at the angle of cosine `c` and sine `s`. Where `X` is on circle 2's axis
    /// (a cusp of `h`, always a local maximum) the terms of `ρ` are dropped.
    #[inline]
    fn eval(&self, c: f64, s: f64) -> (f64, f64, f64) {
        let w = self.p0 + self.p1 * c + self.p2 * s;
        let dw = self.p2 * c - self.p1 * s;
        let ddw = self.p0 - w;
        let rho2 = w.x * w.x + w.y * w.y;
        let (e, rp, rpp) = if rho2 > 0.0 {
            let rho = rho2.sqrt();
            let rp = (w.x * dw.x + w.y * dw.y) / rho;
            let rpp = (dw.x * dw.x + dw.y * dw.y + w.x * ddw.x + w.y * ddw.y - rp * rp) / rho;
            (rho - self.r2, rp, rpp)
        } else {
            (-self.r2, 0.0, 0.0)
        };
        let h = w.z * w.z + e * e;
        let hp = 2.0 * (w.z * dw.z + e * rp);
        let hpp = 2.0 * (dw.z * dw.z + w.z * ddw.z + rp * rp + e * rpp);
        (h, hp, hpp)
    }

    /// The point `X(φ)` of circle 1 and the point of circle 2 nearest to it.
    fn points(&self, phi: f64) -> (Vector, Vector) {
        let (s, c) = phi.sin_cos();
        let x = self.c1 + (self.u1 * c + self.v1 * s) * self.r1;
        let w = self.p0 + self.p1 * c + self.p2 * s;
        let rho = (w.x * w.x + w.y * w.y).sqrt();
        let y = if rho > 0.0 {
            self.c2 + (self.u2 * w.x + self.v2 * w.y) * (self.r2 / rho)
        } else {
            self.c2 + self.u2 * self.r2
        };
        (x, y)
    }

    /// Root of `h′` in `[lo, hi]`, where `h′(lo) = g_lo < 0 ≤ h′(hi) = g_hi`: from the secant
    /// point, Newton steps on `h′`, bisection whenever a step would leave the bracket or shrink too
    /// slowly. Returns `(φ, h(φ))`.
    fn refine(&self, mut lo: f64, mut hi: f64, g_lo: f64, g_hi: f64) -> (f64, f64) {
        let t = -g_lo / (g_hi - g_lo);
        let mut x = lo + (hi - lo) * if t > 0.0 && t < 1.0 { t } else { 0.5 };
        let (s, c) = x.sin_cos();
        let (mut f, mut g, mut gp) = self.eval(c, s);
        let mut dx_old = hi - lo;
        for _ in 0..64 {
            if g < 0.0 {
                lo = x;
            } else if g > 0.0 {
                hi = x;
            } else {
                break;
            }
            let newton = gp > 0.0 && {
                let xn = x - g / gp;
                xn > lo && xn < hi && (2.0 * g).abs() < (dx_old * gp).abs()
            };
            let dx = if newton { g / gp } else { x - 0.5 * (lo + hi) };
            dx_old = dx;
            x -= dx;
            // A Newton step this short leaves an error of its square (rounding makes `h′` noisy
            // closer in, where waiting for shorter steps would only bisect); `h` there is the
            // quadratic model's.
            if newton && dx.abs() <= 1e-9 {
                return (x, f - 0.5 * g * dx);
            }
            let (s, c) = x.sin_cos();
            (f, g, gp) = self.eval(c, s);
            if hi - lo <= 1e-14 {
                break;
            }
        }
        (x, f)
    }

    /// Angles of the local minima of `h` (up to [`MAX_MINIMA`], the lowest first), from `N`
    /// samples of `h′` and a refinement of each bracket where it turns from negative to positive.
    ///
    /// Two minima closer than the sampling step (rims that pass each other nearly tangentially,
    /// twice within a short arc) show up as one bracket; with `depth > 0` a window of ±1.5 steps
    /// around every minimum found is sampled again 16 times finer, `depth` times over, down to
    /// `(3/16)^depth` of the step.
    fn minima<const N: usize>(&self, depth: usize, out: &mut [f64; MAX_MINIMA]) -> usize {
        let step = std::f64::consts::TAU / N as f64;
        let (sd, cd) = step.sin_cos();
        let mut h = [0.0; N];
        let mut g = [0.0; N];
        let (mut c, mut s) = (1.0, 0.0);
        for k in 0..N {
            let (hk, gk, _) = self.eval(c, s);
            h[k] = hk;
            g[k] = gk;
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
        let mut found = Minima::default();
        let best_k = (0..N).min_by(|&i, &j| h[i].total_cmp(&h[j])).unwrap_or(0);
        let mut covered = false;
        for k in 0..N {
            let k1 = (k + 1) % N;
            if g[k] < 0.0 && g[k1] >= 0.0 {
                let lo = k as f64 * step;
                let (phi, value) = self.refine(lo, lo + step, g[k], g[k1]);
                found.add(value, phi);
                covered |= k == best_k || k1 == best_k;
            }
        }
        if !covered {
            // More than one stationary point between two samples next to the lowest sample: look
            // closer there.
            let before = found.count;
            self.window(best_k as f64 * step, step, 0, &mut found);
            if found.count == before {
                found.add(h[best_k], best_k as f64 * step);
            }
        }
        self.crossing_seeds(&mut found);
        if depth > 0 {
            let coarse = found;
            for &(_, phi) in &coarse.list[..coarse.count] {
                self.window(phi, 1.5 * step, depth - 1, &mut found);
            }
        }
        found.list[..found.count].sort_by(|p, q| p.0.total_cmp(&q.0));
        for (o, f) in out.iter_mut().zip(&found.list[..found.count]) {
            *o = f.1;
        }
        found.count
    }

    /// Minima next to the points where the rim of circle 1, seen along the axis of circle 2,
    /// crosses circle 2. For nearly parallel circles whose projections overlap in a thin lens,
    /// the two crossings are close together, each next to a minimum of `h` (the corners of the
    /// lens), and one sampling step may hold both. With the in-plane offset of `X(φ)` written
    /// `p₀ + p₁ cos φ + p₂ sin φ`, the first harmonic of `ρ²` gives the crossings in closed form;
    /// Newton's method on `h′` from there finds the minima.
    fn crossing_seeds(&self, found: &mut Minima) {
        let (p0, p1, p2) = (self.p0.xy(), self.p1.xy(), self.p2.xy());
        // Nearly parallel: p₁ and p₂ nearly orthogonal, of nearly the radius r₁.
        let r1 = self.r1;
        if !((p1.norm_squared() - p2.norm_squared()).abs() < 0.2 * r1 * r1 && p1.dot(&p2).abs() < 0.1 * r1 * r1) {
            return;
        }
        let (k1, k2) = (2.0 * p0.dot(&p1), 2.0 * p0.dot(&p2));
        let amplitude = k1.hypot(k2);
        let mean = p0.norm_squared() + 0.5 * (p1.norm_squared() + p2.norm_squared());
        if amplitude.is_nan() || amplitude <= 0.0 {
            return;
        }
        let cos = (self.r2 * self.r2 - mean) / amplitude;
        if cos.abs() > 1.0 {
            return;
        }
        let (centre, spread) = (k2.atan2(k1), cos.acos());
        for seed in [centre - spread, centre + spread] {
            if let Some((phi, value)) = self.newton_from(seed) {
                found.add(value, phi);
            }
        }
    }

    /// Newton's method on `h′` from `x`, while `h″ > 0` and the steps shrink: a local minimum
    /// `(φ, h(φ))`, or `None`.
    fn newton_from(&self, mut x: f64) -> Option<(f64, f64)> {
        let mut dx_old = f64::INFINITY;
        for _ in 0..30 {
            let (s, c) = x.sin_cos();
            let (f, g, gp) = self.eval(c, s);
            if gp.is_nan() || gp <= 0.0 {
                return None;
            }
            let dx = g / gp;
            if dx_old.is_finite() && (dx.is_nan() || dx.abs() >= 0.5 * dx_old.min(0.3)) {
                return None;
            }
            x -= dx;
            if dx.abs() <= 1e-9 {
                return Some((x, f - 0.5 * g * dx));
            }
            dx_old = dx.abs();
        }
        None
    }

    /// Samples `h′` 16 times over `[centre − half, centre + half]`, refines every bracket of a
    /// minimum and, `depth` more times, the windows around the minima it finds.
    fn window(&self, centre: f64, half: f64, depth: usize, found: &mut Minima) {
        const SUB: usize = 16;
        let step = 2.0 * half / SUB as f64;
        let mut local = [0.0; SUB];
        let mut n_local = 0;
        let mut previous = f64::NAN;
        for i in 0..=SUB {
            let phi = centre - half + i as f64 * step;
            let (s, c) = phi.sin_cos();
            let (_, g, _) = self.eval(c, s);
            if previous < 0.0 && g >= 0.0 {
                let (p, value) = self.refine(phi - step, phi, previous, g);
                found.add(value, p);
                local[n_local] = p;
                n_local += 1;
            }
            previous = g;
        }
        if depth > 0 {
            for &p in &local[..n_local] {
                self.window(p, 1.5 * step, depth - 1, found);
            }
        }
    }
}

/// The local minima `(h, φ)` found so far, the lowest [`MAX_MINIMA`] kept, without repeats.
#[derive(Clone, Copy)]
struct Minima {
    list: [(f64, f64); MAX_MINIMA],
    count: usize,
}

impl Default for Minima {
    fn default() -> Self {
        Self { list: [(f64::INFINITY, 0.0); MAX_MINIMA], count: 0 }
    }
}

impl Minima {
    fn add(&mut self, value: f64, phi: f64) {
        let tau = std::f64::consts::TAU;
        for entry in &mut self.list[..self.count] {
            let gap = (entry.1 - phi).rem_euclid(tau);
            if gap.min(tau - gap) < 1e-9 {
                if value < entry.0 {
                    *entry = (value, phi);
                }
                return;
            }
        }
        if self.count < MAX_MINIMA {
            self.list[self.count] = (value, phi);
            self.count += 1;
        } else if let Some(worst) = self.list.iter_mut().max_by(|p, q| p.0.total_cmp(&q.0)) {
            if value < worst.0 {
                *worst = (value, phi);
            }
        }
    }
}

/// Unit normal from `x` to `y` for a pair whose point `q` of `y` lies inside its rim (a face
/// contact): `y` lies on the side of its plane opposite to the bulk of `x`, whose centre is on
/// the same side as the point `p` of `x` whenever the pair is the closest one.
#[inline]
fn face_normal(x: &Disc, y: &Disc, p: &Vector) -> Option<Vector> {
    let side = (x.c - y.c).dot(&y.n);
    let height = if side != 0.0 { side } else { (p - y.c).dot(&y.n) };
    (height != 0.0).then(|| y.n * -height.signum())
}

/// Unit normal from `x` to `y` for a stationary pair of rim points `p`, `q`, and its estimated
/// error: `q − p` is normal to both rim tangents, so it lies along their cross product, which has
/// no rounding from the shortness of `q − p`. `None` when the tangents are nearly parallel (then
/// the bound `σ` is smooth at the normal and the difference is good enough) or disagree with
/// `q − p`.
#[inline]
fn rim_normal(x: &Disc, y: &Disc, p: &Vector, q: &Vector) -> Option<(Vector, f64)> {
    let tx = x.n.cross(&(p - x.c));
    let ty = y.n.cross(&(q - y.c));
    let nt = tx.cross(&ty);
    let l = nt.norm();
    let diff = q - p;
    let dist = diff.norm();
    let sin_gamma = l / (tx.norm() * ty.norm());
    if !(sin_gamma > 1e-2 && dist > 0.0) {
        return None;
    }
    let n = nt * (diff.dot(&nt).signum() / l);
    (n.dot(&diff) > dist * (1.0 - 1e-6)).then_some((n, 1e-15 / sin_gamma))
}

/// Offers the two support points of `x` along `±y.n` against the disc `y` (rim on face), as a
/// pair from A to B (`x` is A when `x_is_a`).
fn offer_rim_on_face(x: &Disc, y: &Disc, x_is_a: bool, best: &mut Pair) {
    for sign in [1.0, -1.0] {
        let Some(p) = x.rim_towards(&(y.n * sign)) else { continue };
        offer_against_disc(x, y, p, x_is_a, false, best);
    }
}

/// Offers the point `p` of `x` and its closest point on the disc `y`, as a pair from A to B.
/// For a `stationary` pair of rim points (a local minimum of the circle–circle distance) the
/// normal is the common normal of the two rim tangents, exact however short `q − p` is.
#[inline]
fn offer_against_disc(x: &Disc, y: &Disc, p: Vector, x_is_a: bool, stationary: bool, best: &mut Pair) {
    let (q, inside) = y.closest(&p);
    // A stationary rim pair whose point q rounds to just inside the rim (the corner of a thin
    // lens of nearly parallel discs) keeps the rim normal: the face normal is off by about the
    // angle between the discs there.
    let on_rim = stationary && (!inside || (q - y.c).norm() >= y.r * (1.0 - 1e-9));
    let rim = if on_rim { rim_normal(x, y, &p, &q) } else { None };
    let (normal, error) = match rim {
        Some((n, e)) => (Some(n), e),
        None if inside => (face_normal(x, y, &p), 0.0),
        None => (None, 0.0),
    };
    if x_is_a {
        best.offer(p, q, normal, error);
    } else {
        best.offer(q, p, normal.map(|n| -n), error);
    }
}

/// Offers the local minima of the distance from the rim of `x` to the rim of `y` (`N` samples,
/// windows `depth` deep), each as the rim point of `x` and its closest point on the disc `y`.
fn offer_rim_on_rim<const N: usize>(x: &Disc, y: &Disc, x_is_a: bool, depth: usize, best: &mut Pair) {
    if !(x.r > 0.0 && y.r > 0.0) {
        return;
    }
    let search = RimSearch::new(x, y);
    let mut minima = [0.0; MAX_MINIMA];
    let count = search.minima::<N>(depth, &mut minima);
    for &phi in &minima[..count] {
        let (p, _) = search.points(phi);
        offer_against_disc(x, y, p, x_is_a, true, best);
    }
}

/// Closest points of two parallel discs (`|a × b| ≤ PARALLEL_SIN`): along the axis where their
/// projections overlap, else between the rims along the in-plane centre line.
fn parallel_pair(a: &Disc, b: &Disc, d: &Vector) -> Pair {
    let k = a.n;
    let h = d.dot(&k);
    let d_in = d - k * h;
    let rho = d_in.norm();
    let e = if rho > 0.0 { d_in / rho } else { plane_basis(&k).0 };
    let lo = (-a.r).max(rho - b.r);
    let hi = a.r.min(rho + b.r);
    let overlapping = lo <= hi;
    let pa = a.c + e * if overlapping { 0.5 * (lo + hi) } else { a.r };
    let (pb, _) = b.closest(&pa);
    let dist = (pb - pa).norm();
    let normal = (overlapping && h != 0.0).then(|| k * h.signum());
    Pair { pa, pb, dist, normal, normal_error: 0.0, intersect: overlapping && dist == 0.0, dense: false }
}

/// The two discs moved so that `a` is centred at the origin, and the shift: every computation
/// works with coordinates of the size of the discs, whatever their position.
fn localise(a: &Disc, b: &Disc) -> (Disc, Disc, Vector) {
    (Disc { c: Vector::zeros(), ..*a }, Disc { c: b.c - a.c, ..*b }, a.c)
}

/// Closest points of the discs `a` and `b` (module documentation, steps 1–3 and certificate).
fn closest_pair(a: &Disc, b: &Disc) -> Pair {
    let (la, lb, origin) = localise(a, b);
    let mut pair = closest_pair_local(&la, &lb);
    pair.pa += origin;
    pair.pb += origin;
    pair
}

/// [`closest_pair`] for `a` centred at the origin.
fn closest_pair_local(a: &Disc, b: &Disc) -> Pair {
    let d = b.c - a.c;
    let scale = a.r + b.r + d.norm();
    let cross = a.n.cross(&b.n);
    let sin_t = cross.norm();
    if sin_t.is_nan() || sin_t <= PARALLEL_SIN {
        return parallel_pair(a, b, &d);
    }
    // 1. Intersection: chords cut by the line L = {x : a·(x − c_a) = 0, b·(x − c_b) = 0}, of
    //    direction l. The foot of c_a on L, within the plane of A, is c_a + s_a (l × a); that of c_b
    //    is c_b + s_b (l × b); positions along L are measured by l·(x − c_a).
    let line = cross / sin_t;
    let s_a = b.n.dot(&d) / sin_t;
    let s_b = a.n.dot(&d) / sin_t;
    if s_a.abs() <= a.r && s_b.abs() <= b.r {
        let half_a = ((a.r - s_a.abs()) * (a.r + s_a.abs())).sqrt();
        let half_b = ((b.r - s_b.abs()) * (b.r + s_b.abs())).sqrt();
        let t_b = line.dot(&d);
        let lo = (-half_a).max(t_b - half_b);
        let hi = half_a.min(t_b + half_b);
        if lo <= hi {
            let m = a.c + line.cross(&a.n) * s_a + line * (0.5 * (lo + hi));
            return Pair { pa: m, pb: m, dist: 0.0, normal: None, normal_error: 0.0, intersect: true, dense: false };
        }
    }
    // 2. Rim on face, both ways; certified, it is the answer.
    let mut best = Pair::none();
    offer_rim_on_face(a, b, true, &mut best);
    offer_rim_on_face(b, a, false, &mut best);
    if best.normal.is_some() && best.certified(a, b, scale) {
        return best;
    }
    // 3. Rim on rim, parametrising the smaller circle.
    let a_small = a.r <= b.r;
    let (small, large) = if a_small { (a, b) } else { (b, a) };
    offer_rim_on_rim::<SAMPLES>(small, large, a_small, 0, &mut best);
    // Not certified (or too close to tell): the thorough search, on both rims.
    if !best.certified(a, b, scale) {
        offer_rim_on_rim::<DENSE_SAMPLES>(a, b, true, WINDOW_DEPTH, &mut best);
        offer_rim_on_rim::<DENSE_SAMPLES>(b, a, false, WINDOW_DEPTH, &mut best);
        best.dense = true;
    }
    best
}

/// Signed core distance `−min σ(n)` through its minimiser: the penetration depth and its
/// direction (from A to B) when the cores intersect, the distance (negated) when they are apart.
/// `pair` is the closest pair already found; `a` is centred at the origin (module
/// documentation, *Intersecting cores*).
fn min_overlap(a: &Disc, b: &Disc, pair: &Pair) -> (Vector, f64) {
    let mut best_n = a.n;
    let mut best = overlap(a, b, &a.n);
    let mut consider = |n: Vector| {
        let s = overlap(a, b, &n);
        if s < best {
            best = s;
            best_n = n;
        }
    };
    consider(-a.n);
    consider(b.n);
    consider(-b.n);
    if let Some(n) = pair.normal {
        consider(n);
    }
    let mut consider_pair = |pa: &Vector, pb: &Vector, rims: bool| {
        let diff = pb - pa;
        let l = diff.norm();
        if l > 0.0 {
            consider(diff / l);
            consider(-diff / l);
        }
        if rims {
            // Common normal of the rim tangents at the two points: the direction of the pair
            // without the rounding of a short difference.
            let ta = a.n.cross(&(pa - a.c));
            let tb = b.n.cross(&(pb - b.c));
            let nt = ta.cross(&tb);
            let lt = nt.norm();
            if lt > 1e-3 * ta.norm() * tb.norm() {
                consider(nt / lt);
                consider(-nt / lt);
            }
        }
    };
    consider_pair(&pair.pa, &pair.pb, false);
    if a.n.cross(&b.n).norm() > PARALLEL_SIN && a.r > 0.0 && b.r > 0.0 {
        let (x, y, x_is_a) = if a.r <= b.r { (a, b, true) } else { (b, a, false) };
        let search = RimSearch::new(x, y);
        let mut minima = [0.0; MAX_MINIMA];
        let count = search.minima::<SAMPLES>(PENETRATION_WINDOW_DEPTH, &mut minima);
        for &phi in &minima[..count] {
            let (p, q) = search.points(phi);
            let (pa, pb) = if x_is_a { (p, q) } else { (q, p) };
            consider_pair(&pa, &pb, true);
        }
    }
    (best_n, best)
}

/// Sort key of one disc for the canonical order of a pair.
fn order_key(c: &Vector, axis: &Vector, core: f64, border: f64) -> [f64; 8] {
    [core, c.x, c.y, c.z, axis.x, axis.y, axis.z, border]
}

/// Whether the disc of key `x` comes strictly before that of key `y` (lexicographic, total order).
fn precedes(x: &[f64; 8], y: &[f64; 8]) -> bool {
    for (p, q) in x.iter().zip(y) {
        match p.total_cmp(q) {
            std::cmp::Ordering::Less => return true,
            std::cmp::Ordering::Greater => return false,
            std::cmp::Ordering::Equal => {}
        }
    }
    false
}

/// Closest points between two filled circular discs in 3D.
///
/// Disc A is `{ca + u : u·axis_a = 0, |u| ≤ ra}`, disc B likewise (the axes need not be
/// normalised; a zero axis counts as `z`, a negative radius as 0, and a zero radius makes the disc
/// a point). Returns `(x, y, d)` with `x` in A, `y` in B and `d = |y − x|` the distance between
/// the discs, exact to rounding (`≲ 1e-13 (ra + rb + |cb − ca|)`). When the discs intersect,
/// `d = 0` and `x = y` is the middle of the segment they share (of the overlap on the centre line
/// for coplanar discs). Swapping the discs swaps `x` and `y` exactly. Method: module
/// documentation.
pub fn disc_disc_closest_points(
    ca: &Vector,
    axis_a: &Vector,
    ra: f64,
    cb: &Vector,
    axis_b: &Vector,
    rb: f64,
) -> (Vector, Vector, f64) {
    let (a, b) = (Disc::new(ca, axis_a, ra), Disc::new(cb, axis_b, rb));
    if precedes(&order_key(cb, axis_b, rb, 0.0), &order_key(ca, axis_a, ra, 0.0)) {
        let p = closest_pair(&b, &a);
        (p.pb, p.pa, p.dist)
    } else {
        let p = closest_pair(&a, &b);
        (p.pa, p.pb, p.dist)
    }
}

/// Contact between two dilated discs.
///
/// Body A is the core disc of centre `ca`, axis `axis_a` and radius `core_a` (see
/// [`disc_disc_closest_points`]) dilated by a ball of radius `border_a`; body B likewise. Returns
/// `Some((point, normal, signed_distance))` when `signed_distance < prediction`, `None` otherwise:
///
/// * `signed_distance = d − border_a − border_b`, `d` the distance between the cores (negative
///   when the bodies overlap: the overlap is `δ = −signed_distance`);
/// * `normal`, the unit normal from A to B, along the closest-point vector of the cores;
/// * `point`, half-way between the two surfaces along the normal.
///
/// When the cores intersect, `d` is replaced by minus their penetration depth (the shortest
/// translation of B that separates the cores) and the normal by its direction; when the cores
/// are coplanar (within [`COPLANAR_TOLERANCE`]) the in-plane 2D disc contact is used instead,
/// with `d` the in-plane gap between the core rims, negative when they overlap. Both choices
/// and their reasons are in the module documentation. Swapping A and B gives the same distance
/// and point and the opposite normal, exactly.
#[allow(clippy::too_many_arguments)]
pub fn dilated_disc_contact(
    ca: &Vector,
    axis_a: &Vector,
    core_a: f64,
    border_a: f64,
    cb: &Vector,
    axis_b: &Vector,
    core_b: f64,
    border_b: f64,
    prediction: f64,
) -> Option<(Vector, Vector, f64)> {
    let (a, b) = (Disc::new(ca, axis_a, core_a), Disc::new(cb, axis_b, core_b));
    if precedes(&order_key(cb, axis_b, core_b, border_b), &order_key(ca, axis_a, core_a, border_a)) {
        contact_ordered(&b, border_b, &a, border_a, prediction).map(|(p, n, s)| (p, -n, s))
    } else {
        contact_ordered(&a, border_a, &b, border_b, prediction)
    }
}

/// [`dilated_disc_contact`] for a pair in canonical order.
fn contact_ordered(a: &Disc, border_a: f64, b: &Disc, border_b: f64, prediction: f64) -> Option<(Vector, Vector, f64)> {
    let (a, b, origin) = localise(a, b);
    let (a, b) = (&a, &b);
    let d = b.c;
    let dn = d.norm();
    let reach = a.r + b.r + border_a + border_b + prediction;
    if reach >= 0.0 && dn > reach {
        return None;
    }
    let scale = a.r + b.r + dn;
    let sin_t = a.n.cross(&b.n).norm();
    let tol = COPLANAR_TOLERANCE * scale;
    let plane = if d.dot(&b.n).abs() + a.r * sin_t <= tol {
        Some(b.n)
    } else if d.dot(&a.n).abs() + b.r * sin_t <= tol {
        Some(a.n)
    } else {
        None
    };
    let (core_point, normal, core_dist) = if let Some(k) = plane {
        // Coplanar cores: the 2D disc contact in the plane.
        let h = d.dot(&k);
        let d_in = d - k * h;
        let rho = d_in.norm();
        let e = if rho > 0.0 { d_in / rho } else { plane_basis(&k).0 };
        let t = 0.5 * ((-a.r).max(rho - b.r) + a.r.min(rho + b.r));
        (e * t + k * (0.5 * h), e, rho - a.r - b.r)
    } else {
        let pair = closest_pair_local(a, b);
        let mid = (pair.pa + pair.pb) * 0.5;
        if !pair.intersect && pair.dist > TINY_DISTANCE * scale {
            (mid, pair.normal.unwrap_or_else(|| (pair.pb - pair.pa) / pair.dist), pair.dist)
        } else {
            let (n, depth) = min_overlap(a, b, &pair);
            (mid, n, -depth)
        }
    };
    let signed = core_dist - border_a - border_b;
    (signed < prediction).then(|| (origin + core_point + normal * (0.5 * (border_a - border_b)), normal, signed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};
    use std::f64::consts::{PI, TAU};

    use crate::test_rng::Lcg;

    impl Lcg {
        fn unit(&mut self) -> Vector {
            loop {
                let v = Vector::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
                let n2 = v.norm_squared();
                if n2 > 0.01 && n2 <= 1.0 {
                    return v / n2.sqrt();
                }
            }
        }
        /// A unit vector normal to the unit vector `n`.
        fn perpendicular(&mut self, n: &Vector) -> Vector {
            loop {
                let v = self.unit();
                let p = v - n * v.dot(n);
                if p.norm() > 0.1 {
                    return p.normalize();
                }
            }
        }
        /// `10^U(lo, hi)`.
        fn log(&mut self, lo: f64, hi: f64) -> f64 {
            10f64.powf(self.range(lo, hi))
        }
    }

    fn rotate(v: &Vector, axis: &Vector, angle: f64) -> Vector {
        Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle) * v
    }

    #[derive(Clone, Copy, Debug)]
    struct Config {
        ca: Vector,
        a: Vector,
        ra: f64,
        cb: Vector,
        b: Vector,
        rb: f64,
    }

    impl Config {
        fn size(&self) -> f64 {
            (self.ra + self.rb).max(1e-3)
        }
        fn closest(&self) -> (Vector, Vector, f64) {
            disc_disc_closest_points(&self.ca, &self.a, self.ra, &self.cb, &self.b, self.rb)
        }
        fn discs(&self) -> (Disc, Disc) {
            (Disc::new(&self.ca, &self.a, self.ra), Disc::new(&self.cb, &self.b, self.rb))
        }
        fn contact(&self, border_a: f64, border_b: f64) -> Option<(Vector, Vector, f64)> {
            dilated_disc_contact(&self.ca, &self.a, self.ra, border_a, &self.cb, &self.b, self.rb, border_b, 1e300)
        }
    }

    fn radius(rng: &mut Lcg) -> f64 {
        match rng.next() % 20 {
            0 => 0.0,
            1 | 2 => rng.log(-2.0, -1.0),
            _ => rng.range(0.2, 2.0),
        }
    }

    /// Random pair of discs; category `i % 9`: generic (0, 1), near-parallel, exactly parallel,
    /// near-coplanar, exactly coplanar, perpendicular, small against large, thin lens.
    fn random_config(rng: &mut Lcg, i: usize) -> Config {
        let ca = Vector::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let a = rng.unit();
        let (mut ra, mut rb) = (radius(rng), radius(rng));
        let flip = if rng.next() & 1 == 0 { 1.0 } else { -1.0 };
        let (b, offset) = match i % 9 {
            0 | 1 => (rng.unit(), rng.unit() * (ra + rb) * rng.range(0.0, 1.3)),
            2 => {
                let b = rotate(&(a * flip), &rng.perpendicular(&a), rng.log(-13.0, -2.0));
                let h = rng.range(-1.0, 1.0) * rng.log(-7.0, 0.0) * (ra + rb);
                (b, rng.perpendicular(&a) * (ra + rb) * rng.range(0.0, 1.3) + a * h)
            }
            3 => {
                let h = if rng.next() & 3 == 0 { 0.0 } else { rng.range(-1.0, 1.0) * rng.log(-6.0, 0.0) * (ra + rb) };
                (a * flip, rng.perpendicular(&a) * (ra + rb) * rng.range(0.0, 1.3) + a * h)
            }
            4 => {
                let b = rotate(&(a * flip), &rng.perpendicular(&a), rng.log(-12.0, -3.0));
                let h = rng.range(-1.0, 1.0) * rng.log(-12.0, -4.0) * (ra + rb);
                (b, rng.perpendicular(&a) * (ra + rb) * rng.range(0.4, 1.2) + a * h)
            }
            5 => (a * flip, rng.perpendicular(&a) * (ra + rb) * rng.range(0.0, 1.2)),
            6 => {
                let b = rotate(&rng.perpendicular(&a), &rng.unit(), rng.range(-1.0, 1.0) * rng.log(-8.0, -1.0));
                (b, rng.unit() * (ra + rb) * rng.range(0.0, 1.1))
            }
            8 => {
                // Nearly parallel discs stacked with their projections overlapping in a thin lens:
                // the rims pass each other twice within a short arc.
                let b = rotate(&(a * flip), &rng.perpendicular(&a), rng.log(-7.0, -1.0));
                let rho = (ra + rb) * (1.0 - rng.log(-6.0, -1.0));
                (b, rng.perpendicular(&a) * rho + a * rng.range(-1.0, 1.0) * rng.log(-6.0, -1.0) * (ra + rb))
            }
            _ => {
                rb = ra.max(0.1) * rng.log(-2.5, -1.0);
                if rng.next() & 1 == 0 {
                    std::mem::swap(&mut ra, &mut rb);
                }
                (rng.unit(), rng.unit() * ra.max(rb) * rng.range(0.0, 1.2))
            }
        };
        Config { ca, a, ra, cb: ca + offset, b, rb }
    }

    /// Distance from `p` to the disc `(c, n, r)`, written independently of the module.
    fn ref_point_disc(p: &Vector, c: &Vector, n: &Vector, r: f64) -> f64 {
        let w = p - c;
        let n = n.normalize();
        let z = w.dot(&n);
        let rho = (w - n * z).norm();
        (z * z + (rho - r).max(0.0).powi(2)).sqrt()
    }

    /// Golden-section minimum of `f` on `[lo, hi]`.
    fn golden(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..90 {
            if f1 < f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
        f1.min(f2)
    }

    /// Brute-force minimum of the distance from the rim of disc 1 to disc 2: 400 angles, then
    /// golden-section refinement around the six lowest discrete local minima.
    fn ref_rim_to_disc(c1: &Vector, n1: &Vector, r1: f64, c2: &Vector, n2: &Vector, r2: f64) -> f64 {
        if r1 == 0.0 {
            return ref_point_disc(c1, c2, n2, r2);
        }
        let n1 = n1.normalize();
        let helper = if n1.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
        let u = n1.cross(&helper).normalize();
        let v = n1.cross(&u);
        let f = |t: f64| ref_point_disc(&(c1 + (u * t.cos() + v * t.sin()) * r1), c2, n2, r2);
        const M: usize = 400;
        let step = TAU / M as f64;
        let values: Vec<f64> = (0..M).map(|k| f(k as f64 * step)).collect();
        let mut local: Vec<usize> =
            (0..M).filter(|&k| values[k] <= values[(k + M - 1) % M] && values[k] <= values[(k + 1) % M]).collect();
        local.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
        local.truncate(6);
        let mut best = values.iter().cloned().fold(f64::INFINITY, f64::min);
        for k in local {
            let t = k as f64 * step;
            best = best.min(golden(&f, t - step, t + step));
        }
        best
    }

    /// Brute-force reference distance: the minimum lies on a rim of one of the discs.
    fn reference(c: &Config) -> f64 {
        ref_rim_to_disc(&c.ca, &c.a, c.ra, &c.cb, &c.b, c.rb).min(ref_rim_to_disc(&c.cb, &c.b, c.rb, &c.ca, &c.a, c.ra))
    }

    /// Coarse brute force over polar grids of both discs (20 radii × 20 angles each, 160 000
    /// pairs), independent of the rim argument.
    fn grid_minimum(c: &Config) -> f64 {
        let grid = |centre: &Vector, n: &Vector, r: f64| -> Vec<Vector> {
            let n = n.normalize();
            let helper = if n.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
            let u = n.cross(&helper).normalize();
            let v = n.cross(&u);
            let mut points = Vec::with_capacity(400);
            for i in 1..=20 {
                let rho = r * i as f64 / 20.0;
                for j in 0..20 {
                    let t = TAU * (j as f64 + 0.5 * (i % 2) as f64) / 20.0;
                    points.push(centre + (u * t.cos() + v * t.sin()) * rho);
                }
            }
            points
        };
        let (pa, pb) = (grid(&c.ca, &c.a, c.ra), grid(&c.cb, &c.b, c.rb));
        let mut best = f64::INFINITY;
        for x in &pa {
            for y in &pb {
                best = best.min((y - x).norm_squared());
            }
        }
        best.sqrt()
    }

    #[test]
    fn random_configurations_match_brute_force() {
        let mut rng = Lcg(0x5eed_d15c);
        let (mut worst_ref, mut worst_cert, mut worst_witness) = (0.0f64, 0.0f64, 0.0f64);
        let (mut dense, mut intersecting, mut certified) = (0, 0, 0);
        let n_configs = 2700;
        for i in 0..n_configs {
            let c = random_config(&mut rng, i);
            let (x, y, d) = c.closest();
            let size = c.size();
            assert!(d.is_finite() && x.iter().chain(y.iter()).all(|v| v.is_finite()), "{c:?}");
            // Witnesses: in their discs, at distance d.
            let wa = ref_point_disc(&x, &c.ca, &c.a, c.ra);
            let wb = ref_point_disc(&y, &c.cb, &c.b, c.rb);
            let wd = ((y - x).norm() - d).abs();
            // A common point of nearly parallel intersecting discs is only as well defined as the
            // line where their planes meet: rounding of the centres moves it by ε L / |a × b|.
            let sin_t = c.a.normalize().cross(&c.b.normalize()).norm();
            let allowed = if d == 0.0 { 1e-12 * size + 1e-15 * size / sin_t } else { 1e-12 * size };
            worst_witness = worst_witness.max(wa.max(wb).max(wd) / size);
            assert!(wa.max(wb).max(wd) <= allowed, "witnesses {wa:e} {wb:e} {wd:e} {c:?}");
            // Brute force.
            let r = reference(&c);
            worst_ref = worst_ref.max((d - r).abs() / size);
            assert!((d - r).abs() <= 1e-8 * size, "d = {d}, reference {r}, {c:?}");
            // Separating-plane certificate: the distance is also a lower bound.
            if d > 1e-6 * size {
                let (da, db) = c.discs();
                let (_, normal, _) = c.contact(0.0, 0.0).unwrap();
                let lower = -overlap(&da, &db, &normal);
                // Rounding of a short difference limits the normal to about 1e-14 L / d.
                worst_cert = worst_cert.max((d - lower) / size);
                assert!(d - lower <= 1e-10 * size + 1e-13 * size * size / d, "certificate gap {:e}, {c:?}", d - lower);
                certified += 1;
            } else if d == 0.0 {
                intersecting += 1;
            }
            if i % 12 == 0 {
                let g = grid_minimum(&c);
                assert!(d <= g + 1e-12 * size, "grid {g} below d = {d}, {c:?}");
            }
            let (da, db) = c.discs();
            let (p, q) = if precedes(&order_key(&c.cb, &c.b, c.rb, 0.0), &order_key(&c.ca, &c.a, c.ra, 0.0)) {
                (db, da)
            } else {
                (da, db)
            };
            let pr = closest_pair(&p, &q);
            dense += pr.dense as usize;
        }
        println!(
            "{n_configs} configurations ({intersecting} intersecting, {certified} certified): max |d − reference| = \
             {worst_ref:.2e} L, max certificate gap = {worst_cert:.2e} L, max witness error = {worst_witness:.2e} L, \
             thorough search {dense} times"
        );
        assert!(dense <= n_configs / 200, "thorough search ran {dense} times");
    }

    fn config(ca: [f64; 3], a: [f64; 3], ra: f64, cb: [f64; 3], b: [f64; 3], rb: f64) -> Config {
        Config { ca: Vector::from(ca), a: Vector::from(a), ra, cb: Vector::from(cb), b: Vector::from(b), rb }
    }

    #[test]
    fn coplanar_side_by_side() {
        let mut rng = Lcg(7);
        for _ in 0..200 {
            // A common plane of random normal, discs turned about their axes by random angles
            // (through a quaternion, as a body's rotation would), centres in the plane.
            let k = rng.unit();
            let (ra, rb) = (rng.range(0.1, 2.0), rng.range(0.1, 2.0));
            let gap = rng.range(-0.3, 0.5) * ra.min(rb);
            let e = rng.perpendicular(&k);
            let spin = |rng: &mut Lcg| rotate(&k, &k, rng.range(0.0, TAU));
            let ca = Vector::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            let c = Config { ca, a: spin(&mut rng), ra, cb: ca + e * (ra + rb + gap), b: -spin(&mut rng), rb };
            let (x, y, d) = c.closest();
            let size = c.size();
            assert!((d - gap.max(0.0)).abs() <= 1e-12 * size, "{d} vs {gap}");
            if gap > 0.0 {
                assert!((x - (ca + e * ra)).norm() <= 1e-12 * size && (y - (c.cb - e * rb)).norm() <= 1e-12 * size);
            }
            // The 2D disc contact, also when the cores overlap in the plane.
            let (ba, bb) = (0.1 * ra, 0.2 * rb);
            let (point, n, s) = c.contact(ba, bb).unwrap();
            assert!((s - (gap - ba - bb)).abs() <= 1e-12 * size, "{s} vs {}", gap - ba - bb);
            assert!((n - e).norm() <= 1e-12);
            let expected = ca + e * (ra + 0.5 * (gap + ba - bb));
            assert!((point - expected).norm() <= 1e-12 * size);
        }
    }

    #[test]
    fn stacked_parallel() {
        // Small disc above a large one, its centre inside the other's projection, and a disc
        // overhanging the rim; both axis signs.
        for (offset, rb) in [(0.3, 0.5), (1.2, 0.5), (0.0, 3.0), (1.9, 1.0)] {
            for sign in [1.0, -1.0] {
                let c = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [offset, 0.0, 0.25], [0.0, 0.0, sign], rb);
                let (x, y, d) = c.closest();
                assert!((d - 0.25).abs() < 1e-14, "{d}");
                assert!((y - x - Vector::new(0.0, 0.0, 0.25)).norm() < 1e-14);
                let (_, n, s) = c.contact(0.15, 0.15).unwrap();
                assert!((s + 0.05).abs() < 1e-14 && (n - Vector::z()).norm() < 1e-15);
            }
        }
        // Slightly tilted: rim on face.
        let c = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.0, 0.0, 0.25], [0.0, 1e-3, 1.0], 0.5);
        let (_, _, d) = c.closest();
        let sin = 1e-3 / (1.0f64 + 1e-6).sqrt();
        assert!((d - (0.25 - 0.5 * sin)).abs() < 1e-14, "{d}");
    }

    #[test]
    fn perpendicular_t_and_rim_on_rim() {
        // B standing on A's face (a T), on A's rim, and beside A's rim edge to edge.
        let t = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.2, 0.0, 0.7 + 0.05], [1.0, 0.0, 0.0], 0.7);
        let (x, y, d) = t.closest();
        assert!((d - 0.05).abs() < 1e-14, "{d}");
        assert!((x - Vector::new(0.2, 0.0, 0.0)).norm() < 1e-14 && (y - Vector::new(0.2, 0.0, 0.05)).norm() < 1e-14);
        let (_, n, s) = t.contact(0.1, 0.1).unwrap();
        assert!((s + 0.15).abs() < 1e-14 && (n - Vector::z()).norm() < 1e-15, "{s} {n}");
        let on_rim = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [1.0, 0.0, 0.7 + 0.05], [0.0, 1.0, 0.0], 0.7);
        assert!((on_rim.closest().2 - 0.05).abs() < 1e-14);
        let edge = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [1.0 + 0.7 + 0.05, 0.0, 0.0], [0.0, 1.0, 0.0], 0.7);
        let (x, y, d) = edge.closest();
        assert!((d - 0.05).abs() < 1e-14 && (x - Vector::x()).norm() < 1e-14 && (y - x).y.abs() < 1e-14);
        // Skew rims: A horizontal, B vertical in the plane x = 0.6 whose lowest rim point is above
        // A's rim: closest points on both rims.
        let rb = 0.5;
        let yr = (1.0f64 - 0.36).sqrt();
        let skew = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.6, yr + 0.3, 0.4], [1.0, 0.0, 0.0], rb);
        let (x, y, d) = skew.closest();
        let reference = reference(&skew);
        assert!((d - reference).abs() < 1e-12, "{d} vs {reference}");
        assert!((x.norm() - 1.0).abs() < 1e-12 && ((y - skew.cb).norm() - rb).abs() < 1e-12);
    }

    #[test]
    fn rim_on_face_at_a_tilt() {
        // A tilted by α about x, centre at height H above a large horizontal B: depth 2r + R_c sin α − H.
        let (rc, r) = (1.0, 0.1);
        for alpha in [0.05, 0.3, 0.7, 1.2, PI / 2.0] {
            for h in [rc * f64::sin(alpha) + 0.15, rc * f64::sin(alpha) + 0.05] {
                let c = config(
                    [0.0, 0.0, h],
                    [0.0, -f64::sin(alpha), f64::cos(alpha)],
                    rc,
                    [0.3, -0.2, 0.0],
                    [0.0, 0.0, 1.0],
                    5.0,
                );
                let (x, y, d) = c.closest();
                let lowest = Vector::new(0.0, -rc * f64::cos(alpha), h - rc * f64::sin(alpha));
                assert!((d - (h - rc * f64::sin(alpha))).abs() < 1e-14, "α = {alpha}: {d}");
                assert!((x - lowest).norm() < 1e-13 && (y - Vector::new(0.0, lowest.y, 0.0)).norm() < 1e-13);
                let contact = c.contact(r, r);
                let depth = 2.0 * r + rc * f64::sin(alpha) - h;
                if depth > 0.0 {
                    let (point, n, s) = contact.unwrap();
                    assert!((s + depth).abs() < 1e-14, "{s} vs {depth}");
                    assert!((n + Vector::z()).norm() < 1e-15);
                    assert!((point - Vector::new(0.0, lowest.y, 0.5 * lowest.z)).norm() < 1e-13);
                } else {
                    assert!(dilated_disc_contact(&c.ca, &c.a, rc, r, &c.cb, &c.b, c.rb, r, 0.0).is_none());
                    assert!((contact.unwrap().2 + depth).abs() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn zero_core_radius_is_a_sphere() {
        use super::super::geometry::ball_ball;
        let mut rng = Lcg(11);
        for _ in 0..200 {
            let xa = Vector::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let xb = xa + rng.unit() * rng.range(0.01, 1.0);
            let (ra, rb) = (rng.range(0.05, 0.5), rng.range(0.05, 0.5));
            let (axis_a, axis_b) = (rng.unit(), rng.unit());
            let ours = dilated_disc_contact(&xa, &axis_a, 0.0, ra, &xb, &axis_b, 0.0, rb, 0.1);
            let theirs = ball_ball(&xa, ra, &xb, rb, 0.1);
            assert_eq!(ours.is_some(), theirs.is_some());
            if let (Some((p, n, s)), Some(t)) = (ours, theirs) {
                assert!(
                    (s - t.distance).abs() < 1e-14 && (n - t.normal).norm() < 1e-14 && (p - t.point).norm() < 1e-14
                );
            }
        }
        // A sphere against a disc: above its face, and beside its rim.
        let c = config([0.2, 0.1, 0.3], [0.0, 0.0, 1.0], 0.0, [0.0; 3], [0.0, 0.0, 1.0], 1.0);
        let (_, n, s) = c.contact(0.1, 0.1).unwrap();
        assert!((s - 0.1).abs() < 1e-15 && (n + Vector::z()).norm() < 1e-15);
        let c = config([2.0, 0.0, 1.0], [1.0, 0.0, 0.0], 0.0, [0.0; 3], [0.0, 0.0, 1.0], 1.0);
        assert!((c.closest().2 - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn swapping_gives_the_opposite_normal() {
        let mut rng = Lcg(99);
        for i in 0..800 {
            let c = random_config(&mut rng, i);
            let (ba, bb) = (rng.range(0.01, 0.3), rng.range(0.01, 0.3));
            let ab = dilated_disc_contact(&c.ca, &c.a, c.ra, ba, &c.cb, &c.b, c.rb, bb, 1e300).unwrap();
            let ba_ = dilated_disc_contact(&c.cb, &c.b, c.rb, bb, &c.ca, &c.a, c.ra, ba, 1e300).unwrap();
            assert_eq!(ab.0, ba_.0);
            assert_eq!(ab.1, -ba_.1);
            assert_eq!(ab.2, ba_.2);
            assert!((ab.1.norm() - 1.0).abs() < 1e-14);
            let (x, y, d) = c.closest();
            let (y2, x2, d2) = disc_disc_closest_points(&c.cb, &c.b, c.rb, &c.ca, &c.a, c.ra);
            assert_eq!((x, y, d), (x2, y2, d2));
            // Turning an axis over does not change the disc.
            let (_, _, d3) = disc_disc_closest_points(&c.ca, &-c.a, c.ra, &c.cb, &(c.b * 3.0), c.rb);
            assert!((d3 - d).abs() <= 1e-12 * c.size(), "{d} vs {d3}");
        }
    }

    /// Random pair for the tests of intersecting cores (tilts of at least 0.01 rad between the
    /// discs): `kind % 3` gives a generic pose, tilted floes edge to edge, or tilted floes
    /// stacked, overlapping in projection.
    fn tilted_pair(rng: &mut Lcg, kind: usize) -> Config {
        let kind = kind % 3;
        if kind == 0 {
            let mut c = random_config(rng, 0);
            c.ra = c.ra.max(0.1);
            c.rb = c.rb.max(0.1);
            return c;
        }
        let k = rng.unit();
        let e = rng.perpendicular(&k);
        let (ra, rb) = (rng.range(0.3, 1.5), rng.range(0.3, 1.5));
        let a = rotate(&k, &rng.perpendicular(&k), rng.range(0.01, 0.3));
        let b = rotate(&-k, &rng.perpendicular(&k), rng.range(0.01, 0.3));
        let offset = if kind == 1 {
            e * (ra + rb + rng.range(-0.3, 0.1) * ra.min(rb)) + k * rng.range(-0.1, 0.1)
        } else {
            e * rng.range(0.0, ra + rb) + k * rng.range(-0.05, 0.2)
        };
        let ca = Vector::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        Config { ca, a, ra, cb: ca + offset, b, rb }
    }

    /// Brute-force penetration depth: `min σ(n)` over 6000 directions, then a pattern search.
    fn ref_min_overlap(a: &Disc, b: &Disc) -> f64 {
        let sigma = |n: &Vector| overlap(a, b, &n.normalize());
        let mut starts: Vec<(f64, Vector)> = (0..6000)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / 6000.0;
                let t = PI * (3.0 - 5f64.sqrt()) * i as f64;
                let n = Vector::new((1.0 - z * z).sqrt() * t.cos(), (1.0 - z * z).sqrt() * t.sin(), z);
                (sigma(&n), n)
            })
            .chain([a.n, -a.n, b.n, -b.n].into_iter().map(|n| (sigma(&n), n)))
            .collect();
        starts.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut best = f64::INFINITY;
        for &(mut value, mut n) in starts.iter().take(8) {
            let mut step = 0.05;
            while step > 1e-14 {
                let (u, v) = plane_basis(&n);
                let mut improved = false;
                for dir in [u, -u, v, -v, u + v, u - v, -u + v, -u - v] {
                    let m = (n + dir * step).normalize();
                    let s = sigma(&m);
                    if s < value {
                        (value, n) = (s, m);
                        improved = true;
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            best = best.min(value);
        }
        best
    }

    #[test]
    fn intersecting_cores_penetration_depth() {
        let mut rng = Lcg(1234);
        let (mut found, mut worst) = (0, 0.0f64);
        while found < 300 {
            let c = tilted_pair(&mut rng, found);
            let (_, _, d) = c.closest();
            let (a, b) = c.discs();
            if d > 0.0 || a.n.cross(&b.n).norm() < 1e-3 {
                continue;
            }
            found += 1;
            let (point, n, s) = c.contact(0.05, 0.07).unwrap();
            let depth = -s - 0.12;
            let reference = ref_min_overlap(&a, &b);
            worst = worst.max((depth - reference) / c.size());
            assert!(depth <= reference + 1e-9 * c.size(), "depth {depth} > brute force {reference}, {c:?}");
            assert!(depth >= -1e-12 && point.iter().all(|v| v.is_finite()) && (n.norm() - 1.0).abs() < 1e-14);
            // Translating B by the depth along the normal separates the cores, just.
            let size = c.size();
            let moved = |t: f64| {
                let cb = c.cb + n * t;
                disc_disc_closest_points(&c.ca, &c.a, c.ra, &cb, &c.b, c.rb).2
            };
            assert!(moved(depth + 1e-9 * size) > 0.0, "{c:?}");
            assert!(moved(depth + 1e-6 * size) <= 2e-6 * size, "{c:?}");
            assert!(moved(depth - 1e-6 * size) == 0.0, "{c:?}");
        }
        println!("penetration depth − brute force: at most {worst:.2e} L");
    }

    #[test]
    fn rim_through_face() {
        // A vertical disc whose lowest rim point went a depth p through the face of a large
        // horizontal one: pushed back up, i.e. B pushed down.
        for p in [1e-6, 0.01, 0.1, 0.3] {
            let c = config([0.1, 0.2, 0.5 - p], [1.0, 0.0, 0.0], 0.5, [0.0; 3], [0.0, 0.0, 1.0], 2.0);
            assert_eq!(c.closest().2, 0.0);
            let (point, n, s) = c.contact(0.05, 0.05).unwrap();
            assert!((s + p + 0.1).abs() < 1e-14, "{s}");
            assert!((n + Vector::z()).norm() < 1e-15, "{n}");
            // The chord of A inside B's plane is centred under A's centre.
            assert!((point.x - 0.1).abs() < 1e-14 && (point.y - 0.2).abs() < 1e-14 && point.z.abs() < 1e-14);
        }
    }

    #[test]
    fn signed_distance_is_lipschitz_through_touching() {
        // Translating B along a line through the touching configuration: the signed distance
        // is 1-Lipschitz in the translation, and the normal does not jump as the cores meet
        // (it may turn further in, where the cheapest way out changes).
        let mut rng = Lcg(4321);
        let mut sweeps = 0;
        while sweeps < 150 {
            let mut c = tilted_pair(&mut rng, sweeps);
            let (a, b) = c.discs();
            if a.n.cross(&b.n).norm() < 1e-2 {
                continue;
            }
            let (x, y, d) = c.closest();
            if d <= 1e-3 {
                continue;
            }
            // Move B straight towards A along the closest-point vector, 0.05 L beyond touching.
            let dir = (x - y) / d;
            let size = c.size();
            let steps = 400;
            let total = d + 0.05 * size;
            let start = c.cb;
            let mut previous: Option<(f64, Vector)> = None;
            for i in 0..=steps {
                let t = total * i as f64 / steps as f64;
                c.cb = start + dir * t;
                let (_, n, s) = c.contact(0.0, 0.0).unwrap();
                assert!((s - (d - t)).abs() <= 1e-12 * size || t > d, "s = {s}, expected {}", d - t);
                if let Some((s0, _)) = previous {
                    assert!(
                        (s - s0).abs() <= total / steps as f64 * (1.0 + 1e-9) + 1e-12 * size,
                        "s from {s0} to {s} (t − d = {:e}, step {:e}, n {n}), {c:?}",
                        t - d,
                        total / steps as f64
                    );
                }
                previous = Some((s, n));
            }
            // Just before and just after touching.
            let mut at = |t: f64| {
                c.cb = start + dir * t;
                c.contact(0.0, 0.0).unwrap()
            };
            let (before, after) = (at(d - 1e-7 * size), at(d + 1e-7 * size));
            assert!((before.2 - after.2 - 2e-7 * size).abs() < 1e-12 * size);
            assert!((before.1 - after.1).norm() < 1e-3, "normal jumped from {} to {}, {c:?}", before.1, after.1);
            assert!((before.0 - after.0).norm() < 1e-3 * size);
            sweeps += 1;
        }
    }

    #[test]
    fn no_nan_for_degenerate_input() {
        let mut rng = Lcg(5);
        let zero = Vector::zeros();
        let axes = [Vector::z(), zero, Vector::new(1e-300, 0.0, 0.0), Vector::new(1e300, -1e300, 1.0), -Vector::z()];
        let mut cases = vec![
            // Identical, coincident coplanar, concentric, point cores on top of each other.
            config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.0; 3], [0.0, 0.0, 1.0], 1.0),
            config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.0; 3], [0.0, 0.0, -1.0], 0.5),
            config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.0; 3], [1.0, 0.0, 0.0], 1.0),
            config([0.0; 3], [0.0, 0.0, 1.0], 0.0, [0.0; 3], [0.0, 0.0, 1.0], 0.0),
            config([0.0; 3], [0.0, 0.0, 1.0], 0.0, [0.0; 3], [0.0, 1.0, 0.0], 1.0),
            config([1e6, 1e6, 1e6], [0.0, 0.0, 1.0], 1.0, [1e6 + 0.5, 1e6, 1e6 + 1e-9], [0.0, 1e-9, 1.0], 1.0),
            config([0.0; 3], [0.0, 0.0, 1.0], 1e-9, [1e-9, 0.0, 0.0], [0.0, 1.0, 0.0], 1e-9),
            config([0.0; 3], [0.0, 0.0, 1.0], 1e3, [0.0, 0.0, 1e-3], [0.0, 0.3, 1.0], 1e-3),
        ];
        for i in 0..400 {
            let mut c = random_config(&mut rng, i);
            c.a = axes[i % axes.len()];
            c.b = axes[(i / axes.len()) % axes.len()];
            c.cb = c.ca + (c.cb - c.ca) * rng.range(0.0, 0.3);
            if i % 7 == 0 {
                c.ra = -1.0;
            }
            cases.push(c);
        }
        for c in &cases {
            let (x, y, d) = c.closest();
            assert!(d.is_finite() && d >= 0.0 && x.iter().chain(y.iter()).all(|v| v.is_finite()), "{c:?}");
            let (p, n, s) = c.contact(0.1, 0.2).unwrap();
            assert!(s.is_finite() && p.iter().all(|v| v.is_finite()), "{c:?}");
            assert!((n.norm() - 1.0).abs() < 1e-14, "{n} {c:?}");
            assert!(s <= d - 0.3 + 1e-12 * (c.ra.abs() + c.rb + 1.0), "{s} vs {d}");
        }
    }

    #[test]
    fn prediction_and_culling() {
        let c = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [2.5, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0);
        let at = |prediction: f64| dilated_disc_contact(&c.ca, &c.a, 1.0, 0.1, &c.cb, &c.b, 1.0, 0.1, prediction);
        assert!(at(0.3).is_none());
        assert!(at(0.3 + 1e-12).is_some());
        assert!((at(1.0).unwrap().2 - 0.3).abs() < 1e-15);
        // Far apart in 3D (bounding spheres): none.
        let far = config([0.0; 3], [0.0, 0.0, 1.0], 1.0, [0.0, 0.0, 5.0], [0.0, 1.0, 0.0], 1.0);
        assert!(far.contact(0.1, 0.1).is_some());
        assert!(dilated_disc_contact(&far.ca, &far.a, 1.0, 0.1, &far.cb, &far.b, 1.0, 0.1, 0.5).is_none());
    }

    #[test]
    fn timing() {
        // Per-call cost of the contact on the configurations the narrow phase sees: pairs whose
        // cores are within 2r of each other (r = 0.05 R) in the typical floe poses, and, apart,
        // intersecting cores and the random mixture of the accuracy test.
        let mut rng = Lcg(2024);
        let r = 0.05;
        let n = 4096;
        let mut sets: Vec<(&str, Vec<Config>)> = Vec::new();
        // Floes side by side, tilted by up to 0.05 rad, rims within 2r.
        sets.push((
            "floes edge to edge, tilted",
            (0..n)
                .map(|_| {
                    let k = rng.unit();
                    let e = rng.perpendicular(&k);
                    let (ra, rb) = (rng.range(0.5, 1.5), rng.range(0.5, 1.5));
                    let b = rotate(&k, &rng.perpendicular(&k), rng.range(0.0, 0.05));
                    let a = rotate(&k, &rng.perpendicular(&k), rng.range(0.0, 0.05));
                    Config { ca: Vector::zeros(), a, ra, cb: e * (ra + rb + rng.range(0.0, 2.0 * r)), b, rb }
                })
                .collect(),
        ));
        // Exactly coplanar floes (a planar simulation).
        sets.push((
            "floes edge to edge, coplanar",
            (0..n)
                .map(|_| {
                    let (ra, rb) = (rng.range(0.5, 1.5), rng.range(0.5, 1.5));
                    let e = rng.perpendicular(&Vector::z());
                    Config {
                        ca: Vector::zeros(),
                        a: Vector::z(),
                        ra,
                        cb: e * (ra + rb + rng.range(-r, 2.0 * r)),
                        b: Vector::z(),
                        rb,
                    }
                })
                .collect(),
        ));
        // Rafted floes: one on the other, tilted, overlapping in projection.
        sets.push((
            "floes stacked, tilted",
            (0..n)
                .map(|_| {
                    let k = rng.unit();
                    let (ra, rb) = (rng.range(0.5, 1.5), rng.range(0.5, 1.5));
                    let b = rotate(&k, &rng.perpendicular(&k), rng.range(0.0, 0.1));
                    let offset = rng.perpendicular(&k) * rng.range(0.0, ra + rb) + k * rng.range(0.2 * r, 3.0 * r);
                    Config { ca: Vector::zeros(), a: k, ra, cb: offset, b, rb }
                })
                .collect(),
        ));
        // Generic poses, cores within 2r.
        sets.push((
            "generic poses",
            (0..n)
                .map(|i| loop {
                    let mut c = random_config(&mut rng, 9 * i);
                    c.ra = c.ra.max(0.2);
                    c.rb = c.rb.max(0.2);
                    let d = c.closest().2;
                    if d > 0.0 && d < 2.0 * r {
                        break c;
                    }
                })
                .collect(),
        ));
        // Intersecting cores (overlap deeper than 2r): the penetration depth.
        sets.push((
            "intersecting cores",
            (0..n)
                .map(|i| loop {
                    let c = random_config(&mut rng, 9 * i);
                    if c.ra > 0.0 && c.rb > 0.0 && c.closest().2 == 0.0 {
                        break c;
                    }
                })
                .collect(),
        ));
        sets.push(("accuracy-test mixture", (0..n).map(|i| random_config(&mut rng, i)).collect()));
        let rounds = if cfg!(debug_assertions) { 1 } else { 20 };
        for (label, configs) in &sets {
            let run = |f: &dyn Fn(&Config) -> f64| {
                let start = std::time::Instant::now();
                let mut sum = 0.0;
                for _ in 0..rounds {
                    for c in configs {
                        sum += f(std::hint::black_box(c));
                    }
                }
                (start.elapsed().as_secs_f64() * 1e9 / (rounds * configs.len()) as f64, sum)
            };
            let dense = configs
                .iter()
                .filter(|c| {
                    let (a, b) = c.discs();
                    closest_pair(&a, &b).dense
                })
                .count();
            let intersecting = configs.iter().filter(|c| c.closest().2 == 0.0).count();
            println!("{label}: thorough search {dense}, intersecting cores {intersecting} of {}", configs.len());
            let (closest, s1) = run(&|c| c.closest().2);
            let (contact, s2) = run(&|c| c.contact(r, r).map_or(0.0, |x| x.2));
            println!("{label:>30}: disc_disc_closest_points {closest:6.0} ns, dilated_disc_contact {contact:6.0} ns per call (checksums {s1:.3}, {s2:.3})");
        }
    }
}
