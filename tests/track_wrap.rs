//! The track wrap on the reference study's default tank: belt path, chord walk, closure by
//! the idler travel, skipped wheels and input errors.

use std::f64::consts::{PI, TAU};

use nalgebra::Vector2;
use trackdyn::track::wrap::{BeltPath, PinCircle, SegmentKind, Wrap, WrapError, WrapInput, wrap};

const PITCH: f64 = 0.1524;
/// Face-to-pin offset added to the wheel radii (stands for the shoe geometry).
const FACE_TO_PIN: f64 = 0.05;
const ROAD_WHEEL_X: [f64; 5] = [3.761, 3.008, 2.255, 1.502, 0.749];
const SUPPORT: usize = 1;
const IDLER: usize = 2;
/// First and last road wheel (nearest the idler, nearest the sprocket).
const RW1: usize = 3;
const RW5: usize = 7;

fn circle(name: &str, x: f64, z: f64, radius_m: f64) -> PinCircle {
    PinCircle {
        name: name.to_owned(),
        centre_m: Vector2::new(x, z),
        radius_m,
    }
}

/// Pin circles of the study's default tank (docs/src/reference/study.md), road wheels evenly spaced.
fn study_circles() -> Vec<PinCircle> {
    let sprocket_r = PITCH / (2.0 * (PI / 11.0).sin());
    let mut circles = vec![
        circle("sprocket", 0.0, 0.0, sprocket_r),
        circle("support roll", 2.690, 0.089, 0.158 + FACE_TO_PIN),
        circle("idler", 4.610, 0.001, 0.25 + FACE_TO_PIN),
    ];
    for (k, x) in ROAD_WHEEL_X.iter().enumerate() {
        circles.push(circle(
            &format!("road wheel {}", k + 1),
            *x,
            -0.396,
            0.32 + FACE_TO_PIN,
        ));
    }
    circles
}

fn input(circles: Vec<PinCircle>, shoes: Option<usize>) -> WrapInput {
    WrapInput {
        circles,
        idler: IDLER,
        idler_slide_dir: Vector2::new(1.0, 0.0),
        idler_travel_m: (-0.1, 0.1),
        pitch_m: PITCH,
        shoes,
    }
}

fn study_wrap() -> Wrap {
    wrap(&input(study_circles(), None)).expect("the study geometry wraps")
}

/// Angle difference wrapped to (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

/// Direction of the span into (`into` true) or out of a circle's arc.
fn span_direction(path: &BeltPath, circle: usize, into: bool) -> Vector2<f64> {
    let segs = path.segments();
    let arc = segs
        .iter()
        .position(|s| s.circle() == Some(circle))
        .expect("circle touched");
    let n = segs.len();
    let span = if into {
        (arc + n - 1) % n
    } else {
        (arc + 1) % n
    };
    match segs[span].kind {
        SegmentKind::Line { start_m, end_m, .. } => (end_m - start_m).normalize(),
        SegmentKind::Arc { .. } => panic!("arcs and spans alternate"),
    }
}

#[test]
fn pins_lie_on_the_path_at_the_pitch() {
    let w = study_wrap();
    let n = w.pins_m.len();
    for (k, p) in w.pins_m.iter().enumerate() {
        // Pins are path points from bisection to f64 resolution: 1e-9 m is round-off margin.
        let d = w.path.nearest(*p).distance_m;
        assert!(d < 1e-9, "pin {k} is {d:e} m off the path");
        // Chords from bisection to f64 resolution, the closing one after the idler solve to
        // 1e-13 m: 1e-9 m leaves round-off margin.
        let chord = (w.pins_m[(k + 1) % n] - p).norm();
        assert!((chord - PITCH).abs() < 1e-9, "chord {k}: {chord} m");
    }
    // P_0 is where the path leaves the sprocket towards the support roll: the start of the
    // first span, on the sprocket's pin circle (round-off, 1e-12 m).
    let SegmentKind::Line {
        from: 0,
        to: SUPPORT,
        start_m,
        ..
    } = w.path.segments()[0].kind
    else {
        panic!("the path starts with the span from the sprocket to the support roll");
    };
    assert!((w.pins_m[0] - start_m).norm() < 1e-12);
    assert!((w.pins_m[0].norm() - study_circles()[0].radius_m).abs() < 1e-12);
}

