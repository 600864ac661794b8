//! The control loop: one setpoint per module per tick, all with one
//! sequence number; a tick completes when every module has answered. Also
//! the heartbeat and reply timeouts, and the fault check of every reply.

use super::motion::distance;
use super::{Driver, DriverError, Event, Phase, RETRIES, Tick, earliest};
use crate::bus::Frame;
use bodyschema_core::wire::{Message, Setpoint};
use std::time::Instant;

impl Driver {
    pub(super) fn poll_ticks(&mut self, now: Instant) -> Option<Instant> {
        // A module whose heartbeat stopped.
        let mut next = None::<Instant>;
        let lost = self.nodes.iter().enumerate().find_map(|(i, n)| {
            let last = n.last_heartbeat?;
            (now.saturating_duration_since(last) > self.cfg.heartbeat_timeout)
                .then(|| (i, now.saturating_duration_since(last)))
        });
        if let Some((index, silent)) = lost {
            let module = self.cfg.label(index);
            self.abort(DriverError::Lost { module, silent });
            return None;
        }
        for n in &self.nodes {
            if let Some(last) = n.last_heartbeat {
                next = earliest(next, last + self.cfg.heartbeat_timeout);
            }
        }
        if let Some(tick) = &self.tick {
            let deadline = tick.sent_at + self.cfg.reply_timeout;
            if now >= deadline {
                let sequence = tick.sequence;
                let modules = self.missing(|n| n.reply.is_some());
                self.abort(DriverError::NoReply {
                    modules,
                    sequence,
                    timeout: self.cfg.reply_timeout,
                });
                return None;
            }
            if now >= tick.retry_at && tick.retries < RETRIES {
                self.repeat_tick(now);
            }
            let retry_at = self
                .tick
                .as_ref()
                .filter(|t| t.retries < RETRIES)
                .map_or(deadline, |t| t.retry_at.min(deadline));
            return earliest(next, retry_at);
        }
        // A move replaces the next hold tick.
        if matches!(self.phase, Phase::Holding)
            && let Some(goal) = self.pending_move.take()
        {
            self.start_motion(now, goal);
        }
        match self.queued.take() {
            Some((targets, at)) if now >= at => {
                self.send_tick(now, targets);
                earliest(next, now + self.retry_interval())
            }
            Some((targets, at)) => {
                self.queued = Some((targets, at));
                earliest(next, at)
            }
            None => next,
        }
    }

    /// The outstanding tick's setpoints again, same sequence number.
    fn repeat_tick(&mut self, now: Instant) {
        let retry_at = now + self.retry_interval();
        let Some(tick) = &mut self.tick else {
            return;
        };
        tick.retries += 1;
        tick.retry_at = retry_at;
        let sequence = tick.sequence;
        // To every module: the ones that have answered answer again and
        // their watchdogs stay fed.
        for (spec, &target) in self.cfg.modules.iter().zip(&self.commanded) {
            let setpoint = Setpoint {
                node: spec.node,
                position: target.clamp(spec.lower, spec.upper),
                speed_limit: spec.speed_limit,
                sequence,
            };
            if let Ok(frame) = Message::Setpoint(setpoint).encode::<Frame>() {
                self.transmit.push_back(frame);
                self.stats.setpoints += 1;
                self.stats.retransmitted += 1;
            }
        }
    }

    pub(super) fn send_tick(&mut self, now: Instant, targets: Vec<i32>) {
        self.sequence = self.sequence.wrapping_add(1);
        self.stats.ticks += 1;
        for (spec, &target) in self.cfg.modules.iter().zip(&targets) {
            let position = target.clamp(spec.lower, spec.upper);
            if position != target {
                self.stats.clamped += 1;
            }
            let setpoint = Setpoint {
                node: spec.node,
                position,
                speed_limit: spec.speed_limit,
                sequence: self.sequence,
            };
            if let Ok(frame) = Message::Setpoint(setpoint).encode::<Frame>() {
                self.transmit.push_back(frame);
                self.stats.setpoints += 1;
            }
        }
        for n in &mut self.nodes {
            n.reply = None;
        }
        self.commanded = targets;
        self.tick = Some(Tick {
            sequence: self.sequence,
            sent_at: now,
            retry_at: now + self.retry_interval(),
            retries: 0,
        });
    }

    pub(super) fn readings(&self) -> Vec<i32> {
        self.nodes.iter().map(|n| n.reading).collect()
    }

    pub(super) fn reached(&self, goal: &[i32]) -> bool {
        self.nodes.iter().zip(goal).all(|(n, &g)| {
            (i64::from(n.reading) - i64::from(g)).abs() <= i64::from(self.cfg.tolerance)
        })
    }

    pub(super) fn any_collision(&self) -> bool {
        self.nodes
            .iter()
            .any(|n| n.reply.is_some_and(|r| r.collision))
    }

    pub(super) fn complete_tick(&mut self, now: Instant) {
        let Some(tick) = self.tick.take() else {
            return;
        };
        self.completed_ticks += 1;
        let fault = self.nodes.iter().enumerate().find_map(|(i, n)| {
            let faults = n.reply?.faults;
            (!faults.is_empty()).then_some((i, faults))
        });
        if let Some((index, faults)) = fault {
            let module = self.cfg.label(index);
            self.abort(DriverError::ModuleFault { module, faults });
            return;
        }
        if self.finishing {
            self.phase = Phase::Done;
            return;
        }
        let moving_at = tick.sent_at + self.cfg.tick_wall;
        let holding_at = tick.sent_at + self.cfg.keepalive_wall;
        match std::mem::replace(&mut self.phase, Phase::Holding) {
            Phase::Priming => {
                self.events.push_back(Event::Ready {
                    reading: self.readings(),
                });
                self.queued = Some((self.readings(), holding_at));
            }
            Phase::Holding => {
                self.queued = Some((self.commanded.clone(), holding_at));
            }
            Phase::Moving(mut motion) => {
                motion.periods += 1;
                // Travelled: the path of the readings, tick to tick.
                let current = self.readings();
                motion.travelled += distance(&motion.last, &current);
                motion.last = current;
                self.advance(now, motion, moving_at, holding_at);
            }
            other => self.phase = other,
        }
    }
}
