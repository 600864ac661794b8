use super::Intersects;
use crate::geometry::{Capsule, Cuboid, Point, Real};

/// Exact capsule–box overlap. A capsule shrunk below a radius of zero
/// overlaps where its segment reaches `-radius` deep into the box: where it
/// meets the box with every face moved that far in.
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
    let depth = (-capsule.radius).max(0.0);
    let h = cuboid.half_extents().add_scalar(-depth);
    if h.iter().any(|&hi| hi < 0.0) {
        return false;
    }
    let limit = capsule.radius.max(0.0) * capsule.radius.max(0.0);
    let distance_squared = |p: &Point| Cuboid::local_distance_squared_within(&h, p);
    if distance_squared(&a) <= limit {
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
        if distance_squared(&p) <= limit {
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
