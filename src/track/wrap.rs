//! The track wrap: the initial placement of the shoes on the belt path around the wheels.
//!
//! Pure 2-D geometry in the track's X–Z plane (see [`super::path`] for the frame, the belt
//! path and its arc length `s`, which starts where the path leaves the sprocket).
//!
//! # Chord walk
//!
//! Pins sit on the path at chord distance `p` (the pitch): `P_0` = the path start, and
//! `P_{k+1}` = the first point `X(s)` ahead of `P_k` with `|X(s) − P_k| = p`, found by scanning
//! segment ends ahead until the chord reaches `p` and bisecting to f64 resolution. On an arc
//! of radius r the chord grows monotonically up to the diameter, so `p < 2r` is required for
//! every circle; monotonicity is checked at the segment ends scanned and by the sign of the
//! chord's rate `t(s)·(X(s) − P_k)` at the root.
//!
//! # Closure by idler travel
//!
//! Sliding the idler by `t` along the unit direction `v` changes the path. With `s_N(t)` the
//! unwrapped arc position of pin N and `L(t)` the path length, N shoes close the loop
//! (`P_N = P_0`) where `e_N(t) = s_N(t) − L(t) = 0`. Moving a circle by `δ` lengthens the belt by
//! `δ·(t_in − t_out)` (unit directions of its incoming and outgoing spans), so
//! `κ = dL/dt = v·(t_in − t_out)` must be positive at both travel ends, and `e_N` falls with
//! `t` at about that rate (`s_N` barely moves). The counts closing within `[t_min, t_max]` are
//! therefore `N_min ..= N_max`: `N_min` the first k with `s_k(t_min) ≥ L(t_min)`, `N_max` the
//! last k with `s_k(t_max) ≤ L(t_max)`. Each is solved for t by bisection to 1e-13 m.
//!
//! With no count given, the closing count with the smallest |t| is chosen (the smaller count
//! on a tie). One more shoe advances `s_N` by the arc length of one chord, between `p` and
//! `p⁺ = 2·r_min·asin(p/(2·r_min))`, so the closing offsets of consecutive counts are about
//! `p⁺/κ` apart and the chosen one has `|t| ≲ p⁺/(2κ)` when the travel is wide enough.

use nalgebra::Vector2;

use super::path::validate_circles;
pub use super::path::{BeltPath, PathPoint, PinCircle, Segment, SegmentKind};

/// Allowed drop of the chord between scanned segment ends before it counts as shrinking \[m\].
const CHORD_TOL_M: f64 = 1e-12;
/// Resolution of the closing idler offset \[m\].
const OFFSET_TOL_M: f64 = 1e-13;
/// Shortest pitch accepted \[m\]: keeps the walk's pin count (loop length / pitch) sane.
const MIN_PITCH_M: f64 = 1e-3;
/// Enough halvings to reach f64 resolution on any interval met here.
const MAX_BISECTIONS: usize = 200;

/// What to wrap: the wheels, the idler's slide, the pitch and the shoe count.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapInput {
    /// The wheels in loop order: sprocket first, then the support rolls from the sprocket
    /// towards the idler (the upper run), the idler, then the road wheels from the idler
    /// back towards the sprocket (the lower run). All wheels lie inside the loop.
    pub circles: Vec<PinCircle>,
    /// Index in `circles` of the idler, which slides to close the loop.
    pub idler: usize,
    /// Direction (x, z) in which the idler slides when the track is lengthened (normalised
    /// here; the offsets are measured along the unit vector).
    pub idler_slide_dir: Vector2<f64>,
    /// Allowed idler travel along `idler_slide_dir` from its nominal centre \[m\]: (min, max), min ≤ 0 ≤ max.
    pub idler_travel_m: (f64, f64),
    /// Pin-to-pin distance of a shoe \[m\], at least 1 mm and shorter than every pin-circle diameter.
    pub pitch_m: f64,
    /// Number of shoes, or None: choose the count whose closing idler travel is nearest 0.
    pub shoes: Option<usize>,
}

