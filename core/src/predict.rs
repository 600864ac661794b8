//! The collision verdicts of many candidate models at one joint vector,
//! sharing the work between models that share an arm or the start of one.
//!
//! A model collides when one of its arms touches an obstacle or itself, or
//! when two of its arms touch each other: exactly the pairs that
//! [`crate::collision::collides`] tests. The first two depend only on the
//! arm's slice of the model's slots, so a [`Predictor`] sorts the members'
//! slices of each arm lexicographically (once per set of members) and, at
//! each joint vector, poses each distinct slice once, keeping the frames,
//! capsules and verdicts of the prefix it shares with the slice posed before
//! it. In the order space a child keeps, with probability about 1/3, a whole
//! arm of its parent; in the axes space models share long prefixes. A slice
//! that touches decides all its models at once, and so does a prefix: the
//! slices after it that share it are not posed. For the other models only
//! the capsule pairs across arms remain, tested per model against posed
//! slices: the arm with the most distinct slices is posed last, one slice at
//! a time, the others are kept in a pool of `C` capsules. Two arms whose
//! boxes around their bounding spheres are apart are not paired at all. A
//! model whose slice found no room in the pool is posed whole and checked by
//! [`model_collides`].
//!
//! The verdicts are exactly those of [`model_collides`]: each capsule is
//! posed by the same operations as in [`crate::kinematics::pose_robot`], and
//! each obstacle and pair is tested by the same functions with the same
//! arguments, only once where models share it, and skipped only where a
//! reject with a margin (the box screen of [`ScreenedWorld`], apart
//! reaches) shows that it would fail. Only the order of the tests differs,
//! and a verdict is their disjunction.
//!
//! Memory: a `Predictor<P, C>` holds `48·C` bytes of pool, 2.8 KB of posed
//! arm, 1.1 KB of screened obstacles and about 52 bytes per member of
//! capacity `P`: 21 KB for the Baxter problem (`P = 90`, `C = 256`).
//!
//! Not here: which models to predict, along which paths, from how many
//! samples ([`crate::select`]).

use crate::capacity::{MAX_ARMS, MAX_CAPSULES, MAX_MODULES};
use crate::collision::{ScreenedWorld, capsules_touch, capsules_touch_within, model_collides};
use crate::geometry::{Pose, Real, Vector};
use crate::kinematics::{
    Arm, JointKind, JointMotions, Model, PosedCapsule, PosedRobot, Robot, Slot,
};
use crate::world::World;

/// The slots of `model` on `arm`, as [`crate::kinematics::pose_robot`] takes
/// them (fewer when the model is short, none for a missing model).
fn arm_slots<'m>(model: Option<&'m Model>, arm: &Arm) -> &'m [Slot] {
    let slots = model.map_or(&[][..], Model::slots);
    let range = arm.positions();
    let end = range.end.min(slots.len());
    slots.get(range.start.min(end)..end).unwrap_or_default()
}

/// A distinct slice of one arm, in sorted order.
#[derive(Clone, Copy, Debug)]
struct Distinct {
    /// Where its members start in [`ArmPlan::order`].
    first: u16,
    /// Leading positions it shares with the distinct slice before it.
    shared: u8,
}

/// The members sorted by their slice of one arm.
#[derive(Clone, Debug)]
struct ArmPlan<const P: usize> {
    /// Member indices, sorted by slice.
    order: heapless::Vec<u16, P>,
    /// Per member index: its distinct slice.
    slice_of: [u16; P],
    distinct: heapless::Vec<Distinct, P>,
}

impl<const P: usize> ArmPlan<P> {
    fn new(models: &[Model], members: &[u16], arm: &Arm) -> Self {
        let slots = |member: u16| {
            let slot = members
                .get(usize::from(member))
                .copied()
                .unwrap_or(u16::MAX);
            arm_slots(models.get(usize::from(slot)), arm)
        };
        let mut order: heapless::Vec<u16, P> = (0..members.len().min(P) as u16).collect();
        order.sort_unstable_by(|&a, &b| slots(a).cmp(slots(b)));
        let mut plan = ArmPlan {
            order: heapless::Vec::new(),
            slice_of: [0; P],
            distinct: heapless::Vec::new(),
        };
        let mut previous: Option<&[Slot]> = None;
        for (index, &member) in order.iter().enumerate() {
            let current = slots(member);
            if previous != Some(current) {
                let shared = previous.map_or(0, |p| {
                    p.iter().zip(current).take_while(|(a, b)| a == b).count()
                });
                // One entry per member at most, and `order` holds at most P
                // members: never refused.
                let distinct = Distinct {
                    first: index as u16,
                    shared: shared as u8,
                };
                if plan.distinct.push(distinct).is_err() {
                    break;
                }
                previous = Some(current);
            }
            if let Some(slice) = plan.slice_of.get_mut(usize::from(member)) {
                *slice = plan.distinct.len().saturating_sub(1) as u16;
            }
        }
        plan.order = order;
        plan
    }

