//! The split of a two-track mechanism into its left track, its right track and what they
//! share, for the two halves of a step ([`super::parallel::join`]).
//!
//! **The rule.** The model says which track each body belongs to: the builder marks every
//! body it makes for one side (sprocket, idler, support rolls, arms, road wheels, shoes) as
//! that side's; the hull, and anything made outside a side, is shared. A force element or
//! contact belongs to the track of the bodies it joins — the hull-to-arm pivots, the
//! sprocket and support-roll revolutes, the idler slide, the tensioner and the drive go
//! with their side, since the hull is shared — and is shared when it joins no track's
//! body (gravity, a load on the hull) or both tracks' bodies. The first half of a step
//! takes the shared elements and the left track's, the second half the right track's.
//! Element lists are read through this rule at every evaluation, so an element added
//! after the build (the ride's drives) is placed by it too.
//!
//! Nothing here depends on the thread count: each half writes buffers of its own and the
//! halves are summed in a fixed order, so a run gives the same bits on one thread as on
//! two.

use super::BodyId;

/// Which part of the mechanism a body belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    LeftTrack,
    RightTrack,
    Shared,
}

/// Which half of a step an element is evaluated in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Half {
    /// The shared elements and the left track's.
    First,
    /// The right track's.
    Second,
}

/// The parts of a mechanism's bodies; without marks every body is shared.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TrackPartition {
    /// Per body; bodies past its end are shared.
    body_part: Vec<Part>,
}

impl TrackPartition {
    /// Marks `body` as belonging to `part`.
    pub fn mark(&mut self, body: BodyId, part: Part) {
        if self.body_part.len() <= body.0 {
            self.body_part.resize(body.0 + 1, Part::Shared);
        }
        self.body_part[body.0] = part;
    }

    pub fn part_of_body(&self, body: BodyId) -> Part {
        self.body_part.get(body.0).copied().unwrap_or(Part::Shared)
    }

    /// The part of an element joining `bodies` (`None`: the ground): a track's if it
    /// joins that track's bodies (and perhaps shared ones), else shared.
    pub fn part_of(&self, bodies: [Option<BodyId>; 2]) -> Part {
        let mut parts = bodies.iter().flatten().map(|&b| self.part_of_body(b));
        let (a, b) = (parts.next(), parts.next());
        match (a.unwrap_or(Part::Shared), b.unwrap_or(Part::Shared)) {
            (Part::Shared, p) | (p, Part::Shared) => p,
            (p, q) if p == q => p,
            // Joins both tracks.
            _ => Part::Shared,
        }
    }

    /// The half of a step an element joining `bodies` is evaluated in.
    pub fn half_of(&self, bodies: [Option<BodyId>; 2]) -> Half {
        match self.part_of(bodies) {
            Part::RightTrack => Half::Second,
            Part::LeftTrack | Part::Shared => Half::First,
        }
    }

    /// Both tracks have bodies: a step is split by track. With one track (the half
    /// vehicle) or none it is not, and the ground's contacts are the second half instead.
    pub fn splits(&self) -> bool {
        [Part::LeftTrack, Part::RightTrack]
            .iter()
            .all(|p| self.body_part.contains(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_go_with_the_track_they_touch() {
        let mut p = TrackPartition::default();
        assert!(!p.splits());
        p.mark(BodyId(1), Part::LeftTrack);
        assert!(!p.splits(), "one track");
        p.mark(BodyId(3), Part::RightTrack);
        assert!(p.splits());
        let (hull, left, right, beyond) = (BodyId(0), BodyId(1), BodyId(3), BodyId(9));
        assert_eq!(p.part_of_body(beyond), Part::Shared);
        assert_eq!(p.part_of([Some(hull), Some(left)]), Part::LeftTrack);
        assert_eq!(p.part_of([Some(right), None]), Part::RightTrack);
        assert_eq!(p.part_of([None, Some(hull)]), Part::Shared);
        assert_eq!(p.part_of([None, None]), Part::Shared);
        assert_eq!(p.part_of([Some(left), Some(right)]), Part::Shared);
        assert_eq!(p.half_of([Some(hull), Some(right)]), Half::Second);
        assert_eq!(p.half_of([Some(left), Some(right)]), Half::First);
    }
}