/// Why a wrap cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WrapError {
    #[error("{count} pin circle(s) given; at least {needed} are needed")]
    TooFewCircles { count: usize, needed: usize },
    #[error("pin circle '{name}' has radius {radius_m} m; it must be positive and finite")]
    BadRadius { name: String, radius_m: f64 },
    #[error("pin circle '{name}' has a non-finite centre ({x_m}, {z_m}) m")]
    BadCentre { name: String, x_m: f64, z_m: f64 },
    #[error("the track pitch is {pitch_m} m; it must be finite and at least {MIN_PITCH_M} m")]
    BadPitch { pitch_m: f64 },
    #[error("idler index {idler} must name one of the {count} circles other than the sprocket (0)")]
    BadIdlerIndex { idler: usize, count: usize },
    #[error("the idler slide direction ({x}, {z}) must be a finite non-zero vector")]
    BadSlideDirection { x: f64, z: f64 },
    #[error("the idler travel [{min_m}, {max_m}] m must be finite with min ≤ 0 ≤ max")]
    BadTravel { min_m: f64, max_m: f64 },
    #[error(
        "pitch {pitch_m} m is not shorter than the diameter {diameter_m:.4} m of pin circle \
         '{name}': a shoe cannot wrap it"
    )]
    PitchTooLong {
        name: String,
        pitch_m: f64,
        diameter_m: f64,
    },
    #[error(
        "pin circles '{a}' and '{b}' overlap: centres {distance_m:.4} m apart, radii sum \
         {radii_m:.4} m"
    )]
    Overlap {
        a: String,
        b: String,
        distance_m: f64,
        radii_m: f64,
    },
    #[error(
        "the idler at offset {offset_m:+.4} m (within its travel) overlaps pin circle \
         '{other}': centres {distance_m:.4} m apart, radii sum {radii_m:.4} m; limit the travel"
    )]
    IdlerTravelOverlap {
        other: String,
        offset_m: f64,
        distance_m: f64,
        radii_m: f64,
    },
    #[error(
        "the {role} '{name}' does not touch the taut belt: it lies inside its neighbours' span"
    )]
    NotTouched { name: String, role: &'static str },
    #[error(
        "pin circle '{name}' lies outside the belt path through the others: list the circles \
         in loop order (sprocket, support rolls towards the idler, idler, road wheels back)"
    )]
    OutsideLoop { name: String },
    #[error(
        "the belt turns {turning_rad:.6} rad instead of 2π round the circles: list them in loop \
         order (sprocket, support rolls towards the idler, idler, road wheels back)"
    )]
    NotConvexLoop { turning_rad: f64 },
    #[error(
        "sliding the idler along ({x:.4}, {z:.4}) at offset {offset_m:+.4} m changes the belt \
         length at {rate:.4} m/m, it must lengthen it: reverse idler_slide_dir"
    )]
    SlideDoesNotLengthen {
        x: f64,
        z: f64,
        offset_m: f64,
        rate: f64,
    },
    #[error(
        "the chord of pitch {pitch_m} m does not grow monotonically along the path near \
         s = {s_m:.4} m: the pitch is too long for the wheel radii"
    )]
    ChordNotMonotone { pitch_m: f64, s_m: f64 },
    #[error(
        "{shoes} shoes cannot close the loop within the idler travel [{min_m:+.3}, {max_m:+.3}] \
         m: they would need the idler at about {needed_offset_m:+.3} m; counts closing within \
         the travel: {}", closing_list(.closing)
    )]
    ShoeCountCannotClose {
        shoes: usize,
        needed_offset_m: f64,
        min_m: f64,
        max_m: f64,
        /// (count, idler offset) of every count that closes within the travel.
        closing: Vec<(usize, f64)>,
    },
    #[error(
        "no shoe count closes the loop within the idler travel [{min_m:+.3}, {max_m:+.3}] m: \
         {fewer} shoes need the idler at about {fewer_offset_m:+.3} m, {more} shoes at about \
         {more_offset_m:+.3} m; widen the travel or change the pitch"
    )]
    NoShoeCountCloses {
        min_m: f64,
        max_m: f64,
        fewer: usize,
        fewer_offset_m: f64,
        more: usize,
        more_offset_m: f64,
    },
}

