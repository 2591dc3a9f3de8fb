//! Exact geometry of the contact pair kinds, for the per-step evaluation of the pairs
//! the pair finder reported active.
//!
//! Tracked-vehicle body–body contacts happen in the track plane, the mid-plane of a
//! wheel. A road wheel, idler, support roll or sprocket hub is a circle of radius `R` in
//! that plane; a shoe's wheel-contact face is the segment between its two end points; a
//! shoe pin and a sprocket tooth (teeth are modelled as circles between the pin seats)
//! are two circles. The shoe–ground contact is a sample point of the shoe's ground face
//! against the road's height and normal at that point.
//!
//! **Circle against segment.** The segment is projected into the wheel plane, `q` is its
//! closest point to the centre `c` (clamped to the ends), `d = |q − c|`, and
//!
//! ```text
//! depth = R − d,   normal = (q − c)/d,   point = (q + c + R·normal)/2.
//! ```
//!
//! The distance to a convex set is C1 outside it, so depth and normal stay continuous as
//! the wheel rolls past the end of a face onto the corner, and from one shoe onto the next.
//! The face is two-sided: which side the wheel may be on is the pair finder's business.
//!
//! **Sign conventions.** `depth > 0` is penetration, `depth < 0` a gap. The normal points
//! from body 1 towards body 2, so the normal force on body 2 is `+F·normal` and on body 1
//! `−F·normal`.

use crate::engine::Vec3;

/// Below this centre–surface distance [m] the direction from the centre is undefined to
/// rounding (positions of a few metres resolve to ~1e-15 m), and a fallback normal is used.
const DEGENERATE_DISTANCE_M: f64 = 1e-12;

/// A point contact found by the exact geometry: where, along which normal, how deep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Contact point in the world frame, mid-way between the two surfaces [m].
    pub point_m: Vec3,
    /// Unit contact normal in the world frame, from body 1 towards body 2 (the normal
    /// force on body 2 is `+F·normal`).
    pub normal: Vec3,
    /// Penetration depth [m]: > 0 penetrating, negative for a gap.
    pub depth_m: f64,
}

/// A wheel (circle of centre `centre` and radius `radius_m` in the plane of unit normal
/// `axis`, the wheel axis) against a shoe face, the segment `a`–`b`: body 1 = wheel,
/// body 2 = shoe.
///
/// Out-of-plane offsets of `a` and `b` (components along `axis` relative to the centre)
/// are projected away, so the contact point lies in the wheel plane.
///
/// Fallback: if the centre lies on the face (`d` below 1e-12 m, a state far beyond any
/// physical penetration), the normal is the in-plane face normal `axis × (b − a)`
/// normalized: for a wheel of axis +y over a face running from `a` to `b` along +x it is
/// −z, into the shoe below the face, so order the ends that way. For a degenerate face
/// (`a = b`) it is an arbitrary unit vector in the wheel plane. The result is always
/// finite.
pub fn circle_segment(
    centre: &Vec3,
    radius_m: f64,
    axis: &Vec3,
    a: &Vec3,
    b: &Vec3,
) -> ContactPoint {
    let a = project_into_plane(a, centre, axis);
    let b = project_into_plane(b, centre, axis);
    let q = closest_point_on_segment(centre, &a, &b);
    let offset = q - centre;
    let d = offset.norm();
    let normal = if d > DEGENERATE_DISTANCE_M {
        offset / d
    } else {
        axis.cross(&(b - a))
            .try_normalize(0.0)
            .unwrap_or_else(|| in_plane_unit(axis))
    };
    ContactPoint {
        point_m: (q + centre + normal * radius_m) * 0.5,
        normal,
        depth_m: radius_m - d,
    }
}

/// Two circles in a common plane of unit normal `axis` (a shoe pin against a sprocket
/// tooth): body 1 = the first. The second centre is projected into the plane of the
/// first. Fallback for concentric circles (centre distance below 1e-12 m): an arbitrary
/// unit vector in the plane; the result is always finite.
pub fn circle_circle(c1: &Vec3, r1: f64, c2: &Vec3, r2: f64, axis: &Vec3) -> ContactPoint {
    let c2 = project_into_plane(c2, c1, axis);
    let offset = c2 - c1;
    let d = offset.norm();
    let normal = if d > DEGENERATE_DISTANCE_M {
        offset / d
    } else {
        in_plane_unit(axis)
    };
    let surface1 = c1 + normal * r1;
    let surface2 = c2 - normal * r2;
    ContactPoint {
        point_m: (surface1 + surface2) * 0.5,
        normal,
        depth_m: r1 + r2 - d,
    }
}