    /// The member indices of distinct slice `slice`.
    fn members_of(&self, slice: usize) -> &[u16] {
        let start = self.distinct.get(slice).map_or(0, |d| usize::from(d.first));
        let end = self
            .distinct
            .get(slice + 1)
            .map_or(self.order.len(), |d| usize::from(d.first));
        self.order.get(start..end).unwrap_or_default()
    }
}

/// One arm posed along a slice, kept for the next slice that shares its
/// start.
#[derive(Clone, Debug)]
pub(crate) struct ArmStack {
    /// `frames[p]`: the frame entering position `p`, before its joint motion.
    frames: [Pose; MAX_MODULES + 1],
    /// `starts[p]`: where the capsules of position `p` begin.
    starts: [u8; MAX_MODULES + 1],
    pub(crate) capsules: heapless::Vec<PosedCapsule, MAX_CAPSULES>,
    /// Positions posed, all free of contact.
    valid: usize,
    /// The position at which the posed prefix touched something.
    touched: Option<usize>,
    /// Added to every capsule's radius as it is posed (below zero for a
    /// link thinner than a negative margin).
    margin: Option<Real>,
    /// How that margin is graded along the arm.
    graded: Option<GradedMargin>,
    /// `before[p]`: sums over the joints before position `p`; with
    /// `graded` only.
    before: [JointsBefore; MAX_MODULES + 1],
    /// The farthest a link posed since the stack was made may move between
    /// checked points; with `graded` only.
    pub(crate) largest_move: f32,
}

/// Sums over the joints before a position of an arm, for a graded margin,
/// and the growth they give its capsules.
#[derive(Clone, Copy, Debug, Default)]
struct JointsBefore {
    /// How far the position's joint is from the arm's first joint at most
    /// (the link offsets before it).
    lever: f32,
    /// The squared accuracies.
    variance: f32,
    /// The half steps of the revolute joints, and each times its joint's
    /// lever less the half steps of the prismatic joints.
    turns: f32,
    lever_turns: f32,
    /// How much more than posed the capsules of the position are grown
    /// against the world (with a grown margin; set as they are posed).
    world_growth: f32,
}

impl JointsBefore {
    /// The sums with joint `self.lever` away added: accuracy `accuracy`,
    /// half step `step`, its link offset to the next `offset`.
    fn then(&self, accuracy: f32, step: f32, kind: JointKind, offset: f32) -> Self {
        let mut next = *self;
        next.lever += offset;
        next.variance += accuracy * accuracy;
        match kind {
            JointKind::Revolute => {
                next.turns += step;
                next.lever_turns += self.lever * step;
            }
            JointKind::Prismatic => next.lever_turns -= step,
        }
        next
    }

    /// How far a point `lever` from the arm's first joint, on a link moved
    /// by the joints from `self` up to `to`, moves when each of them moves
    /// by its half step at most: each revolute joint turns it about an axis
    /// no farther than `lever` less the joint's own lever, each prismatic
    /// one shifts it by its step.
    fn sweep(&self, to: &JointsBefore, lever: f32) -> f32 {
        let turns = to.turns - self.turns;
        let lever_turns = to.lever_turns - self.lever_turns;
        (lever * turns - lever_turns).max(0.0)
    }
}

impl ArmStack {
    pub(crate) fn new() -> Self {
        ArmStack {
            frames: [Pose::identity(); MAX_MODULES + 1],
            starts: [0; MAX_MODULES + 1],
            capsules: heapless::Vec::new(),
            valid: 0,
            touched: None,
            margin: None,
            graded: None,
            before: [JointsBefore::default(); MAX_MODULES + 1],
            largest_move: 0.0,
        }
    }

