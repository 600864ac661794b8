//! Our capsule–capsule and capsule–box intersection tests beside parry3d's
//! `query::intersection_test`, on the same random workload.
//!
//! Ours is measured three ways: the `*_exact` function alone (no
//! bounding-volume reject), the `Intersects` trait (bounding spheres computed
//! on the fly, then exact), and the form the collision check uses (bounding
//! spheres cached with the posed capsule and the obstacle). parry3d gets the
//! same solids converted once, outside the timed loops, to its own (glam)
//! types, world poses passed as given.
//!
//! Before criterion runs, the bench prints how often the two libraries
//! disagree on the verdict, judged against an f64 reference (the gap by
//! ternary search along the capsule's segment), then, under `cargo bench`, an interleaved side-by-side
//! timing: 15 rounds alternating ours and parry's over the whole workload,
//! the median ns per test of each, and the ratio ours / parry.

use bodyschema_core::geometry::query::{capsule_capsule_exact, capsule_cuboid_exact};
use bodyschema_core::geometry::{Capsule, Cuboid, Intersects, Point, Pose, Vector};
use bodyschema_core::kinematics::PosedCapsule;
use bodyschema_core::random::uniform;
use bodyschema_core::world::{Obstacle, Shape as WorldShape};
use criterion::{Criterion, Throughput, criterion_group};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use parry3d::math::{Pose as ParryPose, Vector as ParryVector};
use parry3d::query::intersection_test;
use parry3d::shape::{Capsule as ParryCapsule, Cuboid as ParryCuboid, Shape};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Cases per workload.
const CASES: usize = 4096;
/// Within this of touching (m), a disagreement is f32 rounding, not a bug.
const TOUCH_EPSILON: f64 = 1e-5;
/// Half the side of the cube the solids are placed in: chosen so that about
/// half the cases intersect, so both the reject and the exact path count.
const SPREAD: f32 = 0.15;
/// The same for the centres of the boxes.
const BOX_SPREAD: f32 = 0.25;

fn point(rng: &mut Xoshiro256PlusPlus, half: f32) -> Point {
    Point::new(
        uniform(rng, -half, half),
        uniform(rng, -half, half),
        uniform(rng, -half, half),
    )
}

fn capsule(rng: &mut Xoshiro256PlusPlus) -> Capsule {
    let a = point(rng, SPREAD);
    let direction = point(rng, 1.0)
        .coords
        .try_normalize(1e-6)
        .unwrap_or_else(Vector::x);
    let b = a + direction * uniform(rng, 0.0, 0.5);
    Capsule::new(a, b, uniform(rng, 0.01, 0.15))
}

fn rotation(rng: &mut Xoshiro256PlusPlus) -> UnitQuaternion<f32> {
    loop {
        let q = Quaternion::new(
            uniform(rng, -1.0, 1.0),
            uniform(rng, -1.0, 1.0),
            uniform(rng, -1.0, 1.0),
            uniform(rng, -1.0, 1.0),
        );
        let n = q.norm();
        if n > 0.1 && n <= 1.0 {
            return UnitQuaternion::from_quaternion(q);
        }
    }
}

fn cuboid(rng: &mut Xoshiro256PlusPlus) -> Cuboid {
    let center = point(rng, BOX_SPREAD);
    let half = Vector::new(
        uniform(rng, 0.02, 0.3),
        uniform(rng, 0.02, 0.3),
        uniform(rng, 0.02, 0.3),
    );
    Cuboid::new(
        Pose::from_parts(Translation3::from(center.coords), rotation(rng)),
        half,
    )
}

fn vec3(p: &Point) -> ParryVector {
    ParryVector::new(p.x, p.y, p.z)
}

fn parry_capsule(c: &Capsule) -> (ParryPose, ParryCapsule) {
    (
        ParryPose::IDENTITY,
        ParryCapsule::new(vec3(&c.a), vec3(&c.b), c.radius),
    )
}

