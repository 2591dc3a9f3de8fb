//! Roads: the ground the vehicle drives on, as a C1 height field z(x, y) with its exact
//! gradient (the engine's [`Surface`]).
//!
//! A road file (`roads/*.ron`) holds a [`RoadSpec`]:
//!
//! ```text
//! Road(
//!     name: "iso8608_e",
//!     track_width_m: 2.54,            // track centre lines at y = ±1.27 m (default 2.54)
//!     kind: Iso8608(class: E, band_cpm: (0.01, 10.0), length_m: 307.5, spacing_m: 0.02,
//!                   seed: 8608, tracks: Isotropic, lead_in_m: 10.0),
//!     trend: (grade: -0.0074),        // optional: z += grade·x
//! )
//! ```
//!
//! Kinds: `Flat`; `Sine(..)` ([`sine::SineSpec`]); `Iso8608(..)` ([`iso8608::IsoSpec`]);
//! `Profile(csv: "file.csv")` ([`profile::ProfileSpec`]). World frame: x forward along the
//! road, y left, z up; heights are relative to the road datum (a scenario adds its ground
//! level). The left track's centre line is at y = +track_width/2, the right's at −track_width/2.
//!
//! How the two tracks meet: a road given as two track profiles (ISO `Identical`/`Isotropic`,
//! CSV) is z = z_R(x) + s(y)·(z_L(x) − z_R(x)) with the smoothstep s = 3u² − 2u³,
//! u = (y + b/2)/b, between the centre lines, and constant in y beyond them. s has zero
//! slope at both lines, so the surface is C1 across y; each track's centre line and
//! everything outside it carry exactly that track's profile (what the profile means), and
//! the inner half of a pad sees a small share of the other track (4 % at 0.3 m inside the
//! centre line for b = 2.54 m). `Surface2d` has a height that varies across the pads too.

pub mod coherence;
pub mod field2d;
pub mod grid;
pub mod iso8608;
pub mod profile;
pub mod sine;
pub mod spectrum;

use crate::engine::contact::ground::Surface;
use crate::input::{Checker, InputError, parse_ron};
use grid::{Curve, Grid2, left_weight};
use iso8608::{IsoSpec, Tracks};
use profile::ProfileSpec;
use serde::{Deserialize, Serialize};
use sine::SineSpec;
use std::path::Path;

fn default_track_width() -> f64 {
    2.54
}

/// A road file (`Road(..)` in RON).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename = "Road")]
pub struct RoadSpec {
    pub name: String,
    /// Distance between the two track centre lines [m].
    #[serde(default = "default_track_width")]
    pub track_width_m: f64,
    pub kind: RoadKind,
    /// A linear grade added to the whole road.
    #[serde(default)]
    pub trend: Option<Trend>,
}

/// What the road is made of.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub enum RoadKind {
    /// Height 0 everywhere.
    Flat,
    Sine(SineSpec),
    Iso8608(IsoSpec),
    Profile(ProfileSpec),
}

/// z += grade·x (a slope along the road, rising for grade > 0).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Trend {
    /// [m/m]
    pub grade: f64,
}