#[test]
fn path_length_is_the_sum_of_independent_spans_and_arcs() {
    let circles = study_circles();
    let path = BeltPath::new(&circles).unwrap();
    assert!(path.skipped().is_empty());
    // Independent: span direction ψ = centre-line angle + asin((r_b − r_a)/D) (circles on
    // the right of the travel), wrap on b = clockwise turn ψ_ab → ψ_bc (all below π here).
    let n = circles.len();
    let psi = |a: &PinCircle, b: &PinCircle| {
        let d = b.centre_m - a.centre_m;
        d.y.atan2(d.x) + ((b.radius_m - a.radius_m) / d.norm()).asin()
    };
    let (mut length, mut turning) = (0.0, 0.0);
    for k in 0..n {
        let (a, b, c) = (&circles[k], &circles[(k + 1) % n], &circles[(k + 2) % n]);
        let d = (b.centre_m - a.centre_m).norm();
        let wrap = angle_diff(psi(a, b), psi(b, c)).max(0.0);
        length += (d * d - (a.radius_m - b.radius_m).powi(2)).sqrt() + b.radius_m * wrap;
        turning += wrap;
    }
    // Both sums add ~16 terms of order 1 m in f64: 1e-12 m is round-off margin.
    assert!((turning - TAU).abs() < 1e-12, "turning {turning}");
    assert!((path.total_length_m() - length).abs() < 1e-12);
    // The segments tile [0, L] and join up (round-off, 1e-12 m).
    let segs = path.segments();
    assert_eq!(segs[0].s_start_m, 0.0);
    assert_eq!(segs[segs.len() - 1].s_end_m, path.total_length_m());
    for pair in segs.windows(2) {
        assert_eq!(pair[0].s_end_m, pair[1].s_start_m);
        let gap = pair[0].point_at(pair[0].s_end_m) - pair[1].point_at(pair[1].s_start_m);
        assert!(gap.norm() < 1e-12);
    }
}

#[test]
fn two_equal_circles_give_twice_the_distance_plus_a_circumference() {
    let (d, r) = (4.61, 0.3);
    let circles = [circle("a", 0.0, 0.0, r), circle("b", d, 0.0, r)];
    let path = BeltPath::new(&circles).unwrap();
    // Closed form 2D + 2πr ≈ 11.1 m; round-off of a few terms: 1e-12 m.
    assert!((path.total_length_m() - (2.0 * d + TAU * r)).abs() < 1e-12);
}

#[test]
fn two_circle_belt_matches_the_closed_form() {
    let all = study_circles();
    let circles = [all[0].clone(), all[IDLER].clone()];
    let path = BeltPath::new(&circles).unwrap();
    let (r1, r2) = (circles[0].radius_m, circles[1].radius_m);
    let dist = (circles[1].centre_m - circles[0].centre_m).norm();
    // The larger circle wraps π + 2β, the smaller π − 2β, β = asin((r2 − r1)/D).
    let beta = ((r2 - r1) / dist).asin();
    let closed = 2.0 * (dist * dist - (r2 - r1).powi(2)).sqrt()
        + r1 * (PI - 2.0 * beta)
        + r2 * (PI + 2.0 * beta);
    // A handful of f64 terms of order 1–10 m: 1e-12 m is round-off margin.
    assert!((path.total_length_m() - closed).abs() < 1e-12);
    // A wrap needs a road wheel as well.
    let err = wrap(&WrapInput {
        idler: 1,
        ..input(circles.to_vec(), None)
    })
    .unwrap_err();
    assert_eq!(
        err,
        WrapError::TooFewCircles {
            count: 2,
            needed: 3
        }
    );
}

