//! Discovery: wait for every configured module's heartbeat (and a grace
//! period for unexpected ones), check the positions against the joint
//! limits, clear latched faults, request and check the info frames, then
//! prime the control loop with one hold tick.

use super::{Discovery, Driver, DriverError, Event, NodeStatus, Phase, RETRIES};
use bodyschema_core::wire::{self, Message, Target};
use std::time::{Duration, Instant};

impl Driver {
    pub(super) fn missing(&self, seen: impl Fn(&NodeStatus) -> bool) -> Vec<String> {
        self.nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| !seen(n))
            .map(|(i, _)| self.cfg.label(i))
            .collect()
    }

    pub(super) fn poll_discovery(
        &mut self,
        now: Instant,
        complete_at: Option<Instant>,
    ) -> Option<Instant> {
        let all_seen = self.nodes.iter().all(|n| n.heartbeat.is_some());
        let timeout_at = self.started + self.cfg.discovery_timeout;
        if all_seen {
            let complete_at = complete_at.unwrap_or(now + self.cfg.discovery_grace);
            self.phase = Phase::Discovering {
                complete_at: Some(complete_at),
            };
            if now < complete_at {
                return Some(complete_at);
            }
            if !self.unexpected.is_empty() {
                self.abort(DriverError::Discovery {
                    missing: Vec::new(),
                    unexpected: self.unexpected.iter().copied().collect(),
                    waited: now - self.started,
                });
                return None;
            }
            for (index, status) in self.nodes.iter().enumerate() {
                let (Some(hb), Some(spec)) = (&status.heartbeat, self.cfg.modules.get(index))
                else {
                    continue;
                };
                if !(spec.lower..=spec.upper).contains(&hb.position) {
                    let error = DriverError::OutsideLimits {
                        module: self.cfg.label(index),
                        position: f64::from(wire::position_from_micro(hb.position)),
                    };
                    self.abort(error);
                    return None;
                }
            }
            // Resume: clear latched faults (a previous run ends with the
            // watchdog's), then ask every module who it is.
            self.send(Message::ClearFault {
                target: Target::All,
            });
            self.send(Message::InfoRequest {
                target: Target::All,
            });
            let deadline = now + self.cfg.reply_timeout;
            let retry_at = now + self.retry_interval();
            self.phase = Phase::Querying {
                deadline,
                retry_at,
                retries: 0,
            };
            return Some(retry_at);
        }
        if now >= timeout_at {
            self.abort(DriverError::Discovery {
                missing: self.missing(|n| n.heartbeat.is_some()),
                unexpected: self.unexpected.iter().copied().collect(),
                waited: now - self.started,
            });
            return None;
        }
        Some(timeout_at)
    }

    /// How long a tick or the info request waits before it is repeated.
    pub(super) fn retry_interval(&self) -> Duration {
        self.cfg.retry_interval
    }

    pub(super) fn poll_query(
        &mut self,
        now: Instant,
        deadline: Instant,
        retry_at: Instant,
        retries: u32,
    ) -> Option<Instant> {
        if self.nodes.iter().all(|n| n.info.is_some()) {
            for (index, status) in self.nodes.iter().enumerate() {
                let (Some(info), Some(spec)) = (&status.info, self.cfg.modules.get(index)) else {
                    continue;
                };
                let message = if info.protocol != wire::PROTOCOL_VERSION {
                    Some(format!(
                        "speaks protocol revision {}, this host revision {}",
                        info.protocol,
                        wire::PROTOCOL_VERSION
                    ))
                } else if info.kind != spec.kind {
                    Some(format!(
                        "is a {:?} module, the configuration says {:?}",
                        info.kind, spec.kind
                    ))
                } else {
                    None
                };
                if let Some(message) = message {
                    let module = self.cfg.label(index);
                    self.abort(DriverError::InfoMismatch { module, message });
                    return None;
                }
            }
            let discovery = Discovery {
                heartbeats: self.nodes.iter().filter_map(|n| n.heartbeat).collect(),
                infos: self.nodes.iter().filter_map(|n| n.info).collect(),
                waited: now - self.started,
            };
            self.events.push_back(Event::Discovered(discovery));
            let hold: Vec<i32> = self
                .nodes
                .iter()
                .map(|n| n.heartbeat.map_or(0, |h| h.position))
                .collect();
            self.phase = Phase::Priming;
            self.queued = Some((hold, now));
            return self.poll_ticks(now);
        }
        if now >= deadline {
            let missing = self.missing(|n| n.info.is_some());
            self.abort(DriverError::NoInfo { missing });
            return None;
        }
        if now >= retry_at && retries < RETRIES {
            // The clear fault may have been lost too: both again, to the
            // modules that have not answered.
            let silent: Vec<_> = self
                .cfg
                .modules
                .iter()
                .zip(&self.nodes)
                .filter(|(_, n)| n.info.is_none())
                .map(|(m, _)| m.node)
                .collect();
            for node in silent {
                self.send(Message::ClearFault {
                    target: Target::Node(node),
                });
                self.send(Message::InfoRequest {
                    target: Target::Node(node),
                });
                self.stats.retransmitted += 1;
            }
            let retry_at = now + self.retry_interval();
            self.phase = Phase::Querying {
                deadline,
                retry_at,
                retries: retries + 1,
            };
            return Some(retry_at.min(deadline));
        }
        Some(if retries < RETRIES {
            retry_at.min(deadline)
        } else {
            deadline
        })
    }
}