fn parry_cuboid(c: &Cuboid) -> (ParryPose, ParryCuboid) {
    let t = c.pose().translation.vector;
    let q = c.pose().rotation;
    let rotation = parry3d::math::Rot3::from_xyzw(q.i, q.j, q.k, q.w);
    let h = c.half_extents();
    (
        ParryPose::from_parts(ParryVector::new(t.x, t.y, t.z), rotation),
        ParryCuboid::new(ParryVector::new(h.x, h.y, h.z)),
    )
}

fn posed(capsule: &Capsule) -> PosedCapsule {
    PosedCapsule {
        capsule: *capsule,
        bound: capsule.bounding_sphere(),
        arm: 0,
        position: 0,
    }
}

fn parry_verdict(p1: &ParryPose, g1: &dyn Shape, p2: &ParryPose, g2: &dyn Shape) -> bool {
    intersection_test(p1, g1, p2, g2).is_ok_and(|r| r.intersecting)
}

/// The same random cases in both libraries' types.
struct Workload {
    capsules: Vec<Capsule>,
    others: Vec<Capsule>,
    cuboids: Vec<Cuboid>,
    posed: Vec<PosedCapsule>,
    posed_others: Vec<PosedCapsule>,
    obstacles: Vec<Obstacle>,
    parry_capsules: Vec<(ParryPose, ParryCapsule)>,
    parry_others: Vec<(ParryPose, ParryCapsule)>,
    parry_cuboids: Vec<(ParryPose, ParryCuboid)>,
}

impl Workload {
    fn new(seed: u64) -> Workload {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let capsules: Vec<Capsule> = (0..CASES).map(|_| capsule(&mut rng)).collect();
        let others: Vec<Capsule> = (0..CASES).map(|_| capsule(&mut rng)).collect();
        let cuboids: Vec<Cuboid> = (0..CASES).map(|_| cuboid(&mut rng)).collect();
        Workload {
            posed: capsules.iter().map(posed).collect(),
            posed_others: others.iter().map(posed).collect(),
            obstacles: cuboids
                .iter()
                .map(|c| Obstacle::new(WorldShape::Cuboid(*c)))
                .collect(),
            parry_capsules: capsules.iter().map(parry_capsule).collect(),
            parry_others: others.iter().map(parry_capsule).collect(),
            parry_cuboids: cuboids.iter().map(parry_cuboid).collect(),
            capsules,
            others,
            cuboids,
        }
    }

    // ------------------------------------------------ the timed loops

    fn capsule_capsule_exact(&self) -> usize {
        self.capsules
            .iter()
            .zip(&self.others)
            .filter(|(a, b)| capsule_capsule_exact(a, b))
            .count()
    }
    fn capsule_capsule_intersects(&self) -> usize {
        self.capsules
            .iter()
            .zip(&self.others)
            .filter(|(a, b)| a.intersects(*b))
            .count()
    }
    fn capsule_capsule_cached(&self) -> usize {
        self.posed
            .iter()
            .zip(&self.posed_others)
            .filter(|(a, b)| {
                a.bound.overlaps(&b.bound) && capsule_capsule_exact(&a.capsule, &b.capsule)
            })
            .count()
    }
    fn capsule_capsule_parry(&self) -> usize {
        self.parry_capsules
            .iter()
            .zip(&self.parry_others)
            .filter(|((p1, g1), (p2, g2))| parry_verdict(p1, g1, p2, g2))
            .count()
    }
    fn capsule_cuboid_exact(&self) -> usize {
        self.capsules
            .iter()
            .zip(&self.cuboids)
            .filter(|(a, b)| capsule_cuboid_exact(a, b))
            .count()
    }
    fn capsule_cuboid_intersects(&self) -> usize {
        self.capsules
            .iter()
            .zip(&self.cuboids)
            .filter(|(a, b)| a.intersects(*b))
            .count()
    }
    fn capsule_cuboid_cached(&self) -> usize {
        self.posed
            .iter()
            .zip(&self.obstacles)
            .filter(|(a, o)| o.touches(a))
            .count()
    }
    fn capsule_cuboid_parry(&self) -> usize {
        self.parry_capsules
            .iter()
            .zip(&self.parry_cuboids)
            .filter(|((p1, g1), (p2, g2))| parry_verdict(p1, g1, p2, g2))
            .count()
    }

    // ------------------------------------------------ agreement