    /// Poses the capsules grown by `graded.margin` (shrunk when negative,
    /// below a radius of zero for links thinner than the margin), and tests
    /// them with that margin graded along the arm (see [`GradedMargin`]).
    pub(crate) fn with_graded_margin(graded: GradedMargin) -> Self {
        ArmStack {
            margin: Some(graded.margin),
            graded: Some(graded),
            ..ArmStack::new()
        }
    }

    /// Poses with `graded` from the next reset on.
    pub(crate) fn regrade(&mut self, graded: GradedMargin) {
        self.margin = Some(graded.margin);
        self.graded = Some(graded);
    }

    /// How much more than posed the capsules of position `position`, just
    /// posed, are grown against the world: how far they may move between
    /// checked points and their pose's error beyond the margin they were
    /// posed with. Zero unless the margin is graded and grows them.
    pub(crate) fn world_growth(&self, position: usize) -> f32 {
        self.before
            .get(position)
            .map_or(0.0, |own| own.world_growth)
    }

    pub(crate) fn reset(&mut self, mount: Pose) {
        if let Some(first) = self.frames.first_mut() {
            *first = mount;
        }
        self.capsules.clear();
        self.valid = 0;
        self.touched = None;
    }

    fn start(&self, position: usize) -> usize {
        self.starts.get(position).map_or(0, |&s| usize::from(s))
    }

    /// Poses `slots` of arm `arm`, which share their first `shared` positions
    /// with the slots posed before (since the last reset), and tells whether
    /// they touch an obstacle or themselves. When they do not, `capsules`
    /// holds the whole posed slice.
    pub(crate) fn advance(
        &mut self,
        robot: &Robot,
        world: &ScreenedWorld<'_>,
        arm: u8,
        slots: &[Slot],
        shared: usize,
        motions: &JointMotions,
    ) -> bool {
        // One copy of the loop each, so that the plain one pays nothing for
        // the graded margin.
        if self.graded.is_some() {
            self.advance_with::<true>(robot, world, arm, slots, shared, motions)
        } else {
            self.advance_with::<false>(robot, world, arm, slots, shared, motions)
        }
    }

