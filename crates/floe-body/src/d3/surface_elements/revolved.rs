//! Elements on surfaces of revolution about local z: flat discs, cylinder sides and revolved
//! circular arcs (spheres, capsule ends, the rim of a dilated disc).
//!
//! Every piece is cut into rings (bands) of about one spacing across; a ring of `N` elements
//! at equally spaced azimuths `φ_j` has `Σ cos φ_j = Σ sin φ_j = Σ cos φ_j sin φ_j = 0` and
//! `Σ cos² φ_j = Σ sin² φ_j = N/2` for `N ≥ 3`, which are the azimuthal integrals of the same
//! functions divided by `2π/N`. So a ring integrates `n` and `x ⊗ n` of its band exactly as
//! soon as the profile sums are exact: with `(ρ, z)` and `(n_ρ, n_z)` the point and normal of
//! the profile and `dA = 2π ρ dl`, those are the band's
//!
//! ```text
//! area ∫ dA,   ∫ n_z dA,   ∫ z n_z dA (the z–z entry)   and   ½ ∫ ρ n_ρ dA (the x–x and y–y entries);
//! ```
//!
//! every other entry of `∫ n dA` and `∫ x ⊗ n dA` has a factor `cos φ`, `sin φ` or `cos φ sin φ`
//! and vanishes on the band and on the ring alike.

use super::super::element_set::pieces;
use super::super::math::Vector;
use super::SurfaceElements;
use std::f64::consts::{FRAC_PI_2, PI};

/// The flat disc `ρ ≤ radius` at height `z`, normal `+z` (`up`) or `−z`.
///
/// Rings of equal width `Δρ = radius / max(1, round(radius/s))`, each cut into
/// `max(1, round(A/s²))` equal sectors of its area `A`, one element at each sector's centroid
/// `ρ_c = (2/3)(ρ_b³ − ρ_a³)/(ρ_b² − ρ_a²) · sin(Δφ/2)/(Δφ/2)` (the centre for a whole disc).
/// On a plane `n` is constant and `x ⊗ n` linear in `x`, so exact areas at exact centroids
/// integrate both exactly, whatever the number of sectors.
pub(super) fn flat_disc(out: &mut SurfaceElements, radius: f64, z: f64, up: bool, spacing: f64) {
    let rings = pieces(radius, spacing);
    let normal = Vector::new(0.0, 0.0, if up { 1.0 } else { -1.0 });
    for i in 0..rings {
        let (ra, rb) = (radius * i as f64 / rings as f64, radius * (i + 1) as f64 / rings as f64);
        let area = PI * (rb * rb - ra * ra);
        let n = pieces(area, spacing * spacing);
        let dphi = 2.0 * PI / n as f64;
        let rc = if n == 1 && i == 0 {
            0.0
        } else {
            2.0 / 3.0 * (rb * rb + ra * rb + ra * ra) / (ra + rb) * sinc(0.5 * dphi)
        };
        let phase = 0.5 * dphi * (i % 2) as f64;
        for j in 0..n {
            let phi = phase + dphi * j as f64;
            out.push(Vector::new(rc * phi.cos(), rc * phi.sin(), z), normal, area / n as f64);
        }
    }
}

/// `sin x / x`.
fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        x.sin() / x
    }
}

/// The side `ρ = radius`, `z0 ≤ z ≤ z1` of a cylinder, normal radial.
///
/// Rings of equal height `Δz` at their mid-heights, `N = max(3, round(2π radius Δz / s²))`
/// elements each (about square ones; fewer, longer ones on a side much lower than `s`). The
/// profile is straight (`n_z = 0`, `ρ n_ρ = radius`), so the mid-height is exact.
pub(super) fn cylinder_side(out: &mut SurfaceElements, radius: f64, z0: f64, z1: f64, spacing: f64) {
    let rows = pieces(z1 - z0, spacing);
    let dz = (z1 - z0) / rows as f64;
    let n = pieces(2.0 * PI * radius * dz, spacing * spacing).max(3);
    let size = 2.0 * PI * radius * dz / n as f64;
    for k in 0..rows {
        let z = z0 + (k as f64 + 0.5) * dz;
        let phase = PI / n as f64 * (k % 2) as f64;
        for j in 0..n {
            let phi = phase + 2.0 * PI * j as f64 / n as f64;
            let normal = Vector::new(phi.cos(), phi.sin(), 0.0);
            out.push(Vector::new(radius * phi.cos(), radius * phi.sin(), z), normal, size);
        }
    }
}

