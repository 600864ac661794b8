//! The exact strategy: every candidate of every arm scored over every test
//! so far, and each test a motion of one arm chosen for its expected
//! information.
//!
//! It needs a model space that is a product over arms ([`ModelSpace::arm_sizes`]:
//! each arm's order, or each arm's axes). A motion of one arm, with the
//! others held still, touches the world or that arm itself depending on the
//! arm's own candidate alone, so the (7!)² Baxter orders are scored as two
//! sets of 7! = 5,040. Contact across arms is the exception: a candidate
//! whose posed capsules, grown by the contact margin, touch those of the
//! other arms' likely candidates is *uncertain* for that
//! motion and is not scored by it (the still candidates beyond the first
//! `STILL_CAPSULES` capsules are judged by the box around their links),
//! unless the other arm is identified and the candidate, shrunk by its
//! margin, touches that arm's model shrunk by the other's: then it touches
//! as surely as it would touch the world.
//!
//! Scores are mismatches `m` (a byte per candidate). With a sensor that
//! flips with probability ε, a candidate's posterior is proportional to
//! ρ^m, ρ = ε/(1 − ε). A candidate more than [`Exact::margin`] mismatches
//! behind the best of its arm is dropped for good (its weight is below
//! 10⁻⁹ of the best's). An arm is identified when its best candidate's
//! posterior reaches `1 − (1 − confidence)/arms`.
//!
//! A test is chosen among `proposals` random motions of the arms not yet
//! identified: each is judged on up to `sample` of that arm's likeliest
//! candidates, and the one with the largest expected information gain
//! about them, discounted by the weight of uncertain candidates, is made.
//! Paths are checked at points no more than `check_spacing` apart in every
//! joint, the start among them, each capsule grown by how far its segment
//! may move between two of them (each joint that moves it: half its step
//! times its distance from the segment's farthest point) and by its pose's
//! error from the encoders: a candidate clear there, and clear of the
//! likely candidates of the other arms by as much, is surely free. One
//! that touches at a point is checked again around it, at points close
//! enough that no link moves more between them than half the arm's reach
//! times half the spacing (2.2 cm on Baxter). A candidate surely touches
//! where its capsules, shrunk by the encoders' error, touch at a checked
//! point; between the two it is uncertain: a test the truth would only
//! graze never counts against it. The encoders' error is graded along the
//! arm (`GradedMargin` in `predict`): a link meets the world with half its
//! distance from the arm's first joint times the combined accuracy of the
//! joints before it, and two links of the arm meet each other with the
//! accuracy of the joints between them over the lever between them;
//! shrunk, never more than the arm's contact margin, half its reach times
//! the larger of the encoders' combined accuracy and half the check
//! spacing. A link pair that stays within the whole margin of each other
//! would leave its candidates uncertain for every motion. Each motion's gain is discounted by the share of
//! candidates it leaves within a margin of something at its end, from
//! where no motion could test them. When few candidates are left, half
//! the proposals aim at configurations where they disagree, and their
//! paths are checked more finely (`aimed_check_spacing`): the margin
//! shrinks with the step, and twins that differ by millimetres are told
//! apart only within a margin that small. When no
//! motion is informative, the arm makes the one that most candidates
//! predict free of contact and clear at its end, so that it gets somewhere
//! new, unless an identified arm can first move to where it is an obstacle
//! that tells them apart (`Exact::reposition`); after `patience` tests
//! in a row with no informative motion (when an arm's best is tied, one
//! that changes the tie), the candidates left are [`Exact::stuck`]:
//! indistinguishable by contact. Sooner, after `barren_patience` such
//! tests for each arm of the robot, when at each of them every open arm's
//! best was a tie, among at most 8 candidates judged or the only ones
//! judged, and none of up to 1,024 uniform configurations of the robot
//! parted it (one pose of a tied candidate for each candidate path the
//! test judged, the other arms held in their best models; a tie too large
//! for 64 of them is not called barren): twins that touch alike wherever
//! they are posed.
//!
//! Memory: one byte per candidate of every arm (10,080 for the Baxter
//! order problem, 2,916 for its axes), in a [`Scores`] store, plus which still
//! candidates the chosen test drew (a `StillPick` each, 2 KB on a 32-bit
//! target); [`Exact::select`] and [`Exact::observe`] pose them on the stack
//! (a `Still`, about 11 KB: a box and a weight each, and
//! `STILL_CAPSULES` posed capsules), next to [`MAX_SAMPLE`] arm slices
//! (a byte per slot, 4 KB).
//!
//! An arm with more candidates than [`ExactParams::sampled_above`] (10
//! modules) is not scored whole on every test but sampled, when the store
//! keeps the tests made ([`Scores::KEEPS_HISTORY`]; see `sampled.rs`).
//!
//! Not here: the schedule of iterations and when a run stops
//! ([`crate::identify`]).

use crate::capacity::{MAX_ARMS, MAX_CAPSULES, MAX_MODULES, Rank};
use crate::collision::ScreenedWorld;
use crate::collision::{capsules_touch, capsules_touch_within};
use crate::geometry::Pose;
use crate::kinematics::{Arm, JointMotions, JointVector, Model, PosedCapsule, Robot, Slot};
use crate::predict::{ArmStack, GradedMargin, Reach, with_radius_change};
use crate::random::{below, uniform, within_limits};
use crate::space::ModelSpace;
use crate::world::World;
use rand_core::Rng;
pub use scores::{InlineScores, Recorded, Scores};
use slices::ArmSlices;

mod sampled;
mod scores;
mod slices;

/// Most candidates a proposal is judged on, and the chunk in which an
/// observation is scored.
pub const MAX_SAMPLE: usize = 256;
/// Most points checked along one motion.
pub const MAX_CHECKS: usize = 256;
/// At most this many candidates left to judge on: half the proposals go
/// to configurations where two of them disagree.
const FOCUS_CANDIDATES: usize = 8;
/// Configurations drawn to find one where the candidates left disagree.
const FOCUS_DRAWS: usize = 32;
/// Tests in a row a sampled arm's closed best survives before the arm is
/// identified, each chosen to tell it from uniform draws of the arm: the
/// closure is local, and an order the tests cannot tell from the best may
/// lie where nothing was scored. A wrong best that a test tells from about
/// half the draws survives it about half the time.
const SAMPLED_CONFIRMATIONS: u8 = 8;
/// Most configurations drawn, each test, to find one that parts a tie.
const BARREN_DRAWS: usize = 1024;
/// The fewest configurations drawn for a tie, each test, for it to be
/// called barren: a larger tie is not.
const MIN_BARREN_DRAWS: usize = 64;
/// Motions of an identified arm tried when no motion of the others is
/// informative ([`Exact::reposition`]).
const REPOSITIONS: usize = 16;
/// Motions of an open arm that judge where a repositioned arm would be.
const LOOKAHEAD: usize = 32;
/// Most motions proposed for one test.
pub const MAX_PROPOSALS: usize = 1024;
/// Relative weight from which a candidate of a still arm is one whose
/// reach the moving arm must keep clear of.
const STILL_WEIGHT: f32 = 1e-3;
/// A moving candidate within reach of still candidates that weigh this
/// share of them all may touch them: its verdict is uncertain.
const NEAR_SHARE: f32 = 0.01;
/// Relative weight below which a candidate is dropped.
const DROPPED_WEIGHT: f32 = 1e-9;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactParams {
    /// Motions proposed per test.
    pub proposals: usize,
    /// Candidates of the moving arm each proposal is judged on.
    pub sample: usize,
    /// ε: the probability that a contact flag, or a prediction of the true
    /// model, is wrong.
    pub flip_probability: f32,
    /// The confident rule fires when the identified model's posterior
    /// reaches this.
    pub confidence: f32,
    /// Largest change of any joint between two checked points of a path.
    pub check_spacing: f32,
    /// The same for the motions aimed at configurations where the few
    /// candidates left disagree: their contact margin shrinks with it.
    pub aimed_check_spacing: f32,
    /// Tests in a row without an informative motion (with the moving arm's
    /// best tied: without one that changed the tie) after which the
    /// remaining candidates are reported indistinguishable.
    pub patience: u32,
    /// The same, for each arm of the robot, for tests in a row at which
    /// every open arm's best was a tie (among at most 8 candidates judged,
    /// or the only ones judged and at most 32 on the host's defaults) that
    /// none of up to 1,024 uniform configurations of the robot parted:
    /// candidates that touch alike wherever they are posed.
    pub barren_patience: u32,
    /// An arm with more candidates than this is sampled (when the store
    /// keeps the tests made: only some of its candidates are scored).
    pub sampled_above: usize,
    /// Candidates of a sampled arm scored from the first test, evenly
    /// spaced in rank.
    pub sample_start: usize,
}

