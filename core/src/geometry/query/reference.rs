//! Brute-force references for the query tests: sample one segment densely and
//! measure each sample point exactly against the other shape.

use crate::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Real, Sphere, Vector};
use nalgebra::{UnitQuaternion, Vector3};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub const SAMPLES: usize = 2000;

pub struct Cases(Xoshiro256PlusPlus);

impl Cases {
    pub fn new(seed: u64) -> Self {
        Cases(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        let unit = (self.0.next_u32() >> 8) as Real / (1u32 << 24) as Real;
        lo + (hi - lo) * unit
    }

    pub fn point(&mut self, extent: Real) -> Point {
        Point::new(
            self.uniform(-extent, extent),
            self.uniform(-extent, extent),
            self.uniform(-extent, extent),
        )
    }

    pub fn capsule(&mut self) -> Capsule {
        let a = self.point(0.3);
        // A few degenerate (point-like) and axis-parallel capsules as well.
        let b = match self.0.next_u32() % 8 {
            0 => a,
            1 => a + Vector::new(self.uniform(-0.5, 0.5), 0.0, 0.0),
            _ => a + self.point(0.4).coords,
        };
        Capsule::new(a, b, self.uniform(0.0, 0.15))
    }

    /// A [`Cases::capsule`] whose radius may be below zero, to -0.05.
    pub fn shrunk_capsule(&mut self) -> Capsule {
        let capsule = self.capsule();
        Capsule {
            radius: self.uniform(-0.05, 0.05),
            ..capsule
        }
    }

    pub fn sphere(&mut self) -> Sphere {
        Sphere::new(self.point(0.4), self.uniform(0.0, 0.3))
    }

    pub fn cuboid(&mut self) -> Cuboid {
        let axis = Vector3::new(
            self.uniform(-1.0, 1.0),
            self.uniform(-1.0, 1.0),
            self.uniform(-1.0, 1.0),
        );
        let rotation = UnitQuaternion::from_scaled_axis(axis * 2.0);
        let pose = Pose::from_parts(self.point(0.4).coords.into(), rotation);
        let half = Vector::new(
            self.uniform(0.0, 0.4),
            self.uniform(0.0, 0.4),
            self.uniform(0.0, 0.4),
        );
        Cuboid::new(pose, half)
    }

    pub fn half_space(&mut self) -> HalfSpace {
        let normal = self.point(1.0).coords + Vector::new(0.0, 0.0, 0.01);
        HalfSpace::new(normal, self.uniform(-0.5, 0.5)).unwrap()
    }
}

/// Minimum over sample points of `capsule`'s segment of `distance(point)`,
/// minus the capsule radius, and the largest error the sampling can make.
pub fn sampled_gap(capsule: &Capsule, distance: impl Fn(&Point) -> Real) -> (Real, Real) {
    let mut best = Real::INFINITY;
    for i in 0..=SAMPLES {
        let t = i as Real / SAMPLES as Real;
        let p = capsule.a + (capsule.b - capsule.a) * t;
        best = best.min(distance(&p));
    }
    let spacing = nalgebra::distance(&capsule.a, &capsule.b) / SAMPLES as Real;
    (best - capsule.radius, spacing * 0.5 + 1e-5)
}

/// Exact distance from a world point to a solid box.
pub fn point_cuboid_distance(p: &Point, cuboid: &Cuboid) -> Real {
    cuboid
        .local_point_distance_squared(&(cuboid.world_to_local() * p))
        .sqrt()
}

/// Signed distance from a world point to a solid box: below zero inside, by
/// the depth to the nearest face.
pub fn point_cuboid_signed_distance(p: &Point, cuboid: &Cuboid) -> Real {
    let local = cuboid.world_to_local() * p;
    let outside = point_cuboid_distance(p, cuboid);
    if outside > 0.0 {
        return outside;
    }
    let h = cuboid.half_extents();
    -(0..3)
        .map(|i| h[i] - local[i].abs())
        .fold(Real::INFINITY, Real::min)
}
