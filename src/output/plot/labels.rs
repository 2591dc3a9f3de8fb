//! Where the markers' labels go: beside their markers, stacked in rows so that none
//! covers another.

/// Clearance between two labels in one row [px].
const LABEL_GAP_PX: f64 = 6.0;

/// Where a marker's label goes: its left edge [px] and its row (0 at the top).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelSpot {
    pub left: f64,
    pub row: usize,
}

/// Places labels of `width` beside markers at pixel `x` (each `(x, width)`) within
/// `lo..hi`: right of its marker, or left of it where the right side would cross `hi`;
/// in the first row where it clears every label already there by [`LABEL_GAP_PX`].
/// Markers are taken from left to right, so a crowd stacks downwards in order.
pub fn place_labels(labels: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<LabelSpot> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| labels[a].0.total_cmp(&labels[b].0).then(a.cmp(&b)));
    let mut rows: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut spots = vec![LabelSpot { left: 0.0, row: 0 }; labels.len()];
    for i in order {
        let (x, w) = labels[i];
        let right_side = x + 4.0;
        let left = if right_side + w <= hi {
            right_side
        } else {
            (x - 4.0 - w).max(lo)
        };
        let span = (left - LABEL_GAP_PX, left + w + LABEL_GAP_PX);
        let free = |row: &Vec<(f64, f64)>| row.iter().all(|&(a, b)| span.1 <= a || b <= span.0);
        let row = match rows.iter().position(free) {
            Some(r) => r,
            None => {
                rows.push(Vec::new());
                rows.len() - 1
            }
        };
        rows[row].push((left, left + w));
        spots[i] = LabelSpot { left, row };
    }
    spots
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two labels 10 px apart share no row; one that clears them goes back to the top
    /// row; one that would cross the right edge goes left of its marker.
    #[test]
    fn labels_stack_only_where_they_would_touch() {
        let spots = place_labels(
            &[(100.0, 60.0), (110.0, 60.0), (300.0, 60.0), (890.0, 60.0)],
            (80.0, 900.0),
        );
        assert_eq!((spots[0].row, spots[1].row, spots[2].row), (0, 1, 0));
        assert_eq!(spots[0].left, 104.0);
        assert_eq!(spots[3].left, 890.0 - 4.0 - 60.0);
        // No two spots in a row overlap, gaps included.
        for (i, a) in spots.iter().enumerate() {
            for b in &spots[i + 1..] {
                assert!(a.row != b.row || (a.left - b.left).abs() >= 60.0 + LABEL_GAP_PX);
            }
        }
    }
}