impl ExactParams {
    /// Defaults measured on Baxter and other robots (see docs/experiments.md).
    pub const DEFAULT: ExactParams = ExactParams {
        proposals: 16,
        sample: 128,
        flip_probability: 0.02,
        confidence: 0.999,
        check_spacing: 0.05,
        aimed_check_spacing: 0.05 / 8.0,
        patience: 250,
        barren_patience: 25,
        sampled_above: 362_880,
        sample_start: 32_768,
    };
}

/// One arm's candidates: `scores[offset..offset + size]`.
#[derive(Clone, Copy, Debug)]
struct Factor {
    offset: usize,
    size: usize,
    /// What one step of this arm's digit adds to the model's rank.
    weight: Rank,
    /// The fewest mismatches of a live candidate, and the first with it.
    best: u8,
    best_index: usize,
    dropped: usize,
    /// Sampled ([`ExactParams::sampled_above`]): candidates not scored yet.
    unscored: usize,
    sampled: bool,
    /// Sampled: whether the last observation found every neighbour of the
    /// candidates that matter scored, and none of those new among them.
    closed: bool,
    /// Sampled: tests in a row, since the arm closed, that its best
    /// survived, each chosen to tell it from uniform draws of the arm.
    confirmed: u8,
}

/// Marks a dropped candidate.
const DROPPED: u8 = u8::MAX;
/// Marks a candidate of a sampled arm not scored yet.
const UNSCORED: u8 = u8::MAX - 1;
/// The most mismatches a score counts.
const MOST_MISMATCHES: u8 = UNSCORED - 1;

/// Most unscored neighbours scored after a test of a sampled arm.
pub const NEIGHBOURS_SCORED: usize = 1024;
/// Uniform draws scored after a test of a sampled arm, when unscored.
pub const DRAWS_SCORED: usize = 256;

/// The chosen test: where to move, which arm moves, and the reach of the
/// still arms' likely candidates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactTest {
    pub target: JointVector,
    pub arm: u8,
    /// Expected information about the moving arm, in nats.
    pub gain: f32,
    /// Largest change of any joint between two points of the path that
    /// are checked: [`Exact::observe`] checks it as it was chosen.
    pub spacing: f32,
}

/// Posed capsules of the still arms' likely candidates held at once; the
/// candidates beyond them are judged by their box alone.
const STILL_CAPSULES: usize = 64;

/// One likely candidate of a still arm, as drawn: enough to pose it again.
#[derive(Clone, Copy, Debug, PartialEq)]
struct StillPick {
    index: usize,
    arm: u8,
    level: u8,
}

/// Most likely candidates of the still arms one turn draws: up to
/// [`MAX_SAMPLE`] of every arm but the moving one.
const STILL_PICKS: usize = MAX_SAMPLE * (MAX_ARMS - 1);

/// The likely candidates of the still arms that one turn drew, in the order
/// drawn.
type StillDraw = heapless::Vec<StillPick, STILL_PICKS>;

/// One likely candidate of a still arm: the box around its posed links,
/// its weight, where its capsules are in [`Still::capsules`] (`None` when
/// they did not fit), and whether it is the identified model of its arm.
#[derive(Clone, Copy, Debug, PartialEq)]
struct StillCandidate {
    reach: Reach,
    weight: f32,
    capsules: Option<(u8, u8)>,
    known: bool,
}

/// The likely candidates of the still arms, posed where they are held, and
/// the box around them all; `known_margin`: the largest contact margin of
/// an arm with a known candidate.
#[derive(Clone, Debug, PartialEq)]
struct Still {
    around: Reach,
    each: heapless::Vec<StillCandidate, STILL_PICKS>,
    capsules: heapless::Vec<PosedCapsule, STILL_CAPSULES>,
    total: f32,
    known_margin: f32,
}

impl Still {
    fn new() -> Self {
        Still {
            around: Reach::of(&[]),
            each: heapless::Vec::new(),
            capsules: heapless::Vec::new(),
            total: 0.0,
            known_margin: 0.0,
        }
    }

    /// Adds a candidate posed as `capsules`; `known` when it is the
    /// identified model of its arm, whose contact margin is `margin`.
    fn add(
        &mut self,
        capsules: &[PosedCapsule],
        weight: f32,
        known: Option<f32>,
    ) -> Result<(), ()> {
        let reach = Reach::of(capsules);
        let start = self.capsules.len();
        let pooled = start + capsules.len() <= STILL_CAPSULES
            && self.capsules.extend_from_slice(capsules).is_ok();
        let range = u8::try_from(start)
            .ok()
            .zip(u8::try_from(capsules.len()).ok());
        self.each
            .push(StillCandidate {
                reach,
                weight,
                capsules: if pooled { range } else { None },
                known: known.is_some(),
            })
            .map_err(|_| ())?;
        if let Some(margin) = known {
            self.known_margin = self.known_margin.max(margin);
        }
        self.around = if self.each.len() == 1 {
            reach
        } else {
            self.around.union(&reach)
        };
        self.total += weight;
        Ok(())
    }

    /// Whether `capsules` (posed links of the moving arm, shrunk by its
    /// margin) touch the identified model of a still arm, its capsules
    /// shrunk by that arm's margin: a contact as sure as one with the world.
    fn touches_known(&self, capsules: &[PosedCapsule]) -> bool {
        let reach = Reach::of(capsules);
        self.each
            .iter()
            .filter(|c| c.known && !c.reach.apart(&reach))
            .filter_map(|c| c.capsules)
            .any(|(start, len)| {
                let (start, len) = (usize::from(start), usize::from(len));
                let held = self.capsules.get(start..start + len).unwrap_or_default();
                capsules.iter().any(|moving| {
                    held.iter()
                        .any(|held| capsules_touch_within(moving, held, -self.known_margin))
                })
            })
    }

    /// Whether the candidates that `capsules` (posed links of the moving
    /// arm) may touch weigh at least [`NEAR_SHARE`] of them all: those whose
    /// capsules touch them, or, for those not pooled, whose box does.
    ///
    /// Each moving capsule is grown by `growth` of it: how far its link
    /// may move from where it was posed. Capsule pairs whose boxes are
    /// apart are not tested: their bounding spheres do not overlap (see
    /// [`Reach`]), so they do not touch.
    fn near(&self, capsules: &[PosedCapsule], growth: impl Fn(&PosedCapsule) -> f32) -> bool {
        // The box of each moving capsule (a slice of an arm holds at most
        // MAX_CAPSULES), and of them all.
        let mut each_reach: heapless::Vec<Reach, MAX_CAPSULES> = heapless::Vec::new();
        let mut reach = Reach::of(&[]);
        for capsule in capsules {
            let one = Reach::of(core::slice::from_ref(&with_radius_change(
                capsule,
                growth(capsule),
            )));
            reach = reach.union(&one);
            // Full: the capsules beyond are tested against every held one.
            let _ = each_reach.push(one);
        }
        if reach.apart(&self.around) {
            return false;
        }
        let mut within = 0.0f32;
        for candidate in &self.each {
            if candidate.reach.apart(&reach) {
                continue;
            }
            let touches = match candidate.capsules {
                Some((start, len)) => {
                    let (start, len) = (usize::from(start), usize::from(len));
                    let held = self.capsules.get(start..start + len).unwrap_or_default();
                    capsules.iter().enumerate().any(|(i, moving)| {
                        if each_reach
                            .get(i)
                            .is_some_and(|reach| reach.apart(&candidate.reach))
                        {
                            return false;
                        }
                        let moving = with_radius_change(moving, growth(moving));
                        held.iter().any(|held| capsules_touch(&moving, held))
                    })
                }
                None => true,
            };
            if touches {
                within += candidate.weight;
                if within >= NEAR_SHARE * self.total {
                    return true;
                }
            }
        }
        false
    }
}

/// Scratch space of [`Exact::select`] lent to [`Exact::reposition`], so
/// that the stack holds one of each.
struct Scratch<'s> {
    sample: &'s mut heapless::Vec<(usize, u8), MAX_SAMPLE>,
    slices: &'s mut ArmSlices,
    verdicts: &'s mut [Verdict; MAX_SAMPLE],
    drawn: &'s mut StillDraw,
    still: &'s mut Option<Still>,
}

/// What a candidate predicts for a motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Free,
    Touches,
    /// Free of the world and itself, but within reach of another arm.
    Uncertain,
}

impl Verdict {
    /// Whether the contact flag `collided` contradicts the verdict (an
    /// uncertain one it never does).
    fn contradicts(self, collided: bool) -> bool {
        match self {
            Verdict::Touches => !collided,
            Verdict::Free => collided,
            Verdict::Uncertain => false,
        }
    }
}

type Slice = heapless::Vec<Slot, MAX_MODULES>;