fn closing_list(closing: &[(usize, f64)]) -> String {
    if closing.is_empty() {
        return "none".to_owned();
    }
    let items: Vec<String> = closing
        .iter()
        .map(|(n, t)| format!("{n} (idler at {t:+.3} m)"))
        .collect();
    items.join(", ")
}

/// Bisection for a sign change of `f` between `lo` and `hi`, down to `tol` or f64 resolution.
fn bisect<E>(
    mut lo: f64,
    mut hi: f64,
    tol: f64,
    mut f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, E> {
    let lo_negative = f(lo)? < 0.0;
    for _ in 0..MAX_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if hi - lo <= tol || mid <= lo || mid >= hi {
            break;
        }
        if (f(mid)? < 0.0) == lo_negative {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Unwrapped arc position of the first point ahead of `s_k` at chord distance `pitch`.
fn next_pin(path: &BeltPath, s_k: f64, pitch: f64) -> Result<f64, WrapError> {
    let p = path.point_at(s_k);
    let (len, count) = (path.total_length_m(), path.segments().len());
    let chord = |s: f64| Ok::<f64, WrapError>((path.point_at(s) - p).norm() - pitch);
    let not_monotone = |s_m: f64| WrapError::ChordNotMonotone {
        pitch_m: pitch,
        s_m: s_m.rem_euclid(len),
    };
    let mut base = (s_k / len).floor() * len;
    let mut j = path.segment_index_at(s_k - base);
    let (mut lo, mut f_lo) = (s_k, -pitch);
    for _ in 0..=2 * count {
        let hi = base + path.segments()[j].s_end_m;
        let f_hi = chord(hi)?;
        if f_hi >= 0.0 {
            let s = bisect(lo, hi, 0.0, chord)?;
            return if path.tangent_at(s).dot(&(path.point_at(s) - p)) > 0.0 {
                Ok(s)
            } else {
                Err(not_monotone(s))
            };
        }
        if f_hi < f_lo - CHORD_TOL_M {
            return Err(not_monotone(hi));
        }
        (lo, f_lo) = (lo.max(hi), f_hi);
        j += 1;
        if j == count {
            (j, base) = (0, base + len);
        }
    }
    Err(not_monotone(s_k))
}

/// Arc positions `s_0 = 0, s_1, …` of the chord walk: `steps + 1` of them, or with `steps`
/// None up to and including the first at or beyond one lap.
fn chord_walk(path: &BeltPath, pitch: f64, steps: Option<usize>) -> Result<Vec<f64>, WrapError> {
    let mut walk = vec![0.0];
    loop {
        let last = walk[walk.len() - 1];
        let done = match steps {
            Some(n) => walk.len() > n,
            None => last >= path.total_length_m(),
        };
        if done {
            return Ok(walk);
        }
        walk.push(next_pin(path, last, pitch)?);
    }
}

/// `dL/dt` of the belt length for the idler sliding along `dir`: `dir·(t_in − t_out)`.
fn length_rate(path: &BeltPath, idler_arc: usize, dir: Vector2<f64>) -> f64 {
    let n = path.segments().len();
    let t_in = path.segments()[(idler_arc + n - 1) % n].tangent_at(0.0);
    let t_out = path.segments()[(idler_arc + 1) % n].tangent_at(0.0);
    dir.dot(&(t_in - t_out))
}

/// One end of the idler travel: the lap walk there and the rate of the belt length.
struct TravelEnd {
    offset_m: f64,
    length_m: f64,
    walk: Vec<f64>,
    rate: f64,
}

impl TravelEnd {
    /// Idler offset at which `shoes` would close, extrapolated linearly from this end (one
    /// pitch per shoe beyond the lap walk).
    fn estimate(&self, shoes: usize, pitch: f64) -> f64 {
        let last = self.walk.len() - 1;
        let s = match self.walk.get(shoes) {
            Some(&s) => s,
            None => self.walk[last] + (shoes - last) as f64 * pitch,
        };
        self.offset_m + (s - self.length_m) / self.rate
    }
}

/// The validated wrap problem: the belt path as a function of the idler offset.
struct Closure<'a> {
    input: &'a WrapInput,
    dir: Vector2<f64>,
}

impl Closure<'_> {
    fn path_at(&self, offset_m: f64) -> Result<(BeltPath, usize), WrapError> {
        let mut circles = self.input.circles.clone();
        circles[self.input.idler].centre_m += self.dir * offset_m;
        let path = BeltPath::new(&circles)?;
        match path.arc_index(self.input.idler) {
            Some(arc) => Ok((path, arc)),
            None => {
                let name = circles[self.input.idler].name.clone();
                Err(WrapError::NotTouched {
                    name,
                    role: "idler",
                })
            }
        }
    }

    fn travel_end(&self, offset_m: f64) -> Result<TravelEnd, WrapError> {
        let (path, arc) = self.path_at(offset_m)?;
        let rate = length_rate(&path, arc, self.dir);
        if rate <= 0.0 {
            let (x, z) = (self.dir.x, self.dir.y);
            return Err(WrapError::SlideDoesNotLengthen {
                x,
                z,
                offset_m,
                rate,
            });
        }
        let walk = chord_walk(&path, self.input.pitch_m, None)?;
        Ok(TravelEnd {
            offset_m,
            length_m: path.total_length_m(),
            walk,
            rate,
        })
    }

    /// Idler offset at which `shoes` close the loop; `e_N` must change sign over the travel.
    fn solve(&self, shoes: usize) -> Result<f64, WrapError> {
        let (min, max) = self.input.idler_travel_m;
        bisect(min, max, OFFSET_TOL_M, |t| {
            let (path, _) = self.path_at(t)?;
            Ok(chord_walk(&path, self.input.pitch_m, Some(shoes))?[shoes] - path.total_length_m())
        })
    }
}

fn validate(input: &WrapInput) -> Result<Vector2<f64>, WrapError> {
    let circles = &input.circles;
    validate_circles(circles, 3)?;
    let pitch_m = input.pitch_m;
    if !(MIN_PITCH_M..f64::INFINITY).contains(&pitch_m) {
        return Err(WrapError::BadPitch { pitch_m });
    }
    if input.idler == 0 || input.idler >= circles.len() {
        return Err(WrapError::BadIdlerIndex {
            idler: input.idler,
            count: circles.len(),
        });
    }
    let (x, z) = (input.idler_slide_dir.x, input.idler_slide_dir.y);
    let norm = input.idler_slide_dir.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(WrapError::BadSlideDirection { x, z });
    }
    let dir = input.idler_slide_dir / norm;
    let (min_m, max_m) = input.idler_travel_m;
    if !(min_m.is_finite() && max_m.is_finite() && min_m <= 0.0 && max_m >= 0.0) {
        return Err(WrapError::BadTravel { min_m, max_m });
    }
    if let Some(c) = circles.iter().find(|c| pitch_m >= 2.0 * c.radius_m) {
        let (name, diameter_m) = (c.name.clone(), 2.0 * c.radius_m);
        return Err(WrapError::PitchTooLong {
            name,
            pitch_m,
            diameter_m,
        });
    }
    let idler = &circles[input.idler];
    for (k, c) in circles
        .iter()
        .enumerate()
        .filter(|&(k, _)| k != input.idler)
    {
        let offset_m = (c.centre_m - idler.centre_m).dot(&dir).clamp(min_m, max_m);
        let distance_m = (idler.centre_m + dir * offset_m - c.centre_m).norm();
        let radii_m = idler.radius_m + c.radius_m;
        if distance_m < radii_m {
            let other = circles[k].name.clone();
            return Err(WrapError::IdlerTravelOverlap {
                other,
                offset_m,
                distance_m,
                radii_m,
            });
        }
    }
    Ok(dir)
}