    fn advance_with<const GRADED: bool>(
        &mut self,
        robot: &Robot,
        world: &ScreenedWorld<'_>,
        arm: u8,
        slots: &[Slot],
        shared: usize,
        motions: &JointMotions,
    ) -> bool {
        if self.touched.is_some_and(|at| at < shared) {
            return true;
        }
        self.touched = None;
        self.valid = self.valid.min(shared);
        self.capsules.truncate(self.start(self.valid));
        let skip = usize::from(robot.neighbour_skip());
        for (position, slot) in slots.iter().enumerate().skip(self.valid) {
            let mut frame = self
                .frames
                .get(position)
                .copied()
                .unwrap_or(Pose::identity());
            if let Some(module) = robot.module(usize::from(slot.module)) {
                let first = robot
                    .arms()
                    .get(usize::from(arm))
                    .map_or(0, |a| a.positions().start);
                let joint = robot.joint_index(first + position, slot);
                frame *= motions.motion(joint, slot.axis);
                // How far the link's segments reach from its joint (graded
                // margins only).
                let mut extent = 0.0;
                if GRADED && let Some(graded) = &self.graded {
                    extent = module.link.extent();
                    let (accuracy, kind) =
                        robot.module(joint).map_or((0.0, JointKind::Revolute), |m| {
                            (m.joint.accuracy, m.joint.kind)
                        });
                    let step = graded.half_steps.get(joint).copied().unwrap_or(0.0);
                    let offset = module.link.to_next.translation.vector.norm();
                    let before = self.before.get(position).copied().unwrap_or_default();
                    if let Some(next) = self.before.get_mut(position + 1) {
                        *next = before.then(accuracy, step, kind, offset);
                    }
                }
                // Positions more than `skip` back: the pairs `collides` tests.
                let far = if position > skip {
                    self.start(position - skip)
                } else {
                    0
                };
                // The most the graded margin adds to the radii of a pair
                // with this position: grown, with the earliest, as fewer
                // joints lie between later ones; shrunk, the whole margin.
                let widest_pair = match self.graded {
                    Some(graded) if GRADED && far > 0 => graded
                        .pair_change(self, 0, position, extent)
                        .max(2.0 * (-graded.margin).max(0.0)),
                    _ => 0.0,
                };
                let world_change = match self.graded {
                    Some(graded) if GRADED => {
                        let (change, moved) = graded.world_change(self, position, extent);
                        self.largest_move = self.largest_move.max(moved);
                        if let Some(own) = self.before.get_mut(position) {
                            own.world_growth = if graded.margin > 0.0 {
                                change.max(0.0)
                            } else {
                                0.0
                            };
                        }
                        Some(change)
                    }
                    _ => None,
                };
                for capsule in &module.link.capsules {
                    let mut capsule = capsule.transformed(&frame);
                    if let Some(margin) = self.margin {
                        // Shrunk below zero when thinner than the margin:
                        // the graded change adds back what the link's pose
                        // error does not need, and the radius left decides
                        // (against the world, how deep the segment must
                        // reach; for a pair, their sum, by
                        // `capsules_touch_within`).
                        capsule.radius += margin;
                    }
                    let posed = PosedCapsule {
                        bound: capsule.bounding_sphere(),
                        capsule,
                        arm,
                        position: position as u8,
                    };
                    let earlier = self.capsules.get(..far).unwrap_or_default();
                    let against_world = match world_change {
                        Some(change) => with_radius_change(&posed, change),
                        None => posed,
                    };
                    let touches_earlier = |a: &PosedCapsule| match &self.graded {
                        Some(graded) if GRADED => {
                            // Spheres apart by more than what the graded
                            // margin adds to the radii at most do not touch.
                            let reach = a.bound.radius + posed.bound.radius + widest_pair;
                            if nalgebra::distance_squared(&a.bound.center, &posed.bound.center)
                                > reach * reach
                            {
                                return false;
                            }
                            let earlier = usize::from(a.position);
                            let extra = graded.pair_change(self, earlier, position, extent);
                            capsules_touch_within(a, &posed, extra)
                        }
                        _ => capsules_touch(a, &posed),
                    };
                    if world.touches(&against_world) || earlier.iter().any(touches_earlier) {
                        self.touched = Some(position);
                        self.capsules.truncate(self.start(position));
                        self.valid = position;
                        return true;
                    }
                    // MAX_CAPSULES is MAX_MODULES links of MAX_LINK_CAPSULES
                    // capsules each: never refused.
                    if self.capsules.push(posed).is_err() {
                        break;
                    }
                }
                frame *= module.link.to_next;
            }
            if let Some(next) = self.frames.get_mut(position + 1) {
                *next = frame;
            }
            if let Some(next) = self.starts.get_mut(position + 1) {
                *next = self.capsules.len() as u8;
            }
            self.valid = position + 1;
        }
        false
    }
}

/// How a prediction's margin is graded along an arm. The robot's capsules
/// were posed grown by `margin` (shrunk for a negative one); each is then
/// tested grown by exactly the error of its pose, which grows with the
/// joints it depends on and with its distance from them, or shrunk by the
/// encoders' part of it, but no more than `margin`. Two errors add up.
/// Between two checked points of the path each joint moves by at most half
/// its step (`half_steps`, by joint index; zero for a shrunk check, whose
/// contacts at checked points are sure): a point of a segment moves by at
/// most the sum, over the joints that move it, of that half step times its
/// distance from the joint (the link offsets between them and the
/// segment's extent), or the half step itself for a prismatic joint. The
/// encoders err by their accuracy: the link at position `p` meets the
/// world with `0.5 · lever · error` (lever: from the arm's first joint to
/// the link's farthest point; error: the root sum of squares of the
/// accuracies of joints `0..=p`), and two links `i < j` of the arm meet
/// each other with `lever · error` (from joint `i + 1` to link `j`; joints
/// `i + 1..=j`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GradedMargin {
    pub(crate) margin: f32,
    pub(crate) half_steps: [f32; MAX_MODULES],
}