#[test]
fn point_and_tangent_are_consistent_and_periodic() {
    let path = BeltPath::new(&study_circles()).unwrap();
    let len = path.total_length_m();
    for k in 0..200 {
        let s = len * (k as f64 + 0.37) / 200.0;
        let t = path.tangent_at(s);
        // Unit vectors from normalised differences and cos/sin: round-off 1e-14.
        assert!((t.norm() - 1.0).abs() < 1e-14);
        // Central difference with h = 1e-6 m: O(h²/r) truncation ≈ 3e-12, round-off
        // ≈ 1e-16/h = 1e-10, except where s ± h crosses a segment end (kink of order h/r in
        // the tangent's derivative); 1e-5 covers both.
        let h = 1e-6;
        let fd = (path.point_at(s + h) - path.point_at(s - h)) / (2.0 * h);
        assert!((fd - t).norm() < 1e-5, "s = {s}");
        // Periodic in s: the arc position is taken modulo L (round-off on s ≈ 20 m, 1e-12).
        assert!((path.point_at(s + len) - path.point_at(s)).norm() < 1e-12);
        assert!((path.point_at(s - len) - path.point_at(s)).norm() < 1e-12);
    }
}

#[test]
fn automatic_count_has_the_idler_within_half_a_shoe_of_travel() {
    let circles = study_circles();
    let r_min = circles
        .iter()
        .map(|c| c.radius_m)
        .fold(f64::INFINITY, f64::min);
    // One more shoe advances the walk by the arc length of one chord, at most that of a chord
    // on the tightest circle.
    let step = 2.0 * r_min * (PITCH / (2.0 * r_min)).asin();
    let mut worst: f64 = 0.0;
    // Nominal idler positions spread over one shoe's worth of travel (~0.08 m).
    for j in 0..10 {
        let mut circles = circles.clone();
        circles[IDLER].centre_m.x += 0.009 * j as f64;
        let w = wrap(&input(circles.clone(), None)).unwrap();
        let kappa =
            span_direction(&w.path, IDLER, true).x - span_direction(&w.path, IDLER, false).x;
        // |t| ≤ step/(2κ) (module doc) with κ = dL/dt at the solution; κ varies over the
        // offset because the spans at the idler turn by ≲ |t|/(span length ≈ 0.9 m), under
        // 1 % of κ for |t| ≤ 0.04 m: 2 % margin.
        let bound = 1.02 * step / (2.0 * kappa);
        let t = w.idler_offset_m;
        assert!(t.abs() <= bound, "j = {j}: |t| = {t} > {bound}");
        worst = worst.max(t.abs() / bound);
        // The neighbouring counts close further from the nominal idler position, or not at all.
        let n = w.pins_m.len();
        for other in [n - 1, n + 1] {
            if let Ok(o) = wrap(&input(circles.clone(), Some(other))) {
                assert!(o.idler_offset_m.abs() >= t.abs());
            }
        }
    }
    // The sweep must have exercised the bound, not just small offsets.
    assert!(worst > 0.7, "largest |t|/bound {worst}");
}

#[test]
fn requested_count_matches_the_automatic_choice() {
    let auto = study_wrap();
    let requested = wrap(&input(study_circles(), Some(auto.pins_m.len()))).unwrap();
    assert_eq!(requested, auto);
}

#[test]
fn too_many_shoes_are_refused_with_the_counts_that_close() {
    let auto = study_wrap();
    let n = auto.pins_m.len();
    let err = wrap(&input(study_circles(), Some(n + 6))).unwrap_err();
    let WrapError::ShoeCountCannotClose {
        shoes,
        needed_offset_m,
        min_m,
        max_m,
        closing,
    } = &err
    else {
        panic!("unexpected {err}");
    };
    assert_eq!((*shoes, *min_m, *max_m), (n + 6, -0.1, 0.1));
    assert!(*needed_offset_m > 0.1, "needs {needed_offset_m}");
    assert!(
        closing
            .iter()
            .any(|&(k, t)| k == n && t == auto.idler_offset_m)
    );
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("{} shoes", n + 6)) && msg.contains("+0.100"),
        "{msg}"
    );
}

#[test]
fn no_travel_leaves_no_count_that_closes() {
    let err = wrap(&WrapInput {
        idler_travel_m: (0.0, 0.0),
        ..input(study_circles(), None)
    })
    .unwrap_err();
    let WrapError::NoShoeCountCloses {
        fewer,
        fewer_offset_m,
        more,
        more_offset_m,
        ..
    } = err
    else {
        panic!("unexpected {err}");
    };
    assert_eq!(fewer + 1, more);
    assert!(fewer_offset_m < 0.0 && more_offset_m > 0.0);
}

