//! Mode tracking: following one mode (span 1, vertical, harmonic 2) through a sequence of
//! modal solutions — the cases of a sweep, or the instants of one run — by the modal
//! assurance criterion of its upper-run signature ([`classify::run_signature`]) rather
//! than by its label, which hesitates where families cross or a shape changes character.
//!
//! A track starts at every classified chain mode (vertical, lateral, torsion) that no
//! track has claimed yet, and takes its name from that label. At each next solution the
//! tracks and that solution's modes are paired greedily by falling MAC (each mode and
//! each track used once); a pairing below [`BREAK_MAC`] is a break: the track then takes
//! the mode its label names, if there is one, and says so.

use super::classify::{ModeClass, mac};
use serde::{Deserialize, Serialize};

/// Below this MAC to the previous solution a track is broken (its mode changed shape).
pub const BREAK_MAC: f64 = 0.8;

/// What tracking needs of one mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ModePoint {
    /// The mode's index in its solution (sorted by frequency).
    pub index: usize,
    pub freq_hz: f64,
    pub class: ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    pub signature: Vec<f64>,
}

impl From<&super::Mode> for ModePoint {
    fn from(m: &super::Mode) -> Self {
        Self {
            index: m.index,
            freq_hz: m.freq_hz,
            class: m.class,
            span: m.span,
            harmonic: m.harmonic,
            signature: m.signature.clone(),
        }
    }
}

/// The chain modes of harmonics up to `max_harmonic` tracked through the instants of one
/// run (each instant's modes, in time order).
pub fn through_instants<'a>(
    instants: impl IntoIterator<Item = &'a [super::Mode]>,
    max_harmonic: usize,
) -> Vec<Track> {
    let solutions: Vec<Vec<ModePoint>> = instants
        .into_iter()
        .map(|modes| modes.iter().map(ModePoint::from).collect())
        .collect();
    track(&solutions, max_harmonic)
}

impl ModePoint {
    fn is_chain(&self) -> bool {
        matches!(
            self.class,
            ModeClass::VerticalBending | ModeClass::LateralBending | ModeClass::Torsion
        ) && self.harmonic.is_some()
    }

    /// `vertical_s1_h2`, `lateral_h1`, ...: the label a track is named by.
    pub fn track_id(&self) -> String {
        let family = match self.class {
            ModeClass::VerticalBending => "vertical",
            ModeClass::LateralBending => "lateral",
            ModeClass::Torsion => "torsion",
            other => other.label(),
        };
        let span = self.span.map_or(String::new(), |s| format!("_s{s}"));
        let h = self.harmonic.map_or(String::new(), |h| format!("_h{h}"));
        format!("{family}{span}{h}")
    }
}

/// One track's mode in one solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackPoint {
    pub mode_index: usize,
    pub freq_hz: f64,
    /// MAC to this track's mode in the previous solution (`None` where the track starts).
    pub mac_to_previous: Option<f64>,
    /// The MAC fell below [`BREAK_MAC`]; the mode was picked by its label.
    pub broken: bool,
    /// The mode's own label differs from the track's (the shape followed, the label did
    /// not).
    pub relabelled: bool,
    /// Tracks this one changed frequency order with since the previous solution.
    pub crossed: Vec<String>,
}

/// One tracked mode through the solutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    pub track_id: String,
    pub class: ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    /// One entry per solution; `None` before the track starts or where it was lost.
    pub points: Vec<Option<TrackPoint>>,
}

/// Tracks the chain modes of harmonics up to `max_harmonic` through `solutions` (each one
/// solution's modes).
pub fn track(solutions: &[Vec<ModePoint>], max_harmonic: usize) -> Vec<Track> {
    let mut tracks: Vec<Track> = Vec::new();
    // The mode each track holds in the previous solution.
    let mut last: Vec<Option<ModePoint>> = Vec::new();
    for (k, modes) in solutions.iter().enumerate() {
        if modes.is_empty() {
            // A solution without modes (a sweep case whose modal analysis failed) is blank
            // itself; the tracks go on from the solution before it.
            for t in &mut tracks {
                t.points.push(None);
            }
            continue;
        }
        let mut taken = vec![false; modes.len()];
        let mut now: Vec<Option<(usize, TrackPoint)>> = vec![None; tracks.len()];
        // Greedy pairing by falling MAC, ties broken by track then mode order.
        let mut pairs: Vec<(f64, usize, usize)> = last
            .iter()
            .enumerate()
            .filter_map(|(t, m)| m.as_ref().map(|m| (t, m)))
            .flat_map(|(t, prev)| {
                modes
                    .iter()
                    .enumerate()
                    .map(move |(j, m)| (mac(&prev.signature, &m.signature), t, j))
            })
            .filter(|&(v, _, _)| v >= BREAK_MAC)
            .collect();
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        for (v, t, j) in pairs {
            if now[t].is_none() && !taken[j] {
                taken[j] = true;
                now[t] = Some((j, point(&modes[j], Some(v), false, &tracks[t])));
            }
        }
        // Broken tracks take the mode their label names, if it is free.
        for t in 0..tracks.len() {
            let Some(prev) = &last[t] else { continue };
            if now[t].is_some() {
                continue;
            }
            let by_label = modes
                .iter()
                .enumerate()
                .find(|(j, m)| !taken[*j] && m.track_id() == tracks[t].track_id);
            if let Some((j, m)) = by_label {
                taken[j] = true;
                let v = mac(&prev.signature, &m.signature);
                now[t] = Some((j, point(m, Some(v), true, &tracks[t])));
            }
        }
        // Crossings: pairs of tracks whose frequency order changed.
        for a in 0..tracks.len() {
            for b in a + 1..tracks.len() {
                let (Some(pa), Some(pb)) = (&last[a], &last[b]) else {
                    continue;
                };
                let (Some((_, na)), Some((_, nb))) = (&now[a], &now[b]) else {
                    continue;
                };
                if (pa.freq_hz - pb.freq_hz) * (na.freq_hz - nb.freq_hz) < 0.0 {
                    let (ida, idb) = (tracks[a].track_id.clone(), tracks[b].track_id.clone());
                    if let Some((_, p)) = now[a].as_mut() {
                        p.crossed.push(idb);
                    }
                    if let Some((_, p)) = now[b].as_mut() {
                        p.crossed.push(ida);
                    }
                }
            }
        }
        for (t, entry) in now.iter().enumerate() {
            last[t] = entry.as_ref().map(|(j, _)| modes[*j].clone());
            tracks[t]
                .points
                .push(entry.as_ref().map(|(_, p)| p.clone()));
        }
        // New tracks from labelled chain modes nothing claimed.
        for (j, m) in modes.iter().enumerate() {
            let id = m.track_id();
            let wanted = m.is_chain() && m.harmonic.is_some_and(|h| h <= max_harmonic);
            if taken[j] || !wanted || tracks.iter().any(|t| t.track_id == id) {
                continue;
            }
            let mut points = vec![None; k];
            let mut track = Track {
                track_id: id,
                class: m.class,
                span: m.span,
                harmonic: m.harmonic,
                points: Vec::new(),
            };
            points.push(Some(point(m, None, false, &track)));
            track.points = points;
            tracks.push(track);
            last.push(Some(m.clone()));
        }
    }
    tracks.sort_by(|a, b| {
        let key = |t: &Track| (family_rank(t.class), t.span, t.harmonic);
        key(a).cmp(&key(b))
    });
    tracks
}