impl GradedMargin {
    /// What to add to the radius of the capsule of position `position`,
    /// whose segment reaches `extent` from its joint, against the world;
    /// and how far that segment may move between checked points.
    fn world_change(&self, stack: &ArmStack, position: usize, extent: f32) -> (f32, f32) {
        let first = JointsBefore::default();
        let own = stack.before.get(position).copied().unwrap_or_default();
        let to = stack.before.get(position + 1).copied().unwrap_or_default();
        let lever = own.lever + extent;
        let encoders = 0.5 * lever * libm::sqrtf(to.variance.max(0.0));
        let moved = first.sweep(&to, lever);
        (self.change(moved + encoders, 1.0), moved)
    }

    /// What to add to the sum of the radii of capsules of positions
    /// `earlier` and `later` (`extent` as above, of the later).
    fn pair_change(&self, stack: &ArmStack, earlier: usize, later: usize, extent: f32) -> f32 {
        let from = stack.before.get(earlier + 1).copied().unwrap_or_default();
        let own = stack.before.get(later).copied().unwrap_or_default();
        let to = stack.before.get(later + 1).copied().unwrap_or_default();
        let lever = own.lever + extent;
        let encoders =
            (lever - from.lever).max(0.0) * libm::sqrtf((to.variance - from.variance).max(0.0));
        self.change(from.sweep(&to, lever) + encoders, 2.0)
    }

    /// The change that grows by `error` capsules grown by `share` times the
    /// margin, or shrinks them by `error` but no more than that.
    fn change(&self, error: f32, share: f32) -> f32 {
        let whole = share * libm::fabsf(self.margin);
        if self.margin < 0.0 {
            whole - error.min(whole)
        } else {
            error - whole
        }
    }
}

/// `capsule` with `change` added to its radius and to its bounding
/// sphere's. The radius may go below zero: the segment must then reach that
/// deep into an obstacle (see [`crate::geometry::query`]).
pub(crate) fn with_radius_change(capsule: &PosedCapsule, change: Real) -> PosedCapsule {
    let mut changed = *capsule;
    changed.capsule.radius += change;
    changed.bound.radius += change;
    changed
}

/// What posing one distinct slice found.
#[derive(Clone, Copy, Debug)]
enum Posed {
    /// It touches an obstacle or itself.
    Touches,
    /// Free; its capsules are `pool[start..start + len]`.
    Free { start: u16, len: u16, reach: Reach },
    /// Free, but the pool was full.
    Unpooled,
}

/// The axis-aligned box around the bounding spheres of a posed slice,
/// widened by [`REACH_MARGIN`] of their magnitude: when two slices' reaches
/// are apart, no bounding sphere of one overlaps one of the other, however
/// the overlap test rounds, so no capsule pair between them can touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Reach {
    lo: Vector,
    hi: Vector,
}

/// Margin of a [`Reach`], relative to the magnitude of its coordinates.
const REACH_MARGIN: Real = 1e-4;

impl Reach {
    pub(crate) fn of(capsules: &[PosedCapsule]) -> Self {
        let mut reach = Reach {
            lo: Vector::repeat(Real::INFINITY),
            hi: Vector::repeat(Real::NEG_INFINITY),
        };
        if capsules.is_empty() {
            return reach;
        }
        for capsule in capsules {
            let (centre, radius) = (capsule.bound.center.coords, capsule.bound.radius);
            reach.lo = reach.lo.inf(&centre.add_scalar(-radius));
            reach.hi = reach.hi.sup(&centre.add_scalar(radius));
        }
        let magnitude = reach.lo.abs().max().max(reach.hi.abs().max());
        let margin = REACH_MARGIN * (1.0 + magnitude);
        reach.lo.add_scalar_mut(-margin);
        reach.hi.add_scalar_mut(margin);
        reach
    }

    pub(crate) fn apart(&self, other: &Reach) -> bool {
        let below = |a: &Reach, b: &Reach| a.hi.iter().zip(b.lo.iter()).any(|(h, l)| h < l);
        below(self, other) || below(other, self)
    }

    /// The box around both.
    pub(crate) fn union(&self, other: &Reach) -> Reach {
        Reach {
            lo: self.lo.inf(&other.lo),
            hi: self.hi.sup(&other.hi),
        }
    }
}