#[test]
fn overlapping_circles_are_named() {
    let mut circles = study_circles();
    circles[RW1 + 1].centre_m.x = ROAD_WHEEL_X[0] - 0.70; // 0.70 m < 2 × 0.37 m
    let err = wrap(&input(circles, None)).unwrap_err();
    assert!(
        matches!(&err, WrapError::Overlap { a, b, .. } if a == "road wheel 1" && b == "road wheel 2"),
        "{err}"
    );
    // The idler sliding 0.4 m forward would run into road wheel 1.
    let err = wrap(&WrapInput {
        idler_travel_m: (-0.4, 0.1),
        ..input(study_circles(), None)
    })
    .unwrap_err();
    assert!(
        matches!(&err, WrapError::IdlerTravelOverlap { other, .. } if other == "road wheel 1"),
        "{err}"
    );
}

#[test]
fn raised_road_wheel_is_skipped_and_untouched() {
    let mut circles = study_circles();
    let raised = RW1 + 2; // road wheel 3
    circles[raised].centre_m.y += 0.1;
    let w = wrap(&input(circles.clone(), None)).unwrap();
    assert_eq!(w.skipped, vec![raised]);
    assert_eq!(w.path.skipped(), [raised]);
    for seg in w.path.segments() {
        match seg.kind {
            SegmentKind::Line { from, to, .. } => assert!(from != raised && to != raised),
            SegmentKind::Arc { circle, .. } => assert_ne!(circle, raised),
        }
    }
    // The span from road wheel 2 to 4 passes 0.1 m below it (exact nearest point; round-off).
    let c = &circles[raised];
    let gap = w.path.nearest(c.centre_m).distance_m - c.radius_m;
    assert!((gap - 0.1).abs() < 1e-12, "gap {gap}");
}

#[test]
fn lowered_support_roll_is_skipped() {
    let mut circles = study_circles();
    // Top at 0.12 m, below the sprocket–idler span (≈ 0.288 m at x = 2.69 m); smaller, for
    // its pin circle to clear road wheel 2's.
    circles[SUPPORT].centre_m.y = 0.0;
    circles[SUPPORT].radius_m = 0.12;
    let w = wrap(&input(circles.clone(), None)).unwrap();
    assert_eq!(w.skipped, vec![SUPPORT]);
    assert!(matches!(
        w.path.segments()[0].kind,
        SegmentKind::Line {
            from: 0,
            to: IDLER,
            ..
        }
    ));
    assert!(w.shoes_between(0, SUPPORT).is_empty());
    let c = &circles[SUPPORT];
    assert!(w.path.nearest(c.centre_m).distance_m > c.radius_m + 0.16);
    // A support roll given after the idler lies outside the path through the others.
    let mut reordered = study_circles();
    let roll = reordered.remove(SUPPORT);
    reordered.insert(IDLER, roll);
    let err = wrap(&WrapInput {
        idler: 1,
        ..input(reordered, None)
    })
    .unwrap_err();
    assert!(
        matches!(&err, WrapError::OutsideLoop { name } if name == "support roll"),
        "{err}"
    );
}