/// Per-arm scores of every candidate, kept in `T`.
#[derive(Clone, Debug)]
pub struct Exact<T> {
    scores: T,
    factors: heapless::Vec<Factor, MAX_ARMS>,
    params: ExactParams,
    /// ρ^d for d = 0..=margin.
    weights: [f32; 32],
    margin: u8,
    /// Per arm: how far a link may be from where a prediction puts it.
    contact_margin: [f32; MAX_ARMS],
    /// Tests in a row for which no proposed motion could tell any two
    /// relevant candidates apart.
    uninformative: u32,
    /// Of those, the last tests in a row that were barren: every open arm's
    /// best a tie, and no configuration drawn parted it.
    barren: u32,
    /// Whether the last selection found, or could not rule out, a
    /// configuration that parts a tie of an open arm's best.
    tie_may_part: bool,
    /// The still candidates the test chosen last was judged against, posed
    /// again by [`Exact::observe`].
    still: StillDraw,
}

fn entropy(p: f32) -> f32 {
    let h = |x: f32| if x > 0.0 { -x * libm::logf(x) } else { 0.0 };
    h(p) + h(1.0 - p)
}

impl<T: Scores> Exact<T> {
    /// Scores for `space`, or `None` when it is not a product over the
    /// robot's arms or has more candidates over all arms than `T` holds.
    pub fn new<S: ModelSpace>(space: &S, robot: &Robot, params: ExactParams) -> Option<Self> {
        let mut exact = Self::empty(params);
        exact.init(space, robot).then_some(exact)
    }

    /// No candidates yet: [`Exact::init`] sets them up where the value
    /// lives (in place, the scores are a byte per candidate, too many to
    /// build and then move on a small stack).
    pub(crate) fn empty(params: ExactParams) -> Self {
        Exact {
            scores: T::default(),
            factors: heapless::Vec::new(),
            params,
            weights: [0.0; 32],
            margin: 1,
            contact_margin: [0.0; MAX_ARMS],
            uninformative: 0,
            barren: 0,
            tie_may_part: true,
            still: StillDraw::new(),
        }
    }

    /// Whether [`Exact::init`] sets up `space` with `params`: it is a
    /// product over the robot's arms, `T` holds its candidates over all
    /// arms, and keeps the tests if an arm is to be sampled. Checked
    /// without building anything. Out of line: its frame is not added to
    /// its callers'.
    #[inline(never)]
    pub(crate) fn fits<S: ModelSpace>(space: &S, robot: &Robot, params: &ExactParams) -> bool {
        let sizes = space.arm_sizes();
        if sizes.len() != robot.arms().len() || params.check().is_err() {
            return false;
        }
        let total = sizes
            .iter()
            .try_fold(0 as Rank, |sum, &size| sum.checked_add(size));
        let sampled = sizes
            .iter()
            .any(|&size| size > params.sampled_above as Rank);
        sizes.iter().try_fold(1 as Rank, |p, &s| p.checked_mul(s)) == Some(space.size())
            && total.is_some_and(|total| total <= T::CAPACITY as Rank)
            && (T::KEEPS_HISTORY || !sampled)
    }

    /// Zero scores for every candidate of `space`; `false` (and nothing
    /// usable) unless [`Exact::fits`].
    pub(crate) fn init<S: ModelSpace>(&mut self, space: &S, robot: &Robot) -> bool {
        let params = self.params;
        if !Self::fits(space, robot, &params) {
            return false;
        }
        let sizes = space.arm_sizes();
        self.factors.clear();
        let mut offset = 0;
        for (a, &size) in sizes.iter().enumerate() {
            let weight = sizes.iter().skip(a + 1).product::<Rank>();
            let Ok(size) = usize::try_from(size) else {
                return false;
            };
            let factor = Factor {
                offset,
                size,
                weight,
                best: 0,
                best_index: 0,
                dropped: 0,
                unscored: 0,
                sampled: size > params.sampled_above,
                closed: false,
                confirmed: 0,
            };
            if self.factors.push(factor).is_err() {
                return false;
            }
            offset += size;
        }
        if !self.scores.reset(offset, 0) {
            return false;
        }
        for factor in self.factors.iter().filter(|f| f.sampled) {
            let stride = factor.size.div_ceil(params.sample_start).max(1);
            let arm = factor.offset..factor.offset + factor.size;
            for (i, score) in self
                .scores
                .as_mut_slice()
                .get_mut(arm)
                .unwrap_or_default()
                .iter_mut()
                .enumerate()
            {
                if i % stride != 0 {
                    *score = UNSCORED;
                }
            }
        }
        let rho = params.flip_probability / (1.0 - params.flip_probability);
        let mut margin = 0u8;
        let mut w = 1.0f32;
        self.weights = [0.0; 32];
        for (d, slot) in self.weights.iter_mut().enumerate() {
            *slot = w;
            margin = d as u8;
            if w <= DROPPED_WEIGHT {
                break;
            }
            w *= rho;
        }
        self.margin = margin.max(1);
        for (a, (arm, slot)) in robot
            .arms()
            .iter()
            .zip(&mut self.contact_margin)
            .enumerate()
        {
            let modules = robot.modules().get(arm.positions()).unwrap_or_default();
            let encoders = libm::sqrtf(
                modules
                    .iter()
                    .map(|m| m.joint.accuracy * m.joint.accuracy)
                    .sum(),
            );
            *slot = 0.5 * robot.arm_reach(a) * encoders.max(params.check_spacing * 0.5);
        }
        self.uninformative = 0;
        self.still.clear();
        // Counts each arm's unscored candidates (none but a sampled arm's).
        for arm in 0..self.factors.len() {
            self.rescore(arm);
        }
        true
    }

    /// Candidates more than this many mismatches behind their arm's best
    /// are dropped.
    pub fn margin(&self) -> u8 {
        self.margin
    }

    /// Candidates scored, over all arms.
    pub fn candidates(&self) -> usize {
        self.factors.iter().map(|f| f.size - f.unscored).sum()
    }

    /// Whether the last `patience` tests found no motion that tells the
    /// candidates that still matter apart, or the last `barren_patience`
    /// for each arm found no configuration that parts the tied best: they
    /// are indistinguishable by contact, within the contact margin.
    pub fn stuck(&self) -> bool {
        self.uninformative >= self.params.patience || self.barren >= self.barren_streak()
    }

    /// Barren tests in a row that end a run: `barren_patience` for each arm.
    fn barren_streak(&self) -> u32 {
        let arms = self.factors.len().max(1) as u32;
        self.params.barren_patience.saturating_mul(arms)
    }

    /// Candidates still scored, over all arms.
    pub fn live(&self) -> usize {
        self.factors
            .iter()
            .map(|f| f.size - f.dropped - f.unscored)
            .sum()
    }

    fn weight(&self, level: u8) -> f32 {
        self.weights.get(usize::from(level)).copied().unwrap_or(0.0)
    }

    /// How many of one arm's live candidates are its best (level 0).
    fn tied_best(&self, factor: &Factor) -> usize {
        self.levels(factor).filter(|&(_, level)| level == 0).count()
    }