fn point(m: &ModePoint, mac: Option<f64>, broken: bool, track: &Track) -> TrackPoint {
    TrackPoint {
        mode_index: m.index,
        freq_hz: m.freq_hz,
        mac_to_previous: mac,
        broken,
        relabelled: m.track_id() != track.track_id,
        crossed: Vec::new(),
    }
}

fn family_rank(c: ModeClass) -> u8 {
    match c {
        ModeClass::VerticalBending => 0,
        ModeClass::LateralBending => 1,
        ModeClass::Torsion => 2,
        _ => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(index: usize, freq_hz: f64, harmonic: usize, signature: Vec<f64>) -> ModePoint {
        ModePoint {
            index,
            freq_hz,
            class: ModeClass::VerticalBending,
            span: Some(1),
            harmonic: Some(harmonic),
            signature,
        }
    }

    /// Two shapes swap labels and frequency order between solutions: the tracks follow
    /// the shapes, flag the relabelling and the crossing.
    #[test]
    fn tracks_follow_shapes_through_a_crossing() {
        let (a, b) = (vec![1.0, 0.0, 0.1], vec![0.0, 1.0, 0.0]);
        let first = vec![mode(0, 10.0, 1, a.clone()), mode(1, 12.0, 2, b.clone())];
        // The shapes trade places in frequency; the classifier names them by order.
        let second = vec![mode(0, 11.0, 1, b.clone()), mode(1, 11.5, 2, a.clone())];
        let t = track(&[first, second], 5);
        assert_eq!(t.len(), 2);
        let h1 = t.iter().find(|t| t.track_id == "vertical_s1_h1").unwrap();
        let p = h1.points[1].as_ref().unwrap();
        assert_eq!(p.mode_index, 1);
        assert!((p.mac_to_previous.unwrap() - 1.0).abs() < 1e-12);
        assert!(p.relabelled && !p.broken);
        assert_eq!(p.crossed, vec!["vertical_s1_h2".to_string()]);
    }

    /// A shape that changes beyond recognition breaks its track, which then takes its
    /// label's mode; a label seen for the first time later starts a track there.
    #[test]
    fn breaks_fall_back_to_the_label_and_late_modes_start_tracks() {
        let first = vec![mode(0, 10.0, 1, vec![1.0, 0.0, 0.0])];
        let second = vec![
            mode(0, 10.5, 1, vec![0.0, 1.0, 0.0]),
            mode(1, 20.0, 3, vec![0.0, 0.0, 1.0]),
        ];
        let t = track(&[first, second], 5);
        let h1 = &t[0];
        let p = h1.points[1].as_ref().unwrap();
        assert!(p.broken && p.mac_to_previous.unwrap() < BREAK_MAC);
        assert_eq!(t[1].track_id, "vertical_s1_h3");
        assert_eq!(t[1].points[0], None);
        assert!(t[1].points[1].is_some());
    }

    /// A solution without modes blanks its own points only: the tracks pick up again
    /// after it, by MAC to the solution before.
    #[test]
    fn a_solution_without_modes_blanks_only_itself() {
        let a = vec![1.0, 0.0, 0.1];
        let t = track(
            &[
                vec![mode(0, 10.0, 1, a.clone())],
                Vec::new(),
                vec![mode(0, 10.2, 1, a.clone())],
            ],
            5,
        );
        assert_eq!(t.len(), 1);
        assert!(t[0].points[0].is_some() && t[0].points[1].is_none());
        let p = t[0].points[2].as_ref().expect("the track goes on");
        assert!((p.mac_to_previous.unwrap() - 1.0).abs() < 1e-12 && !p.broken);
    }
}