/// A shoe placed on the path: shoe k spans pins k and k + 1 (cyclic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShoePlacement {
    /// Midpoint of its two pins (x, z) \[m\].
    pub centre_m: Vector2<f64>,
    /// `atan2(dz, dx)` of pin k + 1 − pin k: the shoe's x axis in the X–Z plane \[rad\].
    pub angle_rad: f64,
    /// The circle whose arc holds the path point nearest the centre; None on a span.
    pub on: Option<usize>,
    /// Index into the path's segments of the segment holding that nearest point.
    pub segment: usize,
}

/// The wrapped track: the path at the closing idler offset and the shoes on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Wrap {
    /// The belt path with the idler at `idler_centre_m`.
    pub path: BeltPath,
    /// Idler offset along the (unit) slide direction from its nominal centre \[m\].
    pub idler_offset_m: f64,
    pub idler_centre_m: Vector2<f64>,
    /// Pin centres P_0 … P_{N−1}; P_0 where the path leaves the sprocket (s = 0).
    pub pins_m: Vec<Vector2<f64>>,
    pub shoes: Vec<ShoePlacement>,
    /// Circles the taut belt does not touch.
    pub skipped: Vec<usize>,
}

impl Wrap {
    /// Shoes whose centres lie on the span(s) from leaving circle `a` to reaching circle `b`
    /// along the loop (arcs of circles between them excluded; the whole loop bar a's arc when
    /// `a == b`); empty if either circle is skipped or out of range.
    pub fn shoes_between(&self, a: usize, b: usize) -> Vec<usize> {
        let (Some(from), Some(to)) = (self.path.arc_index(a), self.path.arc_index(b)) else {
            return Vec::new();
        };
        let n = self.path.segments().len();
        // Segments strictly between the two arcs, counted ahead of a's arc (n − 1 if a == b).
        let between = (to + n - from - 1) % n;
        let on_span = |seg: usize| {
            (1..=between).contains(&((seg + n - from) % n))
                && self.path.segments()[seg].circle().is_none()
        };
        (0..self.shoes.len())
            .filter(|&k| on_span(self.shoes[k].segment))
            .collect()
    }
}

