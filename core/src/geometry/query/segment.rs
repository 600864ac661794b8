//! Closest distances between points and segments.

use crate::geometry::{Point, Real};

/// Below this squared length a segment is treated as a point.
const DEGENERATE: Real = 1e-12;

/// Squared distance from `p` to the segment `a`–`b`.
#[inline]
pub fn point_segment_distance_squared(p: &Point, a: &Point, b: &Point) -> Real {
    let ab = b - a;
    let ap = p - a;
    let length_squared = ab.norm_squared();
    let t = if length_squared <= DEGENERATE {
        0.0
    } else {
        (ap.dot(&ab) / length_squared).clamp(0.0, 1.0)
    };
    (ap - ab * t).norm_squared()
}

/// Squared distance between the segments `p1`–`q1` and `p2`–`q2`
/// (Ericson, Real-Time Collision Detection, 5.1.9).
#[inline]
pub fn segment_segment_distance_squared(p1: &Point, q1: &Point, p2: &Point, q2: &Point) -> Real {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let (s, t) = if a <= DEGENERATE && e <= DEGENERATE {
        (0.0, 0.0)
    } else if a <= DEGENERATE {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= DEGENERATE {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denominator = a * e - b * b;
            let s = if denominator > DEGENERATE * a * e {
                ((b * f - c * e) / denominator).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = (b * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    (r + d1 * s - d2 * t).norm_squared()
}