impl RoadSpec {
    /// Reads a road file and checks it (not its CSV: [`RoadSpec::build`] reads that).
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let spec: RoadSpec = parse_ron(path)?;
        let mut c = Checker::default();
        spec.check_at(&mut c, "");
        c.finish(path)?;
        Ok(spec)
    }

    /// Physical sense, field paths as in the file.
    pub fn check(&self, c: &mut Checker) {
        self.check_at(c, "");
    }

    /// As [`RoadSpec::check`] with field paths under `prefix` (e.g. `road.` when inline in a
    /// scenario).
    pub fn check_at(&self, c: &mut Checker, prefix: &str) {
        if self.name.trim().is_empty() {
            c.fail(format!("{prefix}name"), "must not be empty");
        }
        c.positive(&format!("{prefix}track_width_m"), self.track_width_m);
        match &self.kind {
            RoadKind::Flat => {}
            RoadKind::Sine(s) => s.check(c, &format!("{prefix}kind.Sine")),
            RoadKind::Iso8608(s) => s.check(c, &format!("{prefix}kind.Iso8608")),
            RoadKind::Profile(p) => {
                if p.csv.trim().is_empty() {
                    c.fail(format!("{prefix}kind.Profile.csv"), "must name a CSV file");
                }
            }
        }
        if let Some(t) = &self.trend
            && !(t.grade.is_finite() && t.grade.abs() < 1.0)
        {
            c.fail(
                format!("{prefix}trend.grade"),
                format!("must be a grade in (−1, 1) m/m, got {}", t.grade),
            );
        }
    }

    /// Builds the road; a profile's CSV path is taken relative to `dir` (the road file's
    /// folder). Synthesizes ISO roads (milliseconds for a few hundred metres).
    pub fn build(&self, dir: &Path) -> Result<Road, InputError> {
        let half = 0.5 * self.track_width_m;
        let grade = self.trend.map_or(0.0, |t| t.grade);
        let road = |kind, shape: Shape, extent, body, spacing_m, iso| Road {
            name: self.name.clone(),
            kind,
            half_width_m: half,
            // A grade has no upper bound over all x.
            ceiling_m: if grade == 0.0 {
                shape.ceiling()
            } else {
                f64::INFINITY
            },
            shape,
            grade,
            extent,
            body,
            spacing_m,
            iso,
        };
        Ok(match &self.kind {
            RoadKind::Flat => road("flat", Shape::Flat, (0.0, 100.0), (0.0, 100.0), 0.02, None),
            RoadKind::Sine(s) => {
                let end = s.start_m + s.length_m;
                let t = s.taper();
                road(
                    "sine",
                    Shape::Sine(s.clone()),
                    (s.start_m.min(0.0), end + s.start_m.max(0.0)),
                    (s.start_m + t, end - t),
                    (s.wavelength_m / 16.0).min(0.01),
                    None,
                )
            }
            RoadKind::Iso8608(s) => {
                let shape = match s.tracks {
                    Tracks::Surface2d => Shape::Field(field2d::build(s, self.track_width_m)),
                    _ => {
                        let (left, right) = iso8608::build_lines(s, self.track_width_m);
                        Shape::Tracks { left, right }
                    }
                };
                let (_, period) = s.samples();
                let end = s.lead_in_m + period;
                road(
                    "iso8608",
                    shape,
                    (0.0, end),
                    (s.lead_in_m + s.taper_m, end - s.taper_m),
                    s.spacing_m,
                    Some(IsoTarget {
                        gd_n0_m3: s.gd_n0(),
                        waviness: s.waviness,
                        band_cpm: s.band_cpm,
                    }),
                )
            }
            RoadKind::Profile(p) => {
                let data = profile::read_csv(&dir.join(&p.csv))?;
                let x = &data.x_m;
                let range = (x[0], x[x.len() - 1]);
                let spacing = x
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .fold(f64::INFINITY, f64::min);
                let left = Curve::irregular(x.clone(), data.left_m);
                let right = data.right_m.map(|r| Curve::irregular(x.clone(), r));
                road(
                    "profile",
                    Shape::Tracks { left, right },
                    range,
                    range,
                    spacing,
                    None,
                )
            }
        })
    }
}

/// The ISO 8608 law a synthesized road was made for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IsoTarget {
    pub gd_n0_m3: f64,
    pub waviness: f64,
    pub band_cpm: (f64, f64),
}

#[derive(Debug, Clone)]
enum Shape {
    Flat,
    Sine(SineSpec),
    /// Two track profiles (`right` `None`: identical), blended across y.
    Tracks {
        left: Curve,
        right: Option<Curve>,
    },
    Field(Grid2),
}

impl Shape {
    /// An upper bound of the height [m] (without the trend).
    fn ceiling(&self) -> f64 {
        match self {
            Shape::Flat => 0.0,
            Shape::Sine(s) => s.amplitude_m.abs(),
            Shape::Tracks { left, right } => left
                .ceiling()
                .max(right.as_ref().map_or(f64::NEG_INFINITY, Curve::ceiling)),
            Shape::Field(g) => grid::node_ceiling(&g.z),
        }
    }
}

