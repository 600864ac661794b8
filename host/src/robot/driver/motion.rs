//! A move: the straight joint-space line from the readings to the goal at
//! the joints' speeds; at a contact, one hold tick, the line back to the
//! move's start, and holding there until every flag has cleared; settling
//! on the goal within the tolerance.

use super::{Driver, DriverError, Event, MoveReport, Phase};
use bodyschema_core::wire;
use std::time::Instant;

#[derive(Debug, Clone)]
pub(super) enum Stage {
    Forward {
        from: Vec<i32>,
        to: Vec<i32>,
        periods: u32,
        k: u32,
    },
    Stop,
    Back {
        from: Vec<i32>,
        periods: u32,
        k: u32,
    },
    Settle {
        goal: Vec<i32>,
        after_contact: bool,
        count: u32,
    },
}

#[derive(Debug, Clone)]
pub(super) struct Motion {
    pub(super) stage: Stage,
    pub(super) start: Vec<i32>,
    /// The readings of the latest tick.
    pub(super) last: Vec<i32>,
    pub(super) started: Instant,
    pub(super) travelled: f64,
    pub(super) periods: u32,
    pub(super) collided: bool,
}

impl Driver {
    /// Control periods the line from `from` to `to` takes at the joints'
    /// speeds.
    pub(super) fn line_periods(&self, from: &[i32], to: &[i32]) -> u32 {
        let periods = from
            .iter()
            .zip(to)
            .zip(&self.cfg.modules)
            .map(|((&a, &b), m)| {
                let distance = (f64::from(b) - f64::from(a)).abs();
                let per_period = m.speed * self.cfg.period * wire::POSITION_SCALE;
                distance / per_period
            })
            .fold(0.0f64, f64::max);
        periods.ceil().clamp(1.0, f64::from(u32::MAX)) as u32
    }

    pub(super) fn start_motion(&mut self, now: Instant, goal: Vec<i32>) {
        let from = self.readings();
        let periods = self.line_periods(&from, &goal);
        let first = line_point(&from, &goal, 1, periods);
        self.queued = Some((first, now));
        self.phase = Phase::Moving(Box::new(Motion {
            stage: Stage::Forward {
                from: from.clone(),
                to: goal,
                periods,
                k: 1,
            },
            last: from.clone(),
            start: from,
            started: now,
            travelled: 0.0,
            periods: 0,
            collided: false,
        }));
    }

    pub(super) fn advance(
        &mut self,
        now: Instant,
        mut motion: Box<Motion>,
        moving_at: Instant,
        holding_at: Instant,
    ) {
        let collision = self.any_collision();
        let readings = self.readings();
        let next = match &mut motion.stage {
            Stage::Forward {
                from,
                to,
                periods,
                k,
            } => {
                if collision {
                    motion.collided = true;
                    motion.stage = Stage::Stop;
                    readings.clone()
                } else if *k < *periods {
                    *k += 1;
                    line_point(from, to, *k, *periods)
                } else {
                    let goal = std::mem::take(to);
                    motion.stage = Stage::Settle {
                        goal: goal.clone(),
                        after_contact: false,
                        count: 0,
                    };
                    return self.settle(now, motion, moving_at, holding_at);
                }
            }
            Stage::Stop => {
                let periods = self.line_periods(&readings, &motion.start);
                let first = line_point(&readings, &motion.start, 1, periods);
                motion.stage = Stage::Back {
                    from: readings.clone(),
                    periods,
                    k: 1,
                };
                first
            }
            Stage::Back { from, periods, k } => {
                if *k < *periods {
                    *k += 1;
                    line_point(from, &motion.start, *k, *periods)
                } else {
                    motion.stage = Stage::Settle {
                        goal: motion.start.clone(),
                        after_contact: true,
                        count: 0,
                    };
                    return self.settle(now, motion, moving_at, holding_at);
                }
            }
            Stage::Settle { .. } => return self.settle(now, motion, moving_at, holding_at),
        };
        self.queued = Some((next, moving_at));
        self.phase = Phase::Moving(motion);
    }

    pub(super) fn settle(
        &mut self,
        now: Instant,
        mut motion: Box<Motion>,
        moving_at: Instant,
        holding_at: Instant,
    ) {
        let collision = self.any_collision();
        let Stage::Settle {
            goal,
            after_contact,
            count,
        } = &mut motion.stage
        else {
            return;
        };
        if !*after_contact && collision {
            // The contact came as the joints closed in on the target.
            motion.collided = true;
            motion.stage = Stage::Stop;
            self.queued = Some((self.readings(), moving_at));
            self.phase = Phase::Moving(motion);
            return;
        }
        if self.reached(goal) && !(*after_contact && collision) {
            let goal = std::mem::take(goal);
            self.events.push_back(Event::MoveDone(MoveReport {
                collided: motion.collided,
                reading: self.readings(),
                travelled: motion.travelled,
                periods: motion.periods,
                wall: now - motion.started,
            }));
            self.queued = Some((goal, holding_at));
            self.phase = Phase::Holding;
            return;
        }
        *count += 1;
        if *count > self.cfg.settle_periods {
            let error = if self.reached(goal) {
                let modules = self
                    .nodes
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| n.reply.is_some_and(|r| r.collision))
                    .map(|(i, _)| self.cfg.label(i))
                    .collect();
                DriverError::StillInContact { modules }
            } else {
                let (index, reading, g) = self
                    .nodes
                    .iter()
                    .zip(goal.iter())
                    .enumerate()
                    .map(|(i, (n, &g))| (i, n.reading, g))
                    .max_by_key(|(_, r, g)| (i64::from(*r) - i64::from(*g)).abs())
                    .unwrap_or((0, 0, 0));
                DriverError::NotReached {
                    module: self.cfg.label(index),
                    reading: f64::from(wire::position_from_micro(reading)),
                    goal: f64::from(wire::position_from_micro(g)),
                }
            };
            self.abort(error);
            return;
        }
        let goal = goal.clone();
        self.queued = Some((goal, moving_at));
        self.phase = Phase::Moving(motion);
    }
}

/// Point `k` of `periods` on the line from `from` to `to`, rounded.
pub(super) fn line_point(from: &[i32], to: &[i32], k: u32, periods: u32) -> Vec<i32> {
    let t = f64::from(k) / f64::from(periods.max(1));
    from.iter()
        .zip(to)
        .map(|(&a, &b)| {
            let (a, b) = (f64::from(a), f64::from(b));
            (a + (b - a) * t).round() as i32
        })
        .collect()
}

/// Joint-space distance between two readings, in radians (or metres).
pub(super) fn distance(a: &[i32], b: &[i32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = (f64::from(y) - f64::from(x)) / wire::POSITION_SCALE;
            d * d
        })
        .sum::<f64>()
        .sqrt()
}