    /// Levels (mismatches behind the best) of the live candidates of one
    /// arm, by candidate index.
    fn levels(&self, factor: &Factor) -> impl Iterator<Item = (usize, u8)> + '_ {
        let scores = self
            .scores
            .as_slice()
            .get(factor.offset..factor.offset + factor.size)
            .unwrap_or_default();
        let best = factor.best;
        scores
            .iter()
            .enumerate()
            .filter(|(_, s)| **s < UNSCORED)
            .map(move |(i, &s)| (i, s.saturating_sub(best)))
    }

    /// The posterior of arm `arm`'s best candidate.
    pub fn arm_posterior(&self, arm: usize) -> f32 {
        let Some(factor) = self.factors.get(arm) else {
            return 0.0;
        };
        let live: f32 = self.levels(factor).map(|(_, d)| self.weight(d)).sum();
        let dropped = factor.dropped as f32 * self.weight(self.margin);
        1.0 / (live + dropped).max(1.0)
    }

    fn arm_identified(&self, arm: usize) -> bool {
        self.arm_likely(arm)
            && self
                .factors
                .get(arm)
                .is_some_and(|f| !f.sampled || f.confirmed >= SAMPLED_CONFIRMATIONS)
    }

    /// Whether arm `arm`'s best is identified among the candidates scored
    /// (a sampled arm: and closed); a sampled arm is then confirmed
    /// ([`SAMPLED_CONFIRMATIONS`]).
    fn arm_likely(&self, arm: usize) -> bool {
        let arms = self.factors.len().max(1) as f32;
        let closed = self
            .factors
            .get(arm)
            .is_some_and(|f| !f.sampled || f.closed);
        closed && self.arm_posterior(arm) >= 1.0 - (1.0 - self.params.confidence) / arms
    }

    /// Whether arm `arm` is sampled, likely and not yet confirmed: its
    /// tests are chosen against uniform draws of the arm.
    fn confirming(&self, arm: usize) -> bool {
        T::KEEPS_HISTORY
            && self
                .factors
                .get(arm)
                .is_some_and(|f| f.sampled && f.confirmed < SAMPLED_CONFIRMATIONS)
            && self.arm_likely(arm)
    }

    /// Whether every arm is identified: the confident rule.
    pub fn confident(&self) -> bool {
        (0..self.factors.len()).all(|a| self.arm_identified(a))
    }

    /// Mismatches of candidate `index` of arm `arm` (`None` once dropped),
    /// and of that arm's best.
    pub fn mismatches(&self, arm: usize, index: usize) -> Option<(u8, u8)> {
        let factor = self.factors.get(arm)?;
        let score = *self.scores.as_slice().get(factor.offset + index)?;
        (score < UNSCORED).then_some((score, factor.best))
    }

    /// Mismatches of the identified model, over all arms.
    pub fn best_mismatches(&self) -> u32 {
        self.factors.iter().map(|f| u32::from(f.best)).sum()
    }

    /// The posterior of the identified model (the product over arms).
    pub fn posterior(&self) -> f32 {
        (0..self.factors.len())
            .map(|a| self.arm_posterior(a))
            .product()
    }

    /// The models that differ from [`Exact::best`] in one arm's candidate
    /// and have as few mismatches: those the tests could not tell from it.
    pub fn tied<'s, S: ModelSpace>(&'s self, space: &'s S) -> impl Iterator<Item = Model> + 's {
        let best: Rank = self
            .factors
            .iter()
            .map(|f| f.best_index as Rank * f.weight)
            .sum();
        self.factors.iter().flat_map(move |factor| {
            let others = best - factor.best_index as Rank * factor.weight;
            self.levels(factor)
                .filter(move |&(i, d)| d == 0 && i != factor.best_index)
                .filter_map(move |(i, _)| space.unrank(others + i as Rank * factor.weight))
        })
    }

    /// Whether every arm's candidate in `model` has as few mismatches as
    /// the best of its arm: `model` is [`Exact::best`] or one the tests
    /// could not tell from it.
    pub fn ties_best<S: ModelSpace>(&self, space: &S, model: &Model) -> bool {
        let Some(rank) = space.rank(model) else {
            return false;
        };
        self.factors.iter().all(|factor| {
            let index = (rank / factor.weight.max(1)) % factor.size.max(1) as Rank;
            self.scores
                .as_slice()
                .get(factor.offset + index as usize)
                .is_some_and(|&s| s == factor.best)
        })
    }

    /// Whether models are tied with [`Exact::best`] ([`Exact::tied`]) and
    /// each differs from it only in the order of neighbouring modules that
    /// turn or slide about their own link axis and pass it on
    /// ([`crate::kinematics::Module::is_axial_about`]): such modules
    /// commute, so every tied model moves the rest of its arm alike, and
    /// they differ only in where those modules' links sit.
    pub fn ties_commute<S: ModelSpace>(&self, space: &S, robot: &Robot) -> bool {
        let Some(best) = self.best(space) else {
            return false;
        };
        let key = commuting_key(robot, &best);
        let mut tied = self.tied(space).peekable();
        tied.peek().is_some() && tied.all(|model| commuting_key(robot, &model) == key)
    }

    /// The model made of each arm's best candidate (ties: the lowest rank).
    pub fn best<S: ModelSpace>(&self, space: &S) -> Option<Model> {
        let rank = self
            .factors
            .iter()
            .map(|f| f.best_index as Rank * f.weight)
            .sum();
        space.unrank(rank)
    }

    /// The slots of arm `arm` in its candidate `index`.
    fn slice<S: ModelSpace>(
        space: &S,
        robot: &Robot,
        factor: &Factor,
        arm: usize,
        index: usize,
    ) -> Slice {
        let model = space.unrank(index as Rank * factor.weight);
        let range = robot.arms().get(arm).map_or(0..0, Arm::positions);
        model
            .as_ref()
            .and_then(|m| m.slots().get(range))
            .map(|s| s.iter().copied().collect())
            .unwrap_or_default()
    }

    /// The deepest level whose candidates still matter to the stop rule:
    /// a weight of at least a tenth of what the rule lets the rivals of
    /// one arm weigh together.
    fn deepest_relevant(&self) -> u8 {
        let arms = self.factors.len().max(1) as f32;
        let floor = (1.0 - self.params.confidence) / (10.0 * arms);
        (0..=self.margin)
            .take_while(|&d| self.weight(d) >= floor)
            .last()
            .unwrap_or(0)
    }

    /// Arm `arm`'s best at level 0, then `limit - 1` uniform draws of the
    /// arm (those that are not the best), scored or not, each as if as
    /// likely: the candidates a confirming test is chosen on
    /// ([`SAMPLED_CONFIRMATIONS`]).
    fn best_and_draws(
        &self,
        arm: usize,
        limit: usize,
        rng: &mut dyn Rng,
        out: &mut heapless::Vec<(usize, u8), MAX_SAMPLE>,
    ) {
        out.clear();
        let Some(factor) = self.factors.get(arm) else {
            return;
        };
        // `out` holds MAX_SAMPLE: never refused below that.
        let _ = out.push((factor.best_index, 0));
        for _ in 1..limit.min(MAX_SAMPLE) {
            let index = below(rng, factor.size.max(1));
            if index != factor.best_index {
                let _ = out.push((index, 0));
            }
        }
    }

    /// Up to `limit` of arm `arm`'s likeliest candidates, in index order,
    /// down to [`Exact::deepest_relevant`]: every candidate of the levels
    /// that fit whole, and a uniform draw from the first level that does
    /// not.
    fn likeliest(
        &self,
        arm: usize,
        limit: usize,
        rng: &mut dyn Rng,
        out: &mut heapless::Vec<(usize, u8), MAX_SAMPLE>,
    ) {
        out.clear();
        let Some(factor) = self.factors.get(arm) else {
            return;
        };
        let limit = limit.min(MAX_SAMPLE);
        let deepest = self.deepest_relevant();
        let mut per_level = [0usize; 33];
        for (_, d) in self.levels(factor).filter(|&(_, d)| d <= deepest) {
            if let Some(n) = per_level.get_mut(usize::from(d)) {
                *n += 1;
            }
        }
        let (mut whole, mut taken) = (0usize, 0usize);
        while let Some(&n) = per_level
            .get(whole)
            .filter(|_| whole <= usize::from(deepest))
        {
            if taken + n > limit {
                break;
            }
            taken += n;
            whole += 1;
        }
        let (mut wanted, mut left) = (limit - taken, per_level.get(whole).copied().unwrap_or(0));
        for (index, d) in self.levels(factor) {
            let d_usize = usize::from(d);
            let take = if d_usize < whole {
                true
            } else if d_usize == whole && d <= deepest && wanted > 0 {
                // Selection sampling: `wanted` of the `left` remaining.
                let pick = below(rng, left) < wanted;
                left = left.saturating_sub(1);
                if pick {
                    wanted -= 1;
                }
                pick
            } else {
                false
            };
            if take && out.push((index, d)).is_err() {
                break;
            }
        }
    }

    /// The likely candidates of every arm but `moving` into `drawn`: those
    /// of the likeliest whose weight is at least [`STILL_WEIGHT`] of their
    /// arm's best. Out of line: its sample is not added to the caller's
    /// frame.
    #[inline(never)]
    fn draw_still(&self, robot: &Robot, moving: usize, rng: &mut dyn Rng, drawn: &mut StillDraw) {
        drawn.clear();
        let mut sample = heapless::Vec::new();
        for (a, _) in robot.arms().iter().zip(&self.factors).enumerate() {
            if a == moving {
                continue;
            }
            self.likeliest(a, self.params.sample, rng, &mut sample);
            for &(index, level) in &sample {
                if self.weight(level) < STILL_WEIGHT {
                    continue;
                }
                let pick = StillPick {
                    index,
                    arm: a as u8,
                    level,
                };
                // MAX_SAMPLE for each arm but one: never refused.
                if drawn.push(pick).is_err() {
                    break;
                }
            }
        }
    }

    /// The candidates `drawn` held at `q`, into `still` (`None` when none
    /// is free of the world). Built in the caller's place, out of line: a
    /// [`Still`] is 11 KB.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn pose_still<S: ModelSpace>(
        &self,
        space: &S,
        robot: &Robot,
        world: &ScreenedWorld<'_>,
        q: &JointVector,
        drawn: &[StillPick],
        still: &mut Option<Still>,
    ) {
        *still = None;
        let motions = JointMotions::new(robot, q);
        let mut stack = ArmStack::new();
        let mut posing = None;
        let mut previous = Slice::new();
        for pick in drawn {
            let a = usize::from(pick.arm);
            let (Some(arm), Some(factor)) = (robot.arms().get(a), self.factors.get(a)) else {
                continue;
            };
            if posing != Some(a) {
                posing = Some(a);
                stack.reset(arm.mount);
                previous.clear();
            }
            let slots = Self::slice(space, robot, factor, a, pick.index);
            let shared = shared_prefix(&previous, &slots);
            previous = slots.clone();
            if stack.advance(robot, world, pick.arm, &slots, shared, &motions) {
                continue;
            }
            let still = still.get_or_insert_with(Still::new);
            let known = (pick.level == 0 && self.arm_identified(a))
                .then(|| self.contact_margin.get(a).copied().unwrap_or(0.0));
            if still
                .add(&stack.capsules, self.weight(pick.level), known)
                .is_err()
            {
                break;
            }
        }
    }

    /// Chooses the next test from `q0`; `step` is the joint-space length
    /// of a motion. Never inlined, like [`crate::select::select_test`], so
    /// that the identifier's stack is the larger of the two selections',
    /// not their sum.
    #[inline(never)]
    pub fn select<S: ModelSpace>(
        &mut self,
        space: &S,
        robot: &Robot,
        world: &World,
        q0: &JointVector,
        step: f32,
        rng: &mut dyn Rng,
    ) -> ExactTest {
        let screened = ScreenedWorld::new(world);
        let mut open: heapless::Vec<usize, MAX_ARMS> = (0..self.factors.len())
            .filter(|&a| !self.arm_identified(a))
            .collect();
        if open.is_empty() {
            open = (0..self.factors.len()).collect();
        }
        let mut best = ExactTest {
            target: *q0,
            arm: open.first().copied().unwrap_or(0) as u8,
            gain: -1.0,
            spacing: self.params.check_spacing,
        };
        // The still candidates the chosen test's turn drew, kept at the end
        // of that turn (observe poses them again; select does not read them).
        self.still.clear();
        // When no motion is informative: the escape below, so that the arm
        // gets somewhere new (a touch would bring it back). With its score
        // and its turn.
        let mut escape: Option<(f32, ExactTest, usize)> = None;
        let mut best_turn = 0;
        let mut sample = heapless::Vec::new();
        let mut slices = ArmSlices::new();
        let mut verdicts = [Verdict::Free; MAX_SAMPLE];
        let mut end_verdicts = [Verdict::Free; MAX_SAMPLE];
        let mut drawn = StillDraw::new();
        let mut still = None;
        // Not looked for when it could not end a run before `patience`.
        self.tie_may_part = self.barren_streak() >= self.params.patience;
        for (turn, &arm) in open.iter().enumerate() {
            let Some(factor) = self.factors.get(arm) else {
                continue;
            };
            if self.confirming(arm) {
                self.best_and_draws(arm, self.params.sample, rng, &mut sample);
            } else {
                self.likeliest(arm, self.params.sample, rng, &mut sample);
            }
            slices.clear();
            for &(index, _) in &sample {
                // `sample` and `slices` hold MAX_SAMPLE each: never refused.
                if slices
                    .push(&Self::slice(space, robot, factor, arm, index))
                    .is_err()
                {
                    break;
                }
            }
            self.draw_still(robot, arm, rng, &mut drawn);
            self.pose_still(space, robot, &screened, q0, &drawn, &mut still);
            let bounds = self.bounds(robot, arm);
            // This arm's share of the proposals, more of them when few
            // candidates are left to judge them on: `proposals · sample`
            // candidate paths in all.
            let budget = self.params.proposals * self.params.sample;
            let proposals =
                (budget / slices.len().max(1)).clamp(self.params.proposals, MAX_PROPOSALS);
            let share = proposals / open.len() + usize::from(turn < proposals % open.len());
            let focused = slices.len() <= FOCUS_CANDIDATES;
            for proposal in 0..share.max(1) {
                let verdicts = verdicts.get_mut(..slices.len()).unwrap_or_default();
                let aimed = focused && proposal % 2 == 1;
                let spacing = if aimed {
                    self.params.aimed_check_spacing
                } else {
                    self.params.check_spacing
                };
                let target = if aimed {
                    focused_goal(
                        &bounds,
                        &screened,
                        arm,
                        &slices,
                        q0,
                        still.as_ref(),
                        rng,
                        verdicts,
                    )
                } else {
                    propose(robot, arm, q0, step, rng)
                };
                predict_path(
                    &bounds,
                    &screened,
                    arm,
                    &slices,
                    q0,
                    &target,
                    spacing,
                    still.as_ref(),
                    Needs::All,
                    verdicts,
                );
                let (gain, touch, total) = self.information(&sample, verdicts);
                // Where the motion leaves the arm: a candidate whose links end
                // within the contact margin of something is uncertain for
                // every motion from there. Needed for an informative motion,
                // and for the escape until one is found.
                let mut clear = 0.0;
                if total > 0.0 && (gain > 0.0 || best.gain <= 0.0) {
                    let ends = end_verdicts.get_mut(..slices.len()).unwrap_or_default();
                    predict_path(
                        &bounds,
                        &screened,
                        arm,
                        &slices,
                        &target,
                        &target,
                        1.0,
                        still.as_ref(),
                        Needs::All,
                        ends,
                    );
                    let weight: f32 = sample
                        .iter()
                        .zip(ends.iter())
                        .filter(|(_, v)| **v == Verdict::Free)
                        .map(|(&(_, level), _)| self.weight(level))
                        .sum();
                    clear = weight / total;
                }
                let gain = gain * (0.5 + 0.5 * clear);
                // Until a motion is informative: the escape, ranked by the
                // share of candidates that predict the path free of contact
                // plus the share that predict its end clear of every margin.
                if gain <= 0.0 && best.gain <= 0.0 && total > 0.0 {
                    let score = (total - touch) / total + clear;
                    if score > escape.as_ref().map_or(0.0, |e| e.0) {
                        let test = ExactTest {
                            target,
                            arm: arm as u8,
                            gain: 0.0,
                            spacing,
                        };
                        escape = Some((score, test, turn));
                    }
                }
                if gain > best.gain {
                    best = ExactTest {
                        target,
                        arm: arm as u8,
                        gain,
                        spacing,
                    };
                    best_turn = turn;
                }
            }
            // Whether this arm's best is a tie that no configuration parts
            // (the slices and the posed still arms are scratch from here on).
            if !self.tie_may_part {
                self.tie_may_part = !self.tie_may_be_barren(factor, &sample, budget)
                    || self.tie_parts(
                        space,
                        &bounds,
                        &screened,
                        factor,
                        arm,
                        &sample,
                        q0,
                        rng,
                        budget,
                        &mut slices,
                        &mut verdicts,
                        &mut still,
                    );
            }
            // The test chosen so far is this turn's, or one whose still
            // candidates are kept already.
            let chosen_turn = match escape {
                Some((_, _, escape_turn)) if best.gain <= 0.0 => escape_turn,
                _ => best_turn,
            };
            if chosen_turn == turn {
                // As long as `drawn`: never refused.
                self.still.clear();
                if self.still.extend_from_slice(&drawn).is_err() {
                    self.still.clear();
                }
            }
        }
        if best.gain <= 0.0 {
            let mut scratch = Scratch {
                sample: &mut sample,
                slices: &mut slices,
                verdicts: &mut verdicts,
                drawn: &mut drawn,
                still: &mut still,
            };
            if let Some(test) =
                self.reposition(space, robot, &screened, q0, step, &open, rng, &mut scratch)
            {
                return test;
            }
            if let Some((_, test, _)) = escape {
                return test;
            }
        }
        best.gain = best.gain.max(0.0);
        best
    }

    /// Whether arm `factor`'s best is a tie that [`Exact::tie_parts`] may
    /// call barren: of two or more, all of them in `sample`, among at most
    /// [`FOCUS_CANDIDATES`] candidates judged or the only ones judged (a tie
    /// beside candidates still being told apart may part along a path where
    /// no single configuration drawn does), and few enough to be posed at
    /// [`MIN_BARREN_DRAWS`] configurations within `poses`.
    fn tie_may_be_barren(&self, factor: &Factor, sample: &[(usize, u8)], poses: usize) -> bool {
        let tied = sample.iter().filter(|&&(_, level)| level == 0).count();
        tied >= 2
            && (sample.len() <= FOCUS_CANDIDATES || tied == sample.len())
            && tied.saturating_mul(MIN_BARREN_DRAWS) <= poses
            && tied == self.tied_best(factor)
    }

    /// Whether any of up to [`BARREN_DRAWS`] uniform configurations of the
    /// robot parts two of arm `arm`'s tied best in `sample` (level 0): one
    /// surely touches there and another is surely free, the other arms held
    /// there in their best models. Stops at the first that does; poses only
    /// the tied, in `slices`, at most `poses` slices in all (one for each
    /// candidate path the selection judges: a point of each path); the
    /// other arms into `held`.
    #[allow(clippy::too_many_arguments)]
    fn tie_parts<S: ModelSpace>(
        &self,
        space: &S,
        bounds: &Bounds,
        world: &ScreenedWorld<'_>,
        factor: &Factor,
        arm: usize,
        sample: &[(usize, u8)],
        q0: &JointVector,
        rng: &mut dyn Rng,
        poses: usize,
        slices: &mut ArmSlices,
        verdicts: &mut [Verdict],
        held: &mut Option<Still>,
    ) -> bool {
        slices.clear();
        for &(index, _) in sample.iter().filter(|&&(_, level)| level == 0) {
            if slices
                .push(&Self::slice(space, bounds.robot, factor, arm, index))
                .is_err()
            {
                return true;
            }
        }
        let others: heapless::Vec<StillPick, MAX_ARMS> = (self.factors.iter().enumerate())
            .filter(|&(a, _)| a != arm)
            .map(|(a, other)| StillPick {
                index: other.best_index,
                arm: a as u8,
                level: 0,
            })
            .collect();
        let verdicts = verdicts.get_mut(..slices.len()).unwrap_or_default();
        let draws = (poses / slices.len().max(1)).min(BARREN_DRAWS);
        (0..draws).any(|_| {
            let mut q = *q0;
            within_limits(rng, bounds.robot, 0..bounds.robot.module_count(), &mut q);
            self.pose_still(space, bounds.robot, world, &q, &others, held);
            disagree_at(bounds, world, arm, slices, &q, held.as_ref(), verdicts)
        })
    }

    /// The expected information of a motion about the candidates `sample`
    /// whose verdicts are `verdicts`, discounted by the weight of the
    /// uncertain ones; with the weight that predicts a touch, and the
    /// weight of them all.
    fn information(&self, sample: &[(usize, u8)], verdicts: &[Verdict]) -> (f32, f32, f32) {
        let epsilon = self.params.flip_probability;
        let (mut touch, mut decided, mut uncertain) = (0.0f32, 0.0f32, 0.0f32);
        for (&(_, level), verdict) in sample.iter().zip(verdicts.iter()) {
            let w = self.weight(level);
            match verdict {
                Verdict::Touches => {
                    touch += w;
                    decided += w;
                }
                Verdict::Free => decided += w,
                Verdict::Uncertain => uncertain += w,
            }
        }
        let total = decided + uncertain;
        let gain = if decided > 0.0 {
            let p = touch / decided;
            let observed = p * (1.0 - epsilon) + (1.0 - p) * epsilon;
            (entropy(observed) - entropy(epsilon)).max(0.0) * decided / total
        } else {
            0.0
        };
        (gain, touch, total)
    }

    /// When no motion of the arms not yet identified is informative: a
    /// motion of an identified arm, free of contact by its model and clear
    /// of the others' likely candidates, to where it is an obstacle that
    /// tells them apart: of up to [`REPOSITIONS`] such motions, the one
    /// after which the best of up to [`LOOKAHEAD`] motions of an open arm
    /// is the most informative. They judge at most four tests' worth of
    /// candidate paths (`4 · proposals · sample`): fewer motions when more
    /// candidates are left. `None` when there is none, or no identified
    /// arm.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn reposition<S: ModelSpace>(
        &mut self,
        space: &S,
        robot: &Robot,
        screened: &ScreenedWorld<'_>,
        q0: &JointVector,
        step: f32,
        open: &[usize],
        rng: &mut dyn Rng,
        scratch: &mut Scratch<'_>,
    ) -> Option<ExactTest> {
        let mut chosen: Option<(f32, ExactTest)> = None;
        let deepest = self.deepest_relevant();
        let judged: usize = open
            .iter()
            .filter_map(|&arm| self.factors.get(arm))
            .map(|factor| {
                let likely = self.levels(factor).filter(|&(_, d)| d <= deepest).count();
                likely.min(self.params.sample).min(MAX_SAMPLE)
            })
            .sum();
        let budget = 4 * self.params.proposals * self.params.sample;
        let lookahead = (budget / (REPOSITIONS * judged).max(1)).clamp(2, LOOKAHEAD);
        let repositions = (budget / (lookahead * judged).max(1)).clamp(1, REPOSITIONS);
        for mover in (0..self.factors.len()).filter(|a| !open.contains(a)) {
            let factor = *self.factors.get(mover)?;
            for _ in 0..repositions {
                let target = propose(robot, mover, q0, step, rng);
                // The identified model's path: free of the world, itself and
                // the other arms' likely candidates.
                scratch.slices.clear();
                if scratch
                    .slices
                    .push(&Self::slice(
                        space,
                        robot,
                        &factor,
                        mover,
                        factor.best_index,
                    ))
                    .is_err()
                {
                    return None;
                }
                self.draw_still(robot, mover, rng, scratch.drawn);
                self.pose_still(space, robot, screened, q0, scratch.drawn, scratch.still);
                let verdict = scratch.verdicts.get_mut(..1).unwrap_or_default();
                predict_path(
                    &self.bounds(robot, mover),
                    screened,
                    mover,
                    scratch.slices,
                    q0,
                    &target,
                    self.params.check_spacing,
                    scratch.still.as_ref(),
                    Needs::All,
                    verdict,
                );
                if verdict.first() != Some(&Verdict::Free) {
                    continue;
                }
                let mut next = 0.0f32;
                for &arm in open {
                    let Some(open_factor) = self.factors.get(arm).copied() else {
                        continue;
                    };
                    self.likeliest(arm, self.params.sample, rng, scratch.sample);
                    scratch.slices.clear();
                    for &(index, _) in scratch.sample.iter() {
                        if scratch
                            .slices
                            .push(&Self::slice(space, robot, &open_factor, arm, index))
                            .is_err()
                        {
                            break;
                        }
                    }
                    self.draw_still(robot, arm, rng, scratch.drawn);
                    self.pose_still(
                        space,
                        robot,
                        screened,
                        &target,
                        scratch.drawn,
                        scratch.still,
                    );
                    let bounds = self.bounds(robot, arm);
                    let verdicts = scratch
                        .verdicts
                        .get_mut(..scratch.slices.len())
                        .unwrap_or_default();
                    for proposal in 0..lookahead {
                        let goal = if proposal % 2 == 1 {
                            focused_goal(
                                &bounds,
                                screened,
                                arm,
                                scratch.slices,
                                &target,
                                scratch.still.as_ref(),
                                rng,
                                verdicts,
                            )
                        } else {
                            propose(robot, arm, &target, step, rng)
                        };
                        predict_path(
                            &bounds,
                            screened,
                            arm,
                            scratch.slices,
                            &target,
                            &goal,
                            self.params.check_spacing,
                            scratch.still.as_ref(),
                            Needs::All,
                            verdicts,
                        );
                        next = next.max(self.information(scratch.sample, verdicts).0);
                    }
                }
                if next > chosen.as_ref().map_or(0.0, |c| c.0) {
                    let test = ExactTest {
                        target,
                        arm: mover as u8,
                        gain: 0.0,
                        spacing: self.params.check_spacing,
                    };
                    chosen = Some((next, test));
                }
            }
        }
        let (_, test) = chosen?;
        // The still candidates the motion is judged against when observed.
        self.draw_still(robot, usize::from(test.arm), rng, scratch.drawn);
        self.still.clear();
        if self.still.extend_from_slice(scratch.drawn).is_err() {
            self.still.clear();
        }
        Some(test)
    }

    /// Scores the moving arm's live candidates on the test `test` made from
    /// `q0`, whose contact flag was `collided`; when the arm is sampled,
    /// then more of its candidates on every test so far.
    #[allow(clippy::too_many_arguments)]
    pub fn observe<S: ModelSpace>(
        &mut self,
        space: &S,
        robot: &Robot,
        world: &World,
        q0: &JointVector,
        test: &ExactTest,
        collided: bool,
        rng: &mut dyn Rng,
    ) {
        let arm = usize::from(test.arm);
        let Some(factor) = self.factors.get(arm).copied() else {
            self.uninformative = self.uninformative.saturating_add(1);
            self.barren = 0;
            return;
        };
        let tied_before = self.tied_best(&factor);
        // Whether this test was chosen to confirm the arm's best.
        let confirming = self.confirming(arm);
        let screened = ScreenedWorld::new(world);
        let bounds = self.bounds(robot, arm);
        let mut chunk: heapless::Vec<usize, MAX_SAMPLE> = heapless::Vec::new();
        let mut slices = ArmSlices::new();
        let mut verdicts = [Verdict::Free; MAX_SAMPLE];
        let mut still = None;
        self.pose_still(space, robot, &screened, q0, &self.still, &mut still);
        let mut next = 0;
        while next < factor.size {
            chunk.clear();
            slices.clear();
            while next < factor.size && !chunk.is_full() {
                let live = self
                    .scores
                    .as_slice()
                    .get(factor.offset + next)
                    .is_some_and(|&s| s < UNSCORED);
                // `chunk` is not full and `slices` is as long: never refused.
                if live
                    && (chunk.push(next).is_err()
                        || slices
                            .push(&Self::slice(space, robot, &factor, arm, next))
                            .is_err())
                {
                    break;
                }
                next += 1;
            }
            let verdicts = verdicts.get_mut(..slices.len()).unwrap_or_default();
            predict_path(
                &bounds,
                &screened,
                arm,
                &slices,
                q0,
                &test.target,
                test.spacing,
                still.as_ref(),
                Needs::for_flag(collided),
                verdicts,
            );
            for (&index, verdict) in chunk.iter().zip(verdicts.iter()) {
                if let Some(score) = self.scores.as_mut_slice().get_mut(factor.offset + index)
                    && verdict.contradicts(collided)
                {
                    *score = score.saturating_add(1).min(MOST_MISMATCHES);
                }
            }
        }
        self.rescore(arm);
        // A test counts as informative when it was expected to be and, if
        // the arm's best was tied, the tie changed: tests that only tell
        // unlikely candidates apart cannot end a tie of twins.
        let tie_changed = tied_before <= 1
            || self
                .factors
                .get(arm)
                .is_some_and(|f| self.tied_best(f) != tied_before);
        let informative = test.gain > 0.0 && tie_changed;
        self.uninformative = if informative {
            0
        } else {
            self.uninformative.saturating_add(1)
        };
        self.barren = if informative || self.tie_may_part {
            0
        } else {
            self.barren.saturating_add(1)
        };
        // Until the next selection says otherwise.
        self.tie_may_part = true;
        if T::KEEPS_HISTORY && factor.sampled {
            let recorded = Recorded {
                q0: *q0,
                target: test.target,
                arm: test.arm,
                collided,
                spacing: test.spacing,
            };
            // A store that keeps history is the condition of sampling.
            if self.scores.record(recorded) {
                self.explore(space, robot, &screened, arm, rng);
            }
            // Confirmed once more if the same best, with no more
            // mismatches, is still likely and closed; else from zero.
            let likely = self.arm_likely(arm);
            if let Some(after) = self.factors.get_mut(arm) {
                let survived = confirming
                    && likely
                    && after.best_index == factor.best_index
                    && after.best == factor.best;
                after.confirmed = if survived {
                    after.confirmed.saturating_add(1)
                } else {
                    0
                };
            }
        }
    }

    fn bounds<'r>(&self, robot: &'r Robot, arm: usize) -> Bounds<'r> {
        Bounds {
            robot,
            margin: self.contact_margin.get(arm).copied().unwrap_or(0.0),
        }
    }

    /// Finds arm `arm`'s best again, drops the candidates too far behind,
    /// and counts those dropped and those not scored yet.
    fn rescore(&mut self, arm: usize) {
        let margin = self.margin;
        let Some(factor) = self.factors.get_mut(arm) else {
            return;
        };
        let Some(scores) = self
            .scores
            .as_mut_slice()
            .get_mut(factor.offset..factor.offset + factor.size)
        else {
            return;
        };
        let (mut best, mut best_index) = (UNSCORED, 0);
        for (i, &s) in scores.iter().enumerate() {
            if s < best {
                (best, best_index) = (s, i);
            }
        }
        let (mut dropped, mut unscored) = (0, 0);
        for s in scores.iter_mut() {
            if *s < UNSCORED && s.saturating_sub(best) > margin {
                *s = DROPPED;
            }
            dropped += usize::from(*s == DROPPED);
            unscored += usize::from(*s == UNSCORED);
        }
        factor.best = best;
        factor.best_index = best_index;
        factor.dropped = dropped;
        factor.unscored = unscored;
    }
}