    fn report_agreement(&self) {
        let capsule_capsule = self
            .capsules
            .iter()
            .zip(&self.others)
            .zip(self.parry_capsules.iter().zip(&self.parry_others))
            .map(|((a, b), ((p1, g1), (p2, g2)))| {
                (
                    capsule_capsule_exact(a, b),
                    parry_verdict(p1, g1, p2, g2),
                    reference::capsule_capsule_gap(a, b),
                )
            });
        let capsule_box = self
            .capsules
            .iter()
            .zip(&self.cuboids)
            .zip(self.parry_capsules.iter().zip(&self.parry_cuboids))
            .map(|((a, b), ((p1, g1), (p2, g2)))| {
                (
                    capsule_cuboid_exact(a, b),
                    parry_verdict(p1, g1, p2, g2),
                    reference::capsule_cuboid_gap(a, b),
                )
            });
        for (name, verdicts) in [
            ("capsule-capsule", capsule_capsule.collect::<Vec<_>>()),
            ("capsule-box", capsule_box.collect()),
        ] {
            let hits = verdicts.iter().filter(|v| v.0).count();
            let disagree: Vec<&(bool, bool, f64)> =
                verdicts.iter().filter(|v| v.0 != v.1).collect();
            let touching = disagree
                .iter()
                .filter(|v| v.2.abs() <= TOUCH_EPSILON)
                .count();
            let ours_right = disagree
                .iter()
                .filter(|v| v.2.abs() > TOUCH_EPSILON && v.0 == (v.2 <= 0.0))
                .count();
            let worst_ours = verdicts
                .iter()
                .filter(|v| v.0 != (v.2 <= 0.0))
                .map(|v| v.2.abs())
                .fold(0.0, f64::max);
            let worst_parry = verdicts
                .iter()
                .filter(|v| v.1 != (v.2 <= 0.0))
                .map(|v| v.2.abs())
                .fold(0.0, f64::max);
            println!(
                "agreement {name}: {CASES} cases, {hits} intersecting ({:.0} %), {} disagreements with parry3d: \
                 {touching} within {TOUCH_EPSILON:e} m of touching, {ours_right} where ours matches the f64 reference, \
                 {} where parry3d does; largest gap misjudged: ours {worst_ours:.1e} m, parry3d {worst_parry:.1e} m",
                hits as f64 * 100.0 / CASES as f64,
                disagree.len(),
                disagree.len() - touching - ours_right,
            );
        }
    }
}

/// f64 references: the gap (distance minus the radius; negative inside)
/// by ternary search along the capsule's segment, on which the distance to
/// a convex solid is convex.
mod reference {
    use bodyschema_core::geometry::{Capsule, Cuboid};
    use nalgebra::{Point3, Vector3};

    fn cast(p: &bodyschema_core::geometry::Point) -> Point3<f64> {
        p.cast::<f64>()
    }

    fn minimise(f: impl Fn(f64) -> f64) -> f64 {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..200 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if f(m1) <= f(m2) { hi = m2 } else { lo = m1 }
        }
        f(0.0).min(f(1.0)).min(f((lo + hi) / 2.0))
    }

    fn point_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
        let d = b - a;
        let t = if d.norm_squared() > 0.0 {
            ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p - (a + d * t)).norm()
    }

    pub fn capsule_capsule_gap(x: &Capsule, y: &Capsule) -> f64 {
        let (a, b, c, d) = (cast(&x.a), cast(&x.b), cast(&y.a), cast(&y.b));
        minimise(|s| point_segment(&(a + (b - a) * s), &c, &d))
            - f64::from(x.radius)
            - f64::from(y.radius)
    }

    pub fn capsule_cuboid_gap(x: &Capsule, cuboid: &Cuboid) -> f64 {
        let to_local = cuboid.pose().cast::<f64>().inverse();
        let (a, b) = (to_local * cast(&x.a), to_local * cast(&x.b));
        let h: Vector3<f64> = cuboid.half_extents().cast::<f64>();
        let outside = |p: Point3<f64>| {
            let e = Vector3::new(p.x.abs() - h.x, p.y.abs() - h.y, p.z.abs() - h.z);
            let out = e.map(|v| v.max(0.0)).norm();
            // Inside: minus the depth to the nearest face.
            if out > 0.0 { out } else { e.max() }
        };
        minimise(|s| outside(a + (b - a) * s)) - f64::from(x.radius)
    }
}