/// Wraps the track: builds the belt path, walks the pins at the pitch from the sprocket and
/// slides the idler within its travel until the loop closes (see the module doc).
pub fn wrap(input: &WrapInput) -> Result<Wrap, WrapError> {
    let dir = validate(input)?;
    let closure = Closure { input, dir };
    let pitch = input.pitch_m;
    let (min_m, max_m) = input.idler_travel_m;
    let (lo, hi) = (closure.travel_end(min_m)?, closure.travel_end(max_m)?);
    let n_min = lo.walk.len() - 1;
    let last = hi.walk.len() - 1;
    let n_max = if hi.walk[last] > hi.length_m {
        last - 1
    } else {
        last
    };
    let closing = || {
        (n_min..=n_max)
            .map(|n| Ok((n, closure.solve(n)?)))
            .collect::<Result<Vec<_>, WrapError>>()
    };
    let (shoes, offset) = match input.shoes {
        Some(n) if (n_min..=n_max).contains(&n) => (n, closure.solve(n)?),
        Some(n) => {
            let needed_offset_m = if n < n_min {
                lo.estimate(n, pitch)
            } else {
                hi.estimate(n, pitch)
            };
            let closing = closing()?;
            return Err(WrapError::ShoeCountCannotClose {
                shoes: n,
                needed_offset_m,
                min_m,
                max_m,
                closing,
            });
        }
        None => match closing()?
            .into_iter()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        {
            Some(best) => best,
            None => {
                return Err(WrapError::NoShoeCountCloses {
                    min_m,
                    max_m,
                    fewer: n_min - 1,
                    fewer_offset_m: lo.estimate(n_min - 1, pitch),
                    more: n_min,
                    more_offset_m: hi.estimate(n_min, pitch),
                });
            }
        },
    };
    let (path, _) = closure.path_at(offset)?;
    let walk = chord_walk(&path, pitch, Some(shoes))?;
    let pins_m: Vec<Vector2<f64>> = walk[..shoes].iter().map(|&s| path.point_at(s)).collect();
    let shoes = (0..shoes)
        .map(|k| {
            let (a, b) = (pins_m[k], pins_m[(k + 1) % shoes]);
            let centre_m = (a + b) * 0.5;
            let segment = path.nearest(centre_m).segment;
            let on = path.segments()[segment].circle();
            ShoePlacement {
                centre_m,
                angle_rad: (b.y - a.y).atan2(b.x - a.x),
                on,
                segment,
            }
        })
        .collect();
    Ok(Wrap {
        skipped: path.skipped().to_vec(),
        path,
        idler_offset_m: offset,
        idler_centre_m: input.circles[input.idler].centre_m + dir * offset,
        pins_m,
        shoes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(x: f64, z: f64, radius_m: f64) -> PinCircle {
        PinCircle {
            name: format!("({x}, {z})"),
            centre_m: Vector2::new(x, z),
            radius_m,
        }
    }

    /// Sprocket, idler at (4.6, 0), one road wheel.
    fn triangle() -> Vec<PinCircle> {
        vec![
            circle(0.0, 0.0, 0.27),
            circle(4.6, 0.0, 0.3),
            circle(2.3, -0.4, 0.37),
        ]
    }

    #[test]
    fn length_rate_is_the_derivative_of_the_belt_length() {
        let dir = Vector2::new(0.8, -0.6);
        let length = |t: f64| {
            let mut circles = triangle();
            circles[1].centre_m += dir * t;
            BeltPath::new(&circles).unwrap().total_length_m()
        };
        let path = BeltPath::new(&triangle()).unwrap();
        let rate = length_rate(&path, path.arc_index(1).unwrap(), dir);
        // Central difference, h = 1e-5 m: truncation O(h² L'''), about 1e-10, round-off
        // 1e-15/h = 1e-10; 1e-8 covers both.
        let h = 1e-5;
        assert!((rate - (length(h) - length(-h)) / (2.0 * h)).abs() < 1e-8);
    }

    #[test]
    fn chord_walk_steps_round_an_arc_by_the_chord_angle() {
        let path = BeltPath::new(&triangle()).unwrap();
        let pitch = 0.15;
        let walk = chord_walk(&path, pitch, None).unwrap();
        let arc = &path.segments()[path.arc_index(1).unwrap()];
        let SegmentKind::Arc {
            centre_m, radius_m, ..
        } = arc.kind
        else {
            unreachable!("arc_index names an arc")
        };
        let inside: Vec<f64> = walk
            .iter()
            .copied()
            .filter(|&s| s >= arc.s_start_m && s <= arc.s_end_m)
            .collect();
        assert!(inside.len() >= 3);
        let expected = 2.0 * (pitch / (2.0 * radius_m)).asin();
        for pair in inside.windows(2) {
            let [a, b] = [pair[0], pair[1]].map(|s| path.point_at(s) - centre_m);
            // Angle between the radii of consecutive pins on one arc (round-off, 1e-12 rad).
            let angle = (a.x * b.y - a.y * b.x).atan2(a.dot(&b)).abs();
            assert!((angle - expected).abs() < 1e-12);
            // The walk advances by the arc, not the chord, there (round-off, 1e-12 m).
            assert!((pair[1] - pair[0] - expected * radius_m).abs() < 1e-12);
        }
        // One lap: the last position is the first at or beyond the length.
        let len = path.total_length_m();
        assert!(walk[walk.len() - 1] >= len && walk[walk.len() - 2] < len);
    }

    #[test]
    fn bisection_reaches_f64_resolution() {
        let root = bisect(0.0, 2.0, 0.0, |x| Ok::<f64, ()>(x * x - 2.0)).unwrap();
        assert!((root - 2f64.sqrt()).abs() <= 4.0 * f64::EPSILON);
        let root = bisect(-1.0, 1.0, 1e-13, |x| Ok::<f64, ()>(0.25 - x)).unwrap();
        assert!((root - 0.25).abs() < 1e-13);
    }

    #[test]
    fn wrap_closes_a_triangle_with_an_unnormalised_slide() {
        let input = WrapInput {
            circles: triangle(),
            idler: 1,
            idler_slide_dir: Vector2::new(2.0, 0.0),
            idler_travel_m: (-0.1, 0.1),
            pitch_m: 0.15,
            shoes: None,
        };
        let w = wrap(&input).unwrap();
        let n = w.pins_m.len();
        // The slide direction is taken as its unit vector.
        assert_eq!(w.idler_centre_m, Vector2::new(4.6 + w.idler_offset_m, 0.0));
        // Closing chord after the idler solve to 1e-13 m (round-off margin, 1e-10 m).
        assert!(((w.pins_m[n - 1] - w.pins_m[0]).norm() - 0.15).abs() < 1e-10);
    }
}