/// `model` with each run of neighbouring axial slots of an arm (see
/// [`Exact::ties_commute`]) in module order: the same for two models that
/// differ only in the order of such neighbours.
fn commuting_key(robot: &Robot, model: &Model) -> Model {
    let mut key = *model;
    let axial = |slot: &Slot| {
        robot
            .module(usize::from(slot.module))
            .is_some_and(|m| m.is_axial_about(slot.axis))
    };
    for arm in robot.arms() {
        let Some(slots) = key.slots_mut().get_mut(arm.positions()) else {
            continue;
        };
        // Runs of axial slots; every other slot is a run of its own.
        for run in slots.chunk_by_mut(|a, b| axial(a) && axial(b)) {
            run.sort_unstable();
        }
    }
    key
}

fn shared_prefix(a: &[Slot], b: &[Slot]) -> usize {
    a.iter().zip(b).take_while(|(x, y)| x == y).count()
}

/// A configuration of arm `arm` at which two of the few `slices` left
/// disagree (with the world, or with the `still` arms' identified models):
/// the first of [`FOCUS_DRAWS`] uniform draws where one surely touches and
/// another is surely free, else the last draw. The motion to it is judged
/// like any other.
#[allow(clippy::too_many_arguments)]
fn focused_goal(
    bounds: &Bounds,
    world: &ScreenedWorld<'_>,
    arm: usize,
    slices: &ArmSlices,
    q0: &JointVector,
    still: Option<&Still>,
    rng: &mut dyn Rng,
    verdicts: &mut [Verdict],
) -> JointVector {
    let mut goal = *q0;
    for _ in 0..FOCUS_DRAWS {
        goal = random_goal(bounds.robot, arm, q0, rng);
        if disagree_at(bounds, world, arm, slices, &goal, still, verdicts) {
            break;
        }
    }
    goal
}