/// A labelled timed loop.
type Run = (&'static str, fn(&Workload) -> usize);

/// Median ns per test over `rounds` interleaved rounds of each function.
fn side_by_side(workload: &Workload, runs: &[Run], rounds: usize) -> Vec<f64> {
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); runs.len()];
    for _ in 0..rounds {
        for ((_, run), out) in runs.iter().zip(samples.iter_mut()) {
            let started = Instant::now();
            let mut repeats = 0u32;
            while started.elapsed() < Duration::from_millis(40) {
                black_box(run(black_box(workload)));
                repeats += 1;
            }
            out.push(started.elapsed().as_nanos() as f64 / (f64::from(repeats) * CASES as f64));
        }
    }
    samples
        .into_iter()
        .map(|mut s| {
            s.sort_by(f64::total_cmp);
            s.get(s.len() / 2).copied().unwrap_or(f64::NAN)
        })
        .collect()
}

fn report_ratios(workload: &Workload) {
    let pairs: [(&str, [Run; 4]); 2] = [
        (
            "capsule-capsule",
            [
                ("ours exact", Workload::capsule_capsule_exact),
                (
                    "ours Intersects (BV reject)",
                    Workload::capsule_capsule_intersects,
                ),
                (
                    "ours cached BV (collision path)",
                    Workload::capsule_capsule_cached,
                ),
                ("parry3d intersection_test", Workload::capsule_capsule_parry),
            ],
        ),
        (
            "capsule-box",
            [
                ("ours exact", Workload::capsule_cuboid_exact),
                (
                    "ours Intersects (BV reject)",
                    Workload::capsule_cuboid_intersects,
                ),
                (
                    "ours cached BV (Obstacle::touches)",
                    Workload::capsule_cuboid_cached,
                ),
                ("parry3d intersection_test", Workload::capsule_cuboid_parry),
            ],
        ),
    ];
    println!("side by side, median of 15 interleaved rounds, ns per test:");
    for (name, runs) in pairs {
        let medians = side_by_side(workload, &runs, 15);
        let parry = medians.last().copied().unwrap_or(f64::NAN);
        for ((label, _), median) in runs.iter().zip(&medians) {
            println!(
                "  {name:<16} {label:<36} {median:>8.2} ns   ours/parry = {:.3}",
                median / parry
            );
        }
    }
}

fn benches(c: &mut Criterion) {
    let workload = Workload::new(1);
    for (group_name, runs) in [
        (
            "capsule_capsule",
            [
                (
                    "ours_exact",
                    Workload::capsule_capsule_exact as fn(&Workload) -> usize,
                ),
                ("ours_intersects", Workload::capsule_capsule_intersects),
                ("ours_cached_bv", Workload::capsule_capsule_cached),
                ("parry3d", Workload::capsule_capsule_parry),
            ],
        ),
        (
            "capsule_box",
            [
                (
                    "ours_exact",
                    Workload::capsule_cuboid_exact as fn(&Workload) -> usize,
                ),
                ("ours_intersects", Workload::capsule_cuboid_intersects),
                ("ours_cached_bv", Workload::capsule_cuboid_cached),
                ("parry3d", Workload::capsule_cuboid_parry),
            ],
        ),
    ] {
        let mut group = c.benchmark_group(group_name);
        group.throughput(Throughput::Elements(CASES as u64));
        group
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(2))
            .sample_size(50);
        for (name, run) in runs {
            group.bench_function(name, |b| b.iter(|| run(black_box(&workload))));
        }
        group.finish();
    }
}

criterion_group!(geometry, benches);

fn main() {
    let workload = Workload::new(1);
    workload.report_agreement();
    // `cargo bench` passes --bench; `cargo test --benches` does not: there
    // only the agreement and one pass of each bench run.
    if std::env::args().any(|a| a == "--bench") {
        report_ratios(&workload);
    }
    geometry();
    Criterion::default().configure_from_args().final_summary();
}