/// Collision verdicts for a set of members (population slots) at joint
/// vectors, with up to `P` members and a pool of `C` capsules.
#[derive(Debug)]
pub struct Predictor<'a, const P: usize, const C: usize> {
    robot: &'a Robot,
    world: ScreenedWorld<'a>,
    models: &'a [Model],
    members: heapless::Vec<u16, P>,
    arms: heapless::Vec<ArmPlan<P>, MAX_ARMS>,
    /// The arm posed last, one slice at a time, never pooled.
    last: usize,
    stack: ArmStack,
    pool: heapless::Vec<PosedCapsule, C>,
    /// Per pooled arm (see [`pooled_row`]) and distinct slice: what posing
    /// it found, and whether an undecided member has it.
    posed: [[Posed; P]; POOLED_ARMS],
    needed: [[bool; P]; POOLED_ARMS],
}

/// Arms whose posed slices are kept: all but the last.
const POOLED_ARMS: usize = MAX_ARMS - 1;

/// The row of arm `a` in the per-pooled-arm arrays, with arm `last` not
/// pooled.
fn pooled_row(last: usize, a: usize) -> Option<usize> {
    match a.cmp(&last) {
        core::cmp::Ordering::Less => Some(a),
        core::cmp::Ordering::Equal => None,
        core::cmp::Ordering::Greater => Some(a - 1),
    }
}

impl<'a, const P: usize, const C: usize> Predictor<'a, P, C> {
    /// A predictor for `models` (a population's slots), with no members yet.
    pub fn new(robot: &'a Robot, world: &'a World, models: &'a [Model]) -> Self {
        Predictor {
            robot,
            world: ScreenedWorld::new(world),
            models,
            members: heapless::Vec::new(),
            arms: heapless::Vec::new(),
            last: 0,
            stack: ArmStack::new(),
            pool: heapless::Vec::new(),
            posed: [[Posed::Unpooled; P]; POOLED_ARMS],
            needed: [[false; P]; POOLED_ARMS],
        }
    }

    /// Predicts for `members` (slots of the models; past `P` dropped) from
    /// now on. A slot with no model never collides.
    pub fn plan(&mut self, members: &[u16]) {
        self.members = members.iter().copied().take(P).collect();
        self.arms.clear();
        // A robot has at most MAX_ARMS arms: never refused.
        for arm in self.robot.arms() {
            let plan = ArmPlan::new(self.models, &self.members, arm);
            if self.arms.push(plan).is_err() {
                break;
            }
        }
        // Most distinct slices: posed last, so never pooled.
        self.last = (0..self.arms.len())
            .max_by_key(|&a| {
                let distinct = self.arms.get(a).map_or(0, |p| p.distinct.len());
                (distinct, core::cmp::Reverse(a))
            })
            .unwrap_or(0);
    }

    pub fn members(&self) -> &[u16] {
        &self.members
    }