/// A quarter circle of the profile, revolved about z: the points `ρ = ρ0 + a cos θ`,
/// `z = z0 + a sin θ` with outward normal `(cos θ, sin θ)`, for `θ` from 0 to `π/2` (`up`) or
/// to `−π/2`.
///
/// `atom` is the area of a flat disc of radius `ρ0` at the pole end (`θ = ±π/2`) folded into
/// the arc's last band when it is too small for elements of its own: at the pole `n = ±z`,
/// `z = z0 ± a` and `ρ n_ρ = 0`, exactly as on that disc, so every sum below treats the disc
/// as a point mass at `u = ±1`.
pub(super) struct Arc {
    /// Distance of the arc's centre from the axis, m.
    pub rho0: f64,
    /// Height of the arc's centre, m.
    pub z0: f64,
    /// Radius of the arc, m.
    pub a: f64,
    /// Whether the arc goes up from its centre's height (else down).
    pub up: bool,
    /// Area of a flat disc folded in at the pole end, m².
    pub atom: f64,
}

/// Elements on a revolved arc.
///
/// The arc is cut into `M = max(1, round(π a / (2s)))` bands of equal angle. In
/// `u = sin θ = n_z` a band's area is `dA = 2π a (ρ0 + a cos θ) dθ` and its four profile sums
/// (module documentation) have the integrands
///
/// ```text
/// 1,   n_z = u,   z n_z = z0 u + a u²,   ½ ρ n_ρ = ½ (ρ0 √(1 − u²) + a (1 − u²)),
/// ```
///
/// all in the span of `{1, u, u², √(1 − u²)}`. A rule with two heights `u_1, u_2` and weights
/// `w_1, w_2` exact for those four functions integrates the band exactly; it exists and is
/// unique with both heights inside the band because the four functions form a Chebyshev system
/// on a band that does not cross the equator (`d³/du³ √(1 − u²) = −3u (1 − u²)^(−5/2)` keeps its
/// sign; hence the two halves of a sphere). It is found by one bisection: every two-point rule
/// exact for `1, u, u²` has `(u_1 − ū)(u_2 − ū) = −σ²` (mean `ū`, variance `σ²` of the band's
/// area in `u`), and `u_1` is moved from the band's end (the Radau rule) until `√(1 − u²)` is
/// exact too. For a sphere (`ρ0 = 0`) this is a rule for `1, u, u²` against the uniform
/// measure (Archimedes: `dA = 2π a² du`).
///
/// The band gets `N = 2m` elements, `m = max(3, round(A/(2s²)))`, alternately at `u_1` (size
/// `w_1/m`) and `u_2` (size `w_2/m`): each height is a ring of `m ≥ 3` equally spaced
/// elements, interleaved, so the whole band's `∫ n dA` and `∫ x ⊗ n dA` are exact — every
/// band, not just the closed surface, so also a partly wetted body gets each band's share.
pub(super) fn arc(out: &mut SurfaceElements, arc: &Arc, spacing: f64) {
    let t1 = if arc.up { FRAC_PI_2 } else { -FRAC_PI_2 };
    let bands = pieces(arc.a * FRAC_PI_2, spacing);
    for k in 0..bands {
        let ta = t1 * k as f64 / bands as f64;
        let tb = if k + 1 == bands { t1 } else { t1 * (k + 1) as f64 / bands as f64 };
        let (lo, hi) = if ta < tb { (ta, tb) } else { (tb, ta) };
        let mut m = band_moments(arc.rho0, arc.a, lo, hi);
        if k + 1 == bands && arc.atom > 0.0 {
            let u = t1.signum();
            m[0] += arc.atom;
            m[1] += arc.atom * u;
            m[2] += arc.atom;
        }
        let [(u1, w1), (u2, w2)] = two_point_rule(m, lo.sin(), hi.sin());
        let per_ring = pieces(m[0], 2.0 * spacing * spacing).max(3);
        let step = 2.0 * PI / per_ring as f64;
        for (u, w, phase) in [(u1, w1, 0.0), (u2, w2, 0.5 * step)] {
            let c = (1.0 - u * u).max(0.0).sqrt();
            let (rho, z) = (arc.rho0 + arc.a * c, arc.z0 + arc.a * u);
            for j in 0..per_ring {
                let phi = phase + step * j as f64;
                let (cos, sin) = (phi.cos(), phi.sin());
                out.push(Vector::new(rho * cos, rho * sin, z), Vector::new(c * cos, c * sin, u), w / per_ring as f64);
            }
        }
    }
}