/// Whether two of `slices` disagree at `q` (one surely touches, another
/// is surely free); their verdicts in `verdicts`.
fn disagree_at(
    bounds: &Bounds,
    world: &ScreenedWorld<'_>,
    arm: usize,
    slices: &ArmSlices,
    q: &JointVector,
    still: Option<&Still>,
    verdicts: &mut [Verdict],
) -> bool {
    predict_path(
        bounds,
        world,
        arm,
        slices,
        q,
        q,
        1.0,
        still,
        Needs::All,
        verdicts,
    );
    verdicts.contains(&Verdict::Touches) && verdicts.contains(&Verdict::Free)
}

/// `q0` with arm `arm`'s joints drawn uniformly within their limits.
fn random_goal(robot: &Robot, arm: usize, q0: &JointVector, rng: &mut dyn Rng) -> JointVector {
    let mut goal = *q0;
    let joints = robot.arms().get(arm).map_or(0..0, Arm::positions);
    within_limits(rng, robot, joints, &mut goal);
    goal
}

/// A motion of arm `arm`'s joints alone, along the line from `q0` towards a
/// uniform point within their limits: at least `step` long (or all the way),
/// and anywhere up to the whole way, so that long sweeps reach what short
/// steps do not.
fn propose(
    robot: &Robot,
    arm: usize,
    q0: &JointVector,
    step: f32,
    rng: &mut dyn Rng,
) -> JointVector {
    let goal = random_goal(robot, arm, q0, rng);
    let distance = q0.distance(&goal);
    let shortest = if distance > step {
        step / distance
    } else {
        1.0
    };
    let t = uniform(rng, shortest, 1.0);
    robot.clamp(&q0.lerp(&goal, t))
}