    fn model(&self, member: usize) -> Option<&'a Model> {
        let slot = self.members.get(member)?;
        self.models.get(usize::from(*slot))
    }

    /// At `motions`, clears `undecided[i]` for each undecided member `i`
    /// (an index into [`Predictor::members`]) whose model collides. Members
    /// not undecided are not checked.
    pub fn find_contacts(
        &mut self,
        motions: &JointMotions,
        undecided: &mut [bool],
        scratch: &mut PosedRobot,
    ) {
        let robot = self.robot;
        for (a, plan) in self.arms.iter().enumerate() {
            let row = pooled_row(self.last, a);
            let Some(needed) = row.and_then(|r| self.needed.get_mut(r)) else {
                continue;
            };
            needed.fill(false);
            for (member, _) in undecided.iter().enumerate().filter(|(_, u)| **u) {
                let slice = plan.slice_of.get(member).copied().unwrap_or(0);
                if let Some(flag) = needed.get_mut(usize::from(slice)) {
                    *flag = true;
                }
            }
        }
        self.pool.clear();
        for (a, (arm, plan)) in robot.arms().iter().zip(&self.arms).enumerate() {
            let Some(row) = pooled_row(self.last, a) else {
                continue;
            };
            let (Some(needed), Some(posed)) = (self.needed.get(row), self.posed.get_mut(row))
            else {
                continue;
            };
            self.stack.reset(arm.mount);
            let mut carried = 0;
            for (slice, (distinct, state)) in plan.distinct.iter().zip(posed.iter_mut()).enumerate()
            {
                let shared = carried.min(usize::from(distinct.shared));
                if !needed.get(slice).copied().unwrap_or(false) {
                    carried = shared;
                    continue;
                }
                carried = usize::MAX;
                let member = plan.order.get(usize::from(distinct.first));
                let model = member.and_then(|&m| self.members.get(usize::from(m)));
                let slots = arm_slots(model.and_then(|&s| self.models.get(usize::from(s))), arm);
                *state = if self
                    .stack
                    .advance(robot, &self.world, a as u8, slots, shared, motions)
                {
                    Posed::Touches
                } else {
                    let start = self.pool.len();
                    match self.pool.extend_from_slice(&self.stack.capsules) {
                        Ok(()) => Posed::Free {
                            start: start as u16,
                            len: self.stack.capsules.len() as u16,
                            reach: Reach::of(&self.stack.capsules),
                        },
                        Err(_) => Posed::Unpooled,
                    }
                };
            }
        }
        let (Some(arm), Some(plan)) = (robot.arms().get(self.last), self.arms.get(self.last))
        else {
            return;
        };
        self.stack.reset(arm.mount);
        let mut carried = 0;
        for (slice, distinct) in plan.distinct.iter().enumerate() {
            let shared = carried.min(usize::from(distinct.shared));
            let group = plan.members_of(slice);
            if !group
                .iter()
                .any(|&m| undecided.get(usize::from(m)).copied().unwrap_or(false))
            {
                carried = shared;
                continue;
            }
            carried = usize::MAX;
            let first = group.first().map_or(usize::MAX, |&m| usize::from(m));
            let slots = arm_slots(self.model(first), arm);
            let touches =
                self.stack
                    .advance(robot, &self.world, self.last as u8, slots, shared, motions);
            let reach = Reach::of(if touches { &[] } else { &self.stack.capsules });
            for &member in group {
                let member = usize::from(member);
                let Some(flag) = undecided.get_mut(member) else {
                    continue;
                };
                if *flag && (touches || self.touches_across(member, &reach, motions, scratch)) {
                    *flag = false;
                }
            }
        }
    }

    /// With the last arm of `member` posed free in the stack, reaching
    /// `last`: whether another arm of it touches, or two of its arms touch
    /// each other.
    fn touches_across(
        &self,
        member: usize,
        last: &Reach,
        motions: &JointMotions,
        scratch: &mut PosedRobot,
    ) -> bool {
        let mut pooled = true;
        for (a, plan) in self.arms.iter().enumerate() {
            let Some(posed) = pooled_row(self.last, a).and_then(|r| self.posed.get(r)) else {
                continue;
            };
            let slice = plan.slice_of.get(member).copied().unwrap_or(0);
            match posed.get(usize::from(slice)) {
                Some(Posed::Touches) => return true,
                Some(Posed::Free { .. }) => {}
                Some(Posed::Unpooled) | None => pooled = false,
            }
        }
        if !pooled {
            return self.model(member).is_some_and(|model| {
                model_collides(self.robot, self.world.world(), model, motions, scratch)
            });
        }
        let arms = self.arms.len();
        (0..arms).any(|a| {
            let (first, first_reach) = self.posed_arm(a, member, last);
            (a + 1..arms).any(|b| {
                let (second, second_reach) = self.posed_arm(b, member, last);
                !first_reach.apart(&second_reach)
                    && first
                        .iter()
                        .any(|x| second.iter().any(|y| capsules_touch(x, y)))
            })
        })
    }

    /// The posed capsules of arm `a` of `member` (whose slices are free)
    /// and their reach; `last` is the reach of the last arm.
    fn posed_arm(&self, a: usize, member: usize, last: &Reach) -> (&[PosedCapsule], Reach) {
        let Some(row) = pooled_row(self.last, a) else {
            return (&self.stack.capsules, *last);
        };
        let slice = self
            .arms
            .get(a)
            .and_then(|plan| plan.slice_of.get(member))
            .copied()
            .unwrap_or(0);
        match self.posed.get(row).and_then(|p| p.get(usize::from(slice))) {
            Some(&Posed::Free { start, len, reach }) => {
                let start = usize::from(start);
                let capsules = self.pool.get(start..start + usize::from(len));
                (capsules.unwrap_or_default(), reach)
            }
            _ => (&[], Reach::of(&[])),
        }
    }
}

#[cfg(test)]
mod tests;