/// `∫ {1, u, u², cos θ} dA` over `lo ≤ θ ≤ hi` (`u = sin θ`, `dA = 2π a (ρ0 + a cos θ) dθ`),
/// in closed form with the differences written as products, so that narrow bands keep their
/// digits.
fn band_moments(rho0: f64, a: f64, lo: f64, hi: f64) -> [f64; 4] {
    let (d, s) = (hi - lo, hi + lo);
    let (sl, sh) = (lo.sin(), hi.sin());
    let dsin = 2.0 * (0.5 * s).cos() * (0.5 * d).sin(); // sin hi − sin lo
    let dcos = 2.0 * (0.5 * s).sin() * (0.5 * d).sin(); // cos lo − cos hi
    let dsin2 = d.sin() * s.sin(); // sin² hi − sin² lo
    let dsin3 = dsin * (sh * sh + sh * sl + sl * sl); // sin³ hi − sin³ lo
    let dsc = s.cos() * d.sin(); // sin hi cos hi − sin lo cos lo
    let (int_sin2, int_cos2) = (0.5 * (d - dsc), 0.5 * (d + dsc));
    let c = 2.0 * PI * a;
    [
        c * (rho0 * d + a * dsin),
        c * (rho0 * dcos + a * 0.5 * dsin2),
        c * (rho0 * int_sin2 + a * dsin3 / 3.0),
        c * (rho0 * dsin + a * int_cos2),
    ]
}

/// The two-point rule `[(u_1, w_1), (u_2, w_2)]` on `[ua, ub]` exact for `1, u, u²` and
/// `√(1 − u²)` against the moments `m` (see [`arc`]).
fn two_point_rule(m: [f64; 4], ua: f64, ub: f64) -> [(f64, f64); 2] {
    let mean = m[1] / m[0];
    let var = (m[2] / m[0] - mean * mean).max(0.0);
    let g = |u: f64| (1.0 - u * u).max(0.0).sqrt();
    // The rule with its lower height at `t`, exact for 1, u, u².
    let rule = |t: f64| {
        let u2 = mean + var / (mean - t);
        let w1 = m[0] * (u2 - mean) / (u2 - t);
        [(t, w1), (u2, m[0] - w1)]
    };
    let defect = |t: f64| {
        let [(u1, w1), (u2, w2)] = rule(t);
        w1 * g(u1) + w2 * g(u2) - m[3]
    };
    let (mut lo, mut hi) = (ua, mean - var / (ub - mean));
    let (f_lo, f_hi) = (defect(lo), defect(hi));
    if f_lo * f_hi > 0.0 || var == 0.0 {
        // Only when the band is so narrow that the defect is rounding: either end will do.
        return rule(if f_lo.abs() < f_hi.abs() { lo } else { hi });
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (defect(mid) < 0.0) == (f_lo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    rule(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule reproduces all four moments of bands anywhere on an arc, narrow or wide, with
    /// and without a folded-in disc, and keeps its heights inside the band.
    #[test]
    fn two_point_rule_is_exact_for_its_four_functions() {
        let g = |u: f64| (1.0 - u * u).sqrt();
        for (rho0, a) in [(0.0, 1.0), (3.0, 0.2), (0.05, 1.0)] {
            for (lo, hi) in [(0.0, 0.01), (0.0, FRAC_PI_2), (0.3, 0.5), (1.5, FRAC_PI_2), (-0.2, 0.0)] {
                for atom in [0.0, 0.3] {
                    let mut m = band_moments(rho0, a, lo, hi);
                    if hi > 1.57 {
                        m[0] += atom;
                        m[1] += atom;
                        m[2] += atom;
                    }
                    let rule = two_point_rule(m, f64::sin(lo), f64::sin(hi));
                    let got = rule
                        .iter()
                        .fold([0.0; 4], |s, &(u, w)| [s[0] + w, s[1] + w * u, s[2] + w * u * u, s[3] + w * g(u)]);
                    for i in 0..4 {
                        assert!(
                            (got[i] - m[i]).abs() < 1e-12 * m[0],
                            "{rho0} {a} [{lo}, {hi}] moment {i}: {got:?} vs {m:?}"
                        );
                    }
                    for (u, w) in rule {
                        assert!(w > 0.0 && u >= lo.sin() - 1e-15 && u <= hi.sin() + 1e-15, "{u} {w} in [{lo}, {hi}]");
                    }
                }
            }
        }
    }
}