/// The robot as a prediction of arm `arm` sees it: capsules grown, and
/// shrunk, by the arm's contact margin as they are posed.
struct Bounds<'r> {
    robot: &'r Robot,
    margin: f32,
}

/// The verdict of each slice of arm `arm` along the straight path from
/// `q0` to `target`, checked at points at most `spacing` apart in every
/// joint (the end point first, then coarse to fine): `Touches` when the
/// shrunk capsules touch, `Free` when the grown ones neither touch nor come
/// within `still` (the reach of the other arms), `Uncertain` otherwise; with
/// [`Needs::FreeOrNot`], `Free` or `Uncertain`.
#[allow(clippy::too_many_arguments)]
fn predict_path(
    bounds: &Bounds,
    world: &ScreenedWorld<'_>,
    arm: usize,
    slices: &ArmSlices,
    q0: &JointVector,
    target: &JointVector,
    spacing: f32,
    still: Option<&Still>,
    needs: Needs,
    out: &mut [Verdict],
) {
    let largest = q0
        .as_slice()
        .iter()
        .zip(target.as_slice())
        .map(|(a, b)| libm::fabsf(a - b))
        .fold(0.0f32, f32::max);
    // At points `spacing` apart in every joint, each capsule grown by how
    // far it may move between them: the slices clear there are free. Those
    // that touch at a point are checked again around it, at points close
    // enough that no link moves more between them than the margin the
    // spacing gives the arm's farthest link (half its reach times half the
    // spacing).
    let points = (libm::ceilf(largest / spacing) as usize).clamp(1, MAX_CHECKS);
    let path = Path {
        robot: bounds.robot,
        world,
        arm,
        slices,
        joints: slices.joints(bounds.robot, arm),
        q0,
        target,
        points,
        fine_move: 0.25 * bounds.robot.arm_reach(arm) * spacing,
    };
    let mut grown = [Contact::Clear; MAX_SAMPLE];
    let grown = grown.get_mut(..slices.len()).unwrap_or_default();
    path.sweep(bounds.margin, Near(still), grown);
    let mut shrunk = [Contact::Skip; MAX_SAMPLE];
    let shrunk = shrunk.get_mut(..slices.len()).unwrap_or_default();
    // Shrunk, the slices that touch grown, and those near a still arm's
    // identified model: touching it counts as touching the world.
    let known = still.filter(|s| s.each.iter().any(|c| c.known));
    for (s, g) in shrunk.iter_mut().zip(grown.iter()) {
        let sweep = needs == Needs::All
            && (*g == Contact::Touches || (*g == Contact::Near && known.is_some()));
        *s = if sweep { Contact::Clear } else { Contact::Skip };
    }
    if shrunk.contains(&Contact::Clear) {
        path.sweep(-bounds.margin, Known(known), shrunk);
    }
    for ((verdict, g), s) in out.iter_mut().zip(grown.iter()).zip(shrunk.iter()) {
        *verdict = match (g, s) {
            (_, Contact::Touches) => Verdict::Touches,
            (Contact::Clear, _) => Verdict::Free,
            _ => Verdict::Uncertain,
        };
    }
}

