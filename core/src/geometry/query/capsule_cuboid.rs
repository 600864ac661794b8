use super::Intersects;
use crate::geometry::{Capsule, Cuboid, Point, Real};

/// Exact capsule–box overlap.
///
/// In the box frame the squared distance from the segment `p(t)`, `t` in
/// `[0, 1]`, to the box is `sum_i max(0, |p_i(t)| - h_i)^2`: convex and
/// piecewise quadratic in `t`, with a break wherever a coordinate crosses a
/// face plane. Each piece is minimised in closed form; no iteration, no
/// tolerance.
pub fn capsule_cuboid_exact(capsule: &Capsule, cuboid: &Cuboid) -> bool {
    let to_local = cuboid.world_to_local();
    let a = to_local * capsule.a;
    let d = to_local * capsule.b - a;
    let h = cuboid.half_extents();
    let limit = capsule.radius * capsule.radius;
    if cuboid.local_point_distance_squared(&a) <= limit {
        return true;
    }

    // Breakpoints: where a coordinate crosses +h_i or -h_i, inside (0, 1).
    let mut breaks = [1.0 as Real; 7];
    let mut count = 0;
    for ((&ai, &di), &hi) in a.coords.iter().zip(d.iter()).zip(h.iter()) {
        if di == 0.0 {
            continue;
        }
        for face in [hi, -hi] {
            let t = (face - ai) / di;
            if t > 0.0 && t < 1.0 {
                if let Some(slot) = breaks.get_mut(count) {
                    *slot = t;
                }
                count += 1;
            }
        }
    }
    let breaks = breaks.get_mut(..count + 1).unwrap_or_default();
    breaks.sort_unstable_by(Real::total_cmp);

    let mut start: Real = 0.0;
    for &end in breaks.iter() {
        // On (start, end) each axis is above, below or inside its slab.
        let mid = (start + end) * 0.5;
        let (mut quadratic, mut linear) = (0.0, 0.0);
        for ((&ai, &di), &hi) in a.coords.iter().zip(d.iter()).zip(h.iter()) {
            let x = ai + di * mid;
            let excess = if x > hi {
                ai - hi
            } else if x < -hi {
                ai + hi
            } else {
                continue;
            };
            quadratic += di * di;
            linear += di * excess;
        }
        // With no axis outside its slab the whole piece is inside the box.
        let t = if quadratic > 0.0 {
            (-linear / quadratic).clamp(start, end)
        } else {
            mid
        };
        let p = Point::from(a.coords + d * t);
        if cuboid.local_point_distance_squared(&p) <= limit {
            return true;
        }
        start = end;
    }
    false
}

impl Intersects<Cuboid> for Capsule {
    fn intersects(&self, other: &Cuboid) -> bool {
        self.bounding_sphere().overlaps(&other.bounding_sphere())
            && capsule_cuboid_exact(self, other)
    }
}
