use super::reference::{Cases, point_cuboid_distance, point_cuboid_signed_distance, sampled_gap};
use super::*;
use crate::geometry::Real;

const CASES: usize = 4000;

/// Checks an exact verdict against a sampled gap (`> 0`: apart). Cases
/// within the sampling error of touching are counted but not judged.
fn judge(exact: bool, (gap, error): (Real, Real), judged: &mut (usize, usize)) {
    if gap > error {
        assert!(
            !exact,
            "exact says overlap, brute force finds a gap of {gap}"
        );
        judged.0 += 1;
    } else if gap < -1e-5 {
        assert!(
            exact,
            "exact says apart, brute force finds a penetration of {gap}"
        );
        judged.1 += 1;
    }
}

fn assert_both_verdicts_seen((apart, overlapping): (usize, usize)) {
    assert!(apart > CASES / 10, "only {apart} separated cases");
    assert!(
        overlapping > CASES / 10,
        "only {overlapping} overlapping cases"
    );
}

#[test]
fn capsule_capsule_matches_brute_force() {
    let mut cases = Cases::new(1);
    let mut judged = (0, 0);
    for _ in 0..CASES {
        let (a, b) = (cases.capsule(), cases.capsule());
        let gap = sampled_gap(&a, |p| {
            point_segment_distance_squared(p, &b.a, &b.b).sqrt() - b.radius
        });
        judge(a.intersects(&b), gap, &mut judged);
        assert_eq!(capsule_capsule_exact(&a, &b), capsule_capsule_exact(&b, &a));
    }
    assert_both_verdicts_seen(judged);
}

#[test]
fn capsule_sphere_matches_brute_force() {
    let mut cases = Cases::new(2);
    let mut judged = (0, 0);
    for _ in 0..CASES {
        let (capsule, sphere) = (cases.capsule(), cases.sphere());
        let gap = sampled_gap(&capsule, |p| {
            nalgebra::distance(p, &sphere.center) - sphere.radius
        });
        judge(capsule.intersects(&sphere), gap, &mut judged);
    }
    assert_both_verdicts_seen(judged);
}

#[test]
fn capsule_cuboid_matches_brute_force() {
    let mut cases = Cases::new(3);
    let mut judged = (0, 0);
    for _ in 0..CASES {
        let (capsule, cuboid) = (cases.capsule(), cases.cuboid());
        let gap = sampled_gap(&capsule, |p| point_cuboid_distance(p, &cuboid));
        judge(capsule.intersects(&cuboid), gap, &mut judged);
    }
    assert_both_verdicts_seen(judged);
}

#[test]
fn capsule_half_space_matches_brute_force() {
    let mut cases = Cases::new(4);
    let mut judged = (0, 0);
    for _ in 0..CASES {
        let (capsule, half_space) = (cases.capsule(), cases.half_space());
        let gap = sampled_gap(&capsule, |p| half_space.signed_distance(p).max(0.0));
        judge(capsule.intersects(&half_space), gap, &mut judged);
    }
    assert_both_verdicts_seen(judged);
}

/// Capsules shrunk below a radius of zero against each solid: an overlap
/// is the segment reaching that deep inside, by signed distance.
#[test]
fn shrunk_capsules_overlap_where_their_segment_reaches_that_deep_inside() {
    let mut cases = Cases::new(5);
    let (mut sphere_judged, mut cuboid_judged, mut half_space_judged) = ((0, 0), (0, 0), (0, 0));
    let mut shrunk_overlapping = 0;
    for _ in 0..CASES {
        let capsule = cases.shrunk_capsule();
        let (sphere, cuboid, half_space) = (cases.sphere(), cases.cuboid(), cases.half_space());
        let gap = sampled_gap(&capsule, |p| {
            nalgebra::distance(p, &sphere.center) - sphere.radius
        });
        judge(capsule.intersects(&sphere), gap, &mut sphere_judged);
        let gap = sampled_gap(&capsule, |p| point_cuboid_signed_distance(p, &cuboid));
        let overlaps = capsule.intersects(&cuboid);
        judge(overlaps, gap, &mut cuboid_judged);
        shrunk_overlapping += usize::from(overlaps && capsule.radius < 0.0);
        let gap = sampled_gap(&capsule, |p| half_space.signed_distance(p));
        judge(capsule.intersects(&half_space), gap, &mut half_space_judged);
    }
    // Shrunk, fewer capsules overlap a sphere or a box than in the tests
    // above: each verdict is asked of one case in twenty.
    for (apart, overlapping) in [sphere_judged, cuboid_judged, half_space_judged] {
        assert!(
            apart > CASES / 20 && overlapping > CASES / 20,
            "premise: {apart} apart, {overlapping} overlapping"
        );
    }
    assert!(
        shrunk_overlapping > CASES / 20,
        "premise: only {shrunk_overlapping} shrunk capsules inside a box"
    );
    // Shrunk by more than a sphere's radius, not even through its centre.
    use crate::geometry::{Capsule, Point, Sphere};
    let through_centre = |radius| {
        Capsule::new(
            Point::new(-1.0, 0.0, 0.0),
            Point::new(1.0, 0.0, 0.0),
            radius,
        )
    };
    let sphere = Sphere::new(Point::origin(), 0.03);
    assert!(through_centre(-0.02).intersects(&sphere));
    assert!(!through_centre(-0.04).intersects(&sphere));
}

#[test]
fn segment_through_box_without_endpoint_inside_is_detected() {
    use crate::geometry::{Capsule, Cuboid, Point};
    let cuboid = Cuboid::from_corners(Point::new(-0.1, -0.1, -0.1), Point::new(0.1, 0.1, 0.1));
    let through = Capsule::new(Point::new(-1.0, 0.0, 0.0), Point::new(1.0, 0.0, 0.0), 0.0);
    // The line x + y = 0.25 passes the corner (0.1, 0.1) at 0.05 / sqrt(2) ≈ 0.035.
    let past_corner = Capsule::new(
        Point::new(-1.0, 1.25, 0.0),
        Point::new(1.25, -1.0, 0.0),
        0.03,
    );
    let grazing = Capsule::new(
        Point::new(-1.0, 1.25, 0.0),
        Point::new(1.25, -1.0, 0.0),
        0.04,
    );
    assert!(through.intersects(&cuboid));
    assert!(!past_corner.intersects(&cuboid));
    assert!(grazing.intersects(&cuboid));
}