#[test]
fn shoes_point_forward_on_the_upper_run_and_back_on_the_lower() {
    let w = study_wrap();
    let (n, path) = (w.pins_m.len(), &w.path);
    let s_pin = |k: usize| path.nearest(w.pins_m[k % n]).s_m;
    let heading = |s: f64| {
        let t = path.tangent_at(s);
        t.y.atan2(t.x)
    };
    for (k, shoe) in w.shoes.iter().enumerate() {
        // On a convex path travelled clockwise, a chord's direction lies between the
        // tangents at its ends (headings fall along the path); 1e-12 rad of round-off.
        let (before, after) = (heading(s_pin(k)), heading(s_pin(k + 1)));
        assert!(angle_diff(before, shoe.angle_rad) >= -1e-12, "shoe {k}");
        assert!(angle_diff(shoe.angle_rad, after) >= -1e-12, "shoe {k}");
    }
    let upper = w.shoes_between(0, IDLER);
    let spans = [w.shoes_between(0, SUPPORT), w.shoes_between(SUPPORT, IDLER)];
    assert_eq!(upper.len(), spans[0].len() + spans[1].len());
    assert!(!spans[0].is_empty() && !spans[1].is_empty());
    let idler_arc = path
        .segments()
        .iter()
        .find(|s| s.circle() == Some(IDLER))
        .unwrap();
    let mut before_idler = 0;
    for &k in upper
        .iter()
        .filter(|&&k| s_pin(k + 1) <= idler_arc.s_start_m)
    {
        // Before the idler the path heads between the upper spans' directions, 0.0099 rad
        // (rising 26.5 mm over 2.69 m) and 0.0021 rad: the shoes point +x.
        let a = w.shoes[k].angle_rad;
        assert!(a.abs() < 0.01, "shoe {k}: {a} rad");
        assert_eq!(w.shoes[k].on, None);
        before_idler += 1;
    }
    // At most the last shoe straddles onto the idler.
    assert!(before_idler + 1 >= upper.len());
    let z_ground = -0.396 - (0.32 + FACE_TO_PIN);
    let on_line = |k: usize| (w.pins_m[k % n].y - z_ground).abs() < 1e-12;
    let lower: Vec<usize> = w
        .shoes_between(RW1, RW5)
        .into_iter()
        .filter(|&k| on_line(k) && on_line(k + 1))
        .collect();
    // Four 0.753 m spans between the road wheels hold at least four whole shoes each.
    assert!(lower.len() >= 16, "{} shoes", lower.len());
    for &k in &lower {
        // Road wheels of equal radius at equal height: a horizontal span, −x (round-off).
        let a = w.shoes[k].angle_rad;
        assert!(angle_diff(a, PI).abs() < 1e-12, "shoe {k}: {a} rad");
    }
    // Arcs hold shoes too: about 0.79 m of idler arc at 0.1524 m a shoe.
    let on_idler = w.shoes.iter().filter(|s| s.on == Some(IDLER)).count();
    assert!((4..=6).contains(&on_idler), "{on_idler} shoes on the idler");
    assert!(w.shoes.iter().any(|s| s.on == Some(0)));
}

#[test]
fn bad_inputs_are_refused() {
    let base = input(study_circles(), None);
    type Expect = fn(&WrapError) -> bool;
    let cases: Vec<(WrapInput, Expect)> = vec![
        (
            WrapInput {
                pitch_m: 0.0,
                ..base.clone()
            },
            |e| matches!(e, WrapError::BadPitch { .. }),
        ),
        (
            WrapInput {
                pitch_m: 0.5,
                ..base.clone()
            },
            |e| matches!(e, WrapError::PitchTooLong { name, .. } if name == "support roll"),
        ),
        (
            WrapInput {
                idler: 0,
                ..base.clone()
            },
            |e| matches!(e, WrapError::BadIdlerIndex { .. }),
        ),
        (
            WrapInput {
                idler: 8,
                ..base.clone()
            },
            |e| matches!(e, WrapError::BadIdlerIndex { .. }),
        ),
        (
            WrapInput {
                idler_slide_dir: Vector2::zeros(),
                ..base.clone()
            },
            |e| matches!(e, WrapError::BadSlideDirection { .. }),
        ),
        (
            WrapInput {
                idler_slide_dir: Vector2::new(-1.0, 0.0),
                ..base.clone()
            },
            |e| matches!(e, WrapError::SlideDoesNotLengthen { .. }),
        ),
        (
            WrapInput {
                idler_travel_m: (0.01, 0.1),
                ..base.clone()
            },
            |e| matches!(e, WrapError::BadTravel { .. }),
        ),
        (
            WrapInput {
                shoes: Some(0),
                ..base.clone()
            },
            |e| matches!(e, WrapError::ShoeCountCannotClose { shoes: 0, .. }),
        ),
    ];
    for (case, expected) in cases {
        let err = wrap(&case).unwrap_err();
        assert!(expected(&err), "unexpected {err}");
    }
    let mut circles = study_circles();
    circles[RW5].radius_m = -0.37;
    let err = wrap(&input(circles, None)).unwrap_err();
    assert!(
        matches!(&err, WrapError::BadRadius { name, .. } if name == "road wheel 5"),
        "{err}"
    );
}