/// Which verdicts a caller of [`predict_path`] needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Needs {
    /// `Free`, `Touches` and `Uncertain`.
    All,
    /// Only whether a verdict is `Free` (what a contact contradicts): the
    /// sweep with shrunk capsules, which tells `Touches` from `Uncertain`,
    /// is not made, and every verdict but `Free` is `Uncertain`.
    FreeOrNot,
}

impl Needs {
    /// What scoring against the contact flag `collided` needs: a contact
    /// contradicts only `Free`.
    fn for_flag(collided: bool) -> Self {
        if collided {
            Needs::FreeOrNot
        } else {
            Needs::All
        }
    }
}

/// How a sweep treats the still arms: capsules near their likely
/// candidates are `Near`, or capsules that touch their identified models
/// touch.
#[derive(Clone, Copy)]
enum StillUse<'s> {
    Near(Option<&'s Still>),
    Known(Option<&'s Still>),
}
use StillUse::{Known, Near};

/// What one sweep along a path found for a slice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Contact {
    /// Not swept.
    Skip,
    Clear,
    Touches,
    /// Free, but within reach of another arm.
    Near,
    /// Touches grown at the point being checked: checked again around it,
    /// then `Touches`, or `Near` (`near`) or `Clear` again.
    Rechecking {
        near: bool,
    },
}

/// The points `1..=points` of a path, each once: the end point first, then
/// the middle, the quarters and so on. A verdict is the same in any order,
/// but a contact inside the path is met after a few points, not after
/// walking back to it.
fn coarse_to_fine(points: usize) -> impl Iterator<Item = usize> {
    let top = points.next_power_of_two();
    let levels = core::iter::successors(Some(top), |&step| (step > 1).then_some(step / 2));
    core::iter::once(points).chain(levels.flat_map(move |step| {
        // The odd multiples of `step`: each point is one power of two
        // times an odd number, so it comes at exactly one level.
        (step..=points)
            .step_by(2 * step)
            .filter(move |&k| k != points)
    }))
}

struct Path<'a, 'w> {
    robot: &'a Robot,
    world: &'a ScreenedWorld<'w>,
    arm: usize,
    slices: &'a ArmSlices,
    /// The joints the slices move (a bit each): the only motions computed.
    joints: u32,
    q0: &'a JointVector,
    target: &'a JointVector,
    points: usize,
    /// How far a link may move between the points of a check again.
    fine_move: f32,
}

impl Path<'_, '_> {
    /// Sweeps the slices not marked `Skip` with the robot's capsules grown
    /// by `margin` (shrunk when negative), graded along the arm (see
    /// [`GradedMargin`]). Grown, by how far they may move between checked
    /// points and by the encoders' error: a slice that touches at a point
    /// is checked again at points around it, close enough that no link
    /// moves more than `fine_move` between them, and touches if it does
    /// there. Shrunk, by the encoders' error alone, as a contact at a
    /// checked point is sure but for that. A slice that touches is not
    /// posed at the later points.
    #[inline(never)]
    fn sweep(&self, margin: f32, still: StillUse<'_>, found: &mut [Contact]) {
        let Some(mount) = self.robot.arms().get(self.arm).map(|a| a.mount) else {
            return;
        };
        let grown = margin > 0.0;
        let coarse = GradedMargin {
            margin,
            half_steps: self.half_steps(grown, 1),
        };
        let mut stack = ArmStack::with_graded_margin(coarse);
        let points = self.points as f32;
        // Grown, the start too: the half step after it is checked from it.
        let start = grown.then_some(0);
        for k in coarse_to_fine(self.points).chain(start) {
            // Slices are only ever marked as touching: once none is left to
            // pose, none is at the later points.
            if found
                .iter()
                .all(|c| matches!(c, Contact::Skip | Contact::Touches))
            {
                break;
            }
            let at = k as f32;
            let pass = Pass::At { recheck: grown };
            self.pose(&mut stack, mount, at / points, found, pass, still);
            if !found
                .iter()
                .any(|c| matches!(c, Contact::Rechecking { .. }))
            {
                continue;
            }
            // Around the point, from halfway to the one before to halfway
            // to the one after (within the path), at `fine` points each
            // covering its share.
            let ratio = libm::ceilf(stack.largest_move / self.fine_move.max(f32::MIN_POSITIVE));
            let ratio = (ratio as usize).clamp(1, (MAX_CHECKS / self.points).max(1));
            let from = (at - 0.5).max(0.0);
            let width = (at + 0.5).min(points) - from;
            let fine = libm::ceilf(ratio as f32 * width).max(1.0) as usize;
            if ratio > 1 {
                stack.regrade(GradedMargin {
                    margin,
                    half_steps: self.half_steps(true, ratio),
                });
                for i in 0..fine {
                    if !found
                        .iter()
                        .any(|c| matches!(c, Contact::Rechecking { .. }))
                    {
                        break;
                    }
                    let t = (from + (i as f32 + 0.5) * width / fine as f32) / points;
                    self.pose(&mut stack, mount, t, found, Pass::Around, still);
                }
                stack.regrade(coarse);
            }
            for contact in found.iter_mut() {
                if let Contact::Rechecking { near } = *contact {
                    *contact = match (ratio > 1, near) {
                        (false, _) => Contact::Touches,
                        (true, true) => Contact::Near,
                        (true, false) => Contact::Clear,
                    };
                }
            }
        }
    }

    /// Each joint's half step between `ratio` times the path's points, or
    /// none when the capsules are not grown.
    fn half_steps(&self, grown: bool, ratio: usize) -> [f32; MAX_MODULES] {
        let mut half_steps = [0.0f32; MAX_MODULES];
        if grown {
            let points = (self.points * ratio) as f32;
            for ((half, a), b) in half_steps
                .iter_mut()
                .zip(self.q0.as_slice())
                .zip(self.target.as_slice())
            {
                *half = 0.5 * libm::fabsf(b - a) / points;
            }
        }
        half_steps
    }

    /// Poses the slices `pass` takes at `t` of the path (0: the start, 1:
    /// the end) and marks what they meet.
    fn pose(
        &self,
        stack: &mut ArmStack,
        mount: Pose,
        t: f32,
        found: &mut [Contact],
        pass: Pass,
        still: StillUse<'_>,
    ) {
        let q = self.q0.lerp(self.target, t);
        let motions = JointMotions::of_joints(self.robot, &q, self.joints);
        stack.reset(mount);
        let mut previous = Slice::new();
        for (index, contact) in found.iter_mut().enumerate() {
            let posed = match pass {
                Pass::At { .. } => matches!(contact, Contact::Clear | Contact::Near),
                Pass::Around => matches!(contact, Contact::Rechecking { .. }),
            };
            if !posed {
                continue;
            }
            let Some(slots) = self.slices.get(index) else {
                break;
            };
            let shared = shared_prefix(&previous, &slots);
            let touches = stack.advance(
                self.robot,
                self.world,
                self.arm as u8,
                &slots,
                shared,
                &motions,
            );
            previous = slots;
            let capsules = &stack.capsules;
            let growth = |c: &PosedCapsule| stack.world_growth(usize::from(c.position));
            *contact = match (pass, still) {
                (Pass::At { recheck: true }, _) if touches => Contact::Rechecking {
                    near: *contact == Contact::Near,
                },
                _ if touches => Contact::Touches,
                (Pass::At { .. }, Known(Some(still))) if still.touches_known(capsules) => {
                    Contact::Touches
                }
                (Pass::At { .. }, Near(Some(still)))
                    if *contact != Contact::Near && still.near(capsules, growth) =>
                {
                    Contact::Near
                }
                (Pass::Around, Near(Some(still)))
                    if *contact == (Contact::Rechecking { near: false })
                        && still.near(capsules, growth) =>
                {
                    Contact::Rechecking { near: true }
                }
                _ => *contact,
            };
        }
    }
}

/// Which slices a pose at one point of a path takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pass {
    /// At a checked point, those not found touching yet: one that touches
    /// is `Rechecking` when `recheck`, else `Touches`.
    At { recheck: bool },
    /// Around it, those `Rechecking`: one that touches there `Touches`.
    Around,
}

#[cfg(test)]
mod tests;
