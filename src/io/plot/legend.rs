//! Where to put the legend: the candidate box (corners, edge midpoints, centre of the plotting
//! area) that the drawn curves and markers cross least, measured in pixels.

/// An axis-aligned box in pixels, y growing downwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelBox {
    /// left
    pub x0: f64,
    /// top
    pub y0: f64,
    /// right
    pub x1: f64,
    /// bottom
    pub y1: f64,
}

impl PixelBox {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }
}

/// Cost of a marker under the legend, in pixels of curve length.
const MARKER_COST: f64 = 200.0;
/// Extra room around a marker (its radius).
const MARKER_RADIUS: f64 = 10.0;

/// Length of the part of segment `a`-`b` inside `r` (Liang-Barsky clipping).
pub fn length_inside(a: (f64, f64), b: (f64, f64), r: &PixelBox) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - r.x0), (dx, r.x1 - a.0), (-dy, a.1 - r.y0), (dy, r.y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return 0.0;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t1 > t0 {
        (t1 - t0) * dx.hypot(dy)
    } else {
        0.0
    }
}

/// The top-left pixel of the best place for a `legend`-sized box inside an `area`-sized plotting
/// area, `inset` pixels from its edges, given the drawn `polylines` and `markers` in pixels.
/// Ties go to the earlier candidate: upper left, upper right, upper middle, lower right, lower
/// left, lower middle, middle right, middle left, centre.
pub fn best_position(
    area: (f64, f64),
    legend: (f64, f64),
    inset: f64,
    polylines: &[Vec<(f64, f64)>],
    markers: &[(f64, f64)],
) -> (f64, f64) {
    let (w, h) = legend;
    let (left, mid_x, right) = (inset, 0.5 * (area.0 - w), area.0 - w - inset);
    let (top, mid_y, bottom) = (inset, 0.5 * (area.1 - h), area.1 - h - inset);
    let candidates = [
        (left, top),
        (right, top),
        (mid_x, top),
        (right, bottom),
        (left, bottom),
        (mid_x, bottom),
        (right, mid_y),
        (left, mid_y),
        (mid_x, mid_y),
    ];
    let cost = |(x, y): (f64, f64)| {
        let r = PixelBox {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        };
        let grown = PixelBox {
            x0: r.x0 - MARKER_RADIUS,
            y0: r.y0 - MARKER_RADIUS,
            x1: r.x1 + MARKER_RADIUS,
            y1: r.y1 + MARKER_RADIUS,
        };
        let curves: f64 = polylines
            .iter()
            .flat_map(|p| p.windows(2))
            .map(|s| length_inside(s[0], s[1], &r))
            .sum();
        curves + MARKER_COST * markers.iter().filter(|&&m| grown.contains(m)).count() as f64
    };
    let mut best = (candidates[0], cost(candidates[0]));
    for &c in &candidates[1..] {
        let k = cost(c);
        if k < best.1 {
            best = (c, k);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: PixelBox = PixelBox {
        x0: 0.0,
        y0: 0.0,
        x1: 1.0,
        y1: 1.0,
    };

    #[test]
    fn clipped_lengths() {
        assert!((length_inside((-1.0, 0.5), (2.0, 0.5), &UNIT) - 1.0).abs() < 1e-12);
        assert!((length_inside((0.0, 0.0), (1.0, 1.0), &UNIT) - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(length_inside((2.0, 2.0), (3.0, 5.0), &UNIT), 0.0);
        assert!((length_inside((0.5, -1.0), (0.5, 0.25), &UNIT) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn legend_avoids_the_curve() {
        // a diagonal from the upper left to the lower right leaves the upper right free
        let line = vec![(0.0, 0.0), (100.0, 100.0)];
        let p = best_position((100.0, 100.0), (30.0, 20.0), 5.0, std::slice::from_ref(&line), &[]);
        assert_eq!(p, (65.0, 5.0));
        // a marker there sends it to the upper middle, which the diagonal misses too
        let p = best_position(
            (100.0, 100.0),
            (30.0, 20.0),
            5.0,
            std::slice::from_ref(&line),
            &[(80.0, 15.0)],
        );
        assert_eq!(p, (35.0, 5.0));
        // and a horizontal line across the top sends it to the lower left
        let top = vec![(0.0, 15.0), (100.0, 15.0)];
        let p = best_position((100.0, 100.0), (30.0, 20.0), 5.0, &[line, top], &[]);
        assert_eq!(p, (5.0, 75.0));
    }
}