/// A road ready for the contacts: `Arc<Road>` is a `Surface`.
#[derive(Debug, Clone)]
pub struct Road {
    name: String,
    kind: &'static str,
    half_width_m: f64,
    /// No height of the road exceeds this [m] (see `Surface::ceiling_m`).
    ceiling_m: f64,
    shape: Shape,
    grade: f64,
    extent: (f64, f64),
    body: (f64, f64),
    spacing_m: f64,
    iso: Option<IsoTarget>,
}

/// The two track profiles sampled along x.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackProfiles {
    pub x_m: Vec<f64>,
    pub z_left_m: Vec<f64>,
    pub z_right_m: Vec<f64>,
}

impl Road {
    /// Reads, checks and builds a road file (a CSV relative to the file's folder).
    pub fn load(path: &Path) -> Result<Road, InputError> {
        let spec = RoadSpec::load(path)?;
        // Only a profile's CSV can fail here: its error (CSV file, line, column) is named
        // under the road file that refers to it.
        spec.build(path.parent().unwrap_or(Path::new(".")))
            .map_err(|e| InputError::invalid(path, "kind.Profile.csv", e.to_string()))
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// `flat`, `sine`, `iso8608` or `profile`.
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// y of the left track's centre line [m] (the right one is at −this).
    pub fn half_track_width_m(&self) -> f64 {
        self.half_width_m
    }

    /// The stretch [x_from, x_to] the road's definition covers, lead-in included (for a flat
    /// road a nominal 0–100 m); outside it the road is flat (plus the trend).
    pub fn extent_m(&self) -> (f64, f64) {
        self.extent
    }

    /// The stretch that carries the road's own content: no lead-in, lead-out or tapers
    /// (what a PSD should be taken over).
    pub fn body_m(&self) -> (f64, f64) {
        self.body
    }

    /// The road's own sample spacing [m] (grid spacing; for analytic kinds a fine one).
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// The ISO 8608 law of a synthesized road.
    pub fn iso_target(&self) -> Option<IsoTarget> {
        self.iso
    }

    /// Samples both track centre lines at x_from, x_from + dx, … ≤ x_to.
    pub fn profile(&self, x_from: f64, x_to: f64, dx: f64) -> TrackProfiles {
        assert!(dx > 0.0, "profile spacing must be positive");
        let n = ((x_to - x_from) / dx + 1e-9).floor().max(0.0) as usize + 1;
        let x_m: Vec<f64> = (0..n).map(|i| x_from + i as f64 * dx).collect();
        let h = self.half_width_m;
        TrackProfiles {
            z_left_m: x_m.iter().map(|&x| self.height(x, h)).collect(),
            z_right_m: x_m.iter().map(|&x| self.height(x, -h)).collect(),
            x_m,
        }
    }

    /// Height [m] at (x, y).
    pub fn height(&self, x_m: f64, y_m: f64) -> f64 {
        self.height_and_gradient(x_m, y_m).0
    }
}

impl Surface for Road {
    fn height_and_gradient(&self, x_m: f64, y_m: f64) -> (f64, [f64; 2]) {
        let (z, g) = match &self.shape {
            Shape::Flat => (0.0, [0.0, 0.0]),
            Shape::Sine(s) => {
                let (z, dz) = s.eval(x_m);
                (z, [dz, 0.0])
            }
            Shape::Tracks { left, right } => {
                let (zl, dl) = left.eval(x_m);
                match right {
                    None => (zl, [dl, 0.0]),
                    Some(right) => {
                        let (zr, dr) = right.eval(x_m);
                        let (w, dw) = left_weight(y_m, self.half_width_m);
                        (zr + w * (zl - zr), [dr + w * (dl - dr), dw * (zl - zr)])
                    }
                }
            }
            Shape::Field(grid) => grid.eval(x_m, y_m),
        };
        (z + self.grade * x_m, [g[0] + self.grade, g[1]])
    }

    fn ceiling_m(&self) -> f64 {
        self.ceiling_m
    }
}