/// A sample point of a shoe's ground face against the road surface, given by its height
/// `surface_height_m` and unit normal `surface_normal` (upwards) at the point's `(x, y)`:
/// body 1 = ground, body 2 = shoe.
///
/// The depth is the distance from the point to the tangent plane of the surface at
/// `(x, y, h)`: `depth = (h − p_z)·n_z`, exact for a plane of any slope and first-order in
/// the curvature for a curved road. The normal is the surface normal; the contact point
/// is half-way between the sample point and its projection `p + depth·n` on that plane.
pub fn point_surface(point: &Vec3, surface_height_m: f64, surface_normal: &Vec3) -> ContactPoint {
    let depth_m = (surface_height_m - point.z) * surface_normal.z;
    ContactPoint {
        point_m: point + surface_normal * (0.5 * depth_m),
        normal: *surface_normal,
        depth_m,
    }
}

/// Splits the relative velocity `v_rel_mps` (body 2's material point minus body 1's, at
/// the contact point) along the unit `normal` into the approach rate `−v_rel·n` [m/s]
/// (> 0 approaching, the penetration rate of the normal law) and the tangential slip
/// `v_rel − (v_rel·n)·n` (the friction law's slip), so `v_rel = slip − approach·n`.
pub fn normal_and_slip(normal: &Vec3, v_rel_mps: &Vec3) -> (f64, Vec3) {
    let along = v_rel_mps.dot(normal);
    (-along, v_rel_mps - normal * along)
}

/// `p` moved along `axis` into the plane through `origin` of unit normal `axis`.
fn project_into_plane(p: &Vec3, origin: &Vec3, axis: &Vec3) -> Vec3 {
    p - axis * (p - origin).dot(axis)
}

/// The point of the segment `a`–`b` closest to `p` (`a` for a degenerate segment).
fn closest_point_on_segment(p: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let ab = b - a;
    let length_sq = ab.norm_squared();
    if length_sq == 0.0 {
        return *a;
    }
    let t = ((p - a).dot(&ab) / length_sq).clamp(0.0, 1.0);
    a + ab * t
}

/// A fixed unit vector perpendicular to the unit `axis` (the fallback direction).
fn in_plane_unit(axis: &Vec3) -> Vec3 {
    let least_aligned = if axis.x.abs() <= axis.y.abs() && axis.x.abs() <= axis.z.abs() {
        Vec3::x()
    } else if axis.y.abs() <= axis.z.abs() {
        Vec3::y()
    } else {
        Vec3::z()
    };
    axis.cross(&least_aligned).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    const RADIUS: f64 = 0.3;

    fn assert_close(a: &Vec3, b: &Vec3, tol: f64) {
        assert!((a - b).norm() <= tol, "{a:?} vs {b:?} (tol {tol})");
    }

    /// A road wheel (axis y) over a shoe face along x at z = 0, centred under it:
    /// depth = R − height and normal = −z (wheel to shoe, i.e. against the face's outward
    /// normal), exactly (sqrt of a square is exact in IEEE arithmetic); the point is
    /// half-way into the overlap.
    #[test]
    fn wheel_centred_on_a_face() {
        let height = 0.295;
        let c = Vec3::new(0.0, 0.0, height);
        let (a, b) = (Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0));
        let contact = circle_segment(&c, RADIUS, &Vec3::y(), &a, &b);
        assert_eq!(contact.depth_m, RADIUS - height);
        assert_eq!(contact.normal, -Vec3::z());
        assert_close(&contact.point_m, &Vec3::new(0.0, 0.0, -0.0025), 1e-15);
        // A gap is a negative depth.
        let lifted = circle_segment(&Vec3::new(0.0, 0.0, 0.31), RADIUS, &Vec3::y(), &a, &b);
        assert!((lifted.depth_m + 0.01).abs() < 1e-15);
    }

    /// The same contact in a rotated, translated frame (tolerance 1e-15 m, a few ulps).
    #[test]
    fn wheel_on_a_face_in_a_general_frame() {
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let shift = Vec3::new(2.0, -1.0, 0.5);
        let map = |p: Vec3| rot * p + shift;
        let height = 0.295;
        let contact = circle_segment(
            &map(Vec3::new(0.02, 0.0, height)),
            RADIUS,
            &(rot * Vec3::y()),
            &map(Vec3::new(-0.1, 0.0, 0.0)),
            &map(Vec3::new(0.1, 0.0, 0.0)),
        );
        assert!((contact.depth_m - (RADIUS - height)).abs() < 1e-15);
        assert_close(&contact.normal, &(rot * -Vec3::z()), 1e-15);
    }

    /// Rolling past the end b = (0.1, 0, 0) of a face at centre height 0.29 m: 101 centre
    /// positions 1e-9 m apart across the end change the depth by < 1e-9 m each (its slope
    /// is at most 1) and the normal by < 1.01e-9/0.29 (past the corner the normal turns at
    /// up to 1/d rad per metre of travel, d = 0.29 m; 1 % margin for the rounding of the
    /// sample positions, ~1e-8 relative); any jump fails. Beyond the end,
    /// depth and normal are those of the corner: R − |c − b| and (b − c)/|b − c|
    /// (tolerance 1e-15).
    #[test]
    fn rolling_past_the_end_of_a_face_is_continuous() {
        let (a, b) = (Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0));
        let at = |x: f64| circle_segment(&Vec3::new(x, 0.0, 0.29), RADIUS, &Vec3::y(), &a, &b);
        let samples: Vec<ContactPoint> = (-50..=50).map(|k| at(0.1 + k as f64 * 1e-9)).collect();
        for w in samples.windows(2) {
            assert!((w[1].depth_m - w[0].depth_m).abs() < 1e-9);
            assert!((w[1].normal - w[0].normal).norm() < 1.01e-9 / 0.29);
        }
        for &x in &[0.1 + 1e-6, 0.12, 0.2] {
            let c = Vec3::new(x, 0.0, 0.29);
            let contact = at(x);
            let corner = b - c;
            assert!((contact.depth_m - (RADIUS - corner.norm())).abs() < 1e-15);
            assert_close(&contact.normal, &corner.normalize(), 1e-15);
        }
        // Before the end the face is flat under the wheel.
        assert!((at(0.1 - 1e-6).depth_m - 0.01).abs() < 1e-15);
    }

    /// Out-of-plane offsets of the face ends are projected away, also different ones (a
    /// shoe displaced or yawed laterally): the contact equals the in-plane one to 1e-15 m.
    #[test]
    fn out_of_plane_offsets_are_ignored() {
        let c = Vec3::new(0.03, 0.4, 0.28);
        let axis = Vec3::y();
        let (a, b) = (Vec3::new(-0.1, 0.4, 0.01), Vec3::new(0.12, 0.4, -0.02));
        let planar = circle_segment(&c, RADIUS, &axis, &a, &b);
        let offset = circle_segment(&c, RADIUS, &axis, &(a + axis * 0.07), &(b - axis * 0.11));
        assert!((planar.depth_m - offset.depth_m).abs() < 1e-15);
        assert_close(&planar.normal, &offset.normal, 1e-15);
        assert_close(&planar.point_m, &offset.point_m, 1e-15);
        assert!((offset.point_m.y - 0.4).abs() < 1e-15 && offset.normal.y.abs() < 1e-15);
    }

    /// Degenerate cases stay finite: the centre on the face takes the face normal
    /// `axis × (b − a)` (here −z, into a shoe below the face) and depth R; a face of zero
    /// length is a corner; concentric circles get a unit normal in the plane.
    #[test]
    fn degenerate_geometry_is_finite() {
        let (a, b) = (Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0));
        let on_face = circle_segment(&Vec3::zeros(), RADIUS, &Vec3::y(), &a, &b);
        assert_eq!(on_face.normal, -Vec3::z());
        assert_eq!(on_face.depth_m, RADIUS);
        let corner = circle_segment(&Vec3::new(0.0, 0.0, 0.25), RADIUS, &Vec3::y(), &b, &b);
        let expected = b - Vec3::new(0.0, 0.0, 0.25);
        assert!((corner.depth_m - (RADIUS - expected.norm())).abs() < 1e-15);
        let point = circle_segment(&b, RADIUS, &Vec3::y(), &b, &b);
        assert!((point.normal.norm() - 1.0).abs() < 1e-15 && point.normal.y == 0.0);
        for axis in [Vec3::x(), Vec3::y(), Vec3::z(), Vec3::new(0.6, -0.8, 0.0)] {
            let p = Vec3::new(1.0, 2.0, 3.0);
            let concentric = circle_circle(&p, 0.02, &p, 0.03, &axis);
            assert!((concentric.normal.norm() - 1.0).abs() < 1e-15);
            assert!(concentric.normal.dot(&axis).abs() < 1e-15);
            assert!((concentric.depth_m - 0.05).abs() < 1e-15);
            assert!(concentric.point_m.iter().all(|x| x.is_finite()));
        }
    }

    /// Pin (r 0.02) against tooth (r 0.035) with the centres 3-4-5 apart in the x–z plane
    /// and an out-of-plane offset of the tooth: depth = r1 + r2 − 0.05, normal (0.6, 0, 0.8),
    /// point half-way between the two surface points (closed form, tolerance 1e-15).
    #[test]
    fn circle_circle_matches_the_closed_form() {
        let c1 = Vec3::new(1.0, 0.5, 0.2);
        let c2 = c1 + Vec3::new(0.03, 0.09, 0.04);
        let contact = circle_circle(&c1, 0.02, &c2, 0.035, &Vec3::y());
        let n = Vec3::new(0.6, 0.0, 0.8);
        assert!((contact.depth_m - 0.005).abs() < 1e-15);
        assert_close(&contact.normal, &n, 1e-15);
        // Surfaces at 0.02 and 0.05 − 0.035 = 0.015 from c1 along n.
        assert_close(&contact.point_m, &(c1 + n * 0.0175), 1e-15);
        let apart = circle_circle(&c1, 0.02, &(c1 + n * 0.06), 0.035, &Vec3::y());
        assert!((apart.depth_m + 0.005).abs() < 1e-15);
    }

    /// Flat ground: a sample 10 mm under z = 0 is 10 mm deep, normal +z, point at
    /// −5 mm. Sloped ground z = x·tanθ (θ = 0.2 rad): the depth is the exact distance to
    /// the plane, `x sinθ − z cosθ`, and the projected point lies on it (tolerance 1e-15).
    #[test]
    fn point_against_flat_and_sloped_ground() {
        let flat = point_surface(&Vec3::new(1.0, 2.0, -0.01), 0.0, &Vec3::z());
        assert_eq!(flat.depth_m, 0.01);
        assert_eq!(flat.normal, Vec3::z());
        assert_close(&flat.point_m, &Vec3::new(1.0, 2.0, -0.005), 1e-18);
        let theta = 0.2_f64;
        let n = Vec3::new(-theta.sin(), 0.0, theta.cos());
        for p in [Vec3::new(1.5, 0.3, 0.29), Vec3::new(-0.4, 0.0, 0.1)] {
            let contact = point_surface(&p, p.x * theta.tan(), &n);
            let distance = p.x * theta.sin() - p.z * theta.cos();
            assert!((contact.depth_m - distance).abs() < 1e-15);
            assert_eq!(contact.normal, n);
            let foot = p + n * contact.depth_m;
            assert!(n.dot(&foot).abs() < 1e-15, "projection off the plane");
            assert_close(&contact.point_m, &((p + foot) * 0.5), 1e-15);
        }
    }

    /// The decomposition sums back to v_rel, the slip is tangential (tolerance 1e-15
    /// m/s), and body 2 moving against the normal approaches (positive rate).
    #[test]
    fn normal_and_slip_decompose_the_relative_velocity() {
        let n = Vec3::new(1.0, -2.0, 2.0) / 3.0;
        let v_rel = Vec3::new(0.7, 1.9, -3.2);
        let (approach, slip) = normal_and_slip(&n, &v_rel);
        assert_close(&(slip - n * approach), &v_rel, 1e-15);
        assert!(slip.dot(&n).abs() < 1e-15);
        assert!((approach + v_rel.dot(&n)).abs() < 1e-15);
        let (closing, tangential) = normal_and_slip(&Vec3::z(), &Vec3::new(0.4, 0.0, -2.0));
        assert_eq!(closing, 2.0);
        assert_eq!(tangential, Vec3::new(0.4, 0.0, 0.0));
    }
}
