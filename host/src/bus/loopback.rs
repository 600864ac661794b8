//! The in-process loopback bus: endpoints on a shared broadcast medium.
//!
//! Sending takes the bus lock and copies the frame into every other
//! endpoint's receive queue, so all endpoints see all frames in one global
//! order, as on a CAN bus. A queue that is full drops the frame for that
//! endpoint only (like a socket's receive buffer overflowing) and counts it;
//! a dropped endpoint leaves the bus.
//!
//! An endpoint made with [`LoopbackBus::faulty_endpoint`] injects faults
//! into what it sends, seeded and reproducible ([`Faults`]): each frame may
//! be lost for every receiver, duplicated, overtaken by the next frame it
//! sends (reordered) or delivered late; after a given number of frames the
//! endpoint goes bus-off and every send fails. A module's reboot and a
//! module falling silent are the simulator's (`bodyschema_sim::SimOptions`).

use super::{Bus, BusError, Frame};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// Frames an endpoint can hold before it drops new ones.
pub const QUEUE_CAPACITY: usize = 1 << 16;

/// What a faulty endpoint does to the frames it sends. Each probability
/// is drawn per frame from the endpoint's own seeded stream.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    pub seed: u64,
    /// Lost on the wire: no endpoint receives it.
    pub loss: f64,
    /// Received twice by every endpoint.
    pub duplicate: f64,
    /// Held back until this endpoint sends its next frame, which overtakes
    /// it (or, if none follows, until [`REORDER_HOLD`] has passed).
    pub reorder: f64,
    /// Delivered `delay` late.
    pub delay_probability: f64,
    pub delay: Duration,
    /// After this many frames the endpoint is bus-off: every later send
    /// fails with [`BusError::BusOff`].
    pub bus_off_after: Option<u64>,
    /// The frames sent before this many pass untouched (faults from the
    /// middle of a run on).
    pub from_frame: u64,
}

/// Longest a reordered frame waits for a frame to overtake it.
pub const REORDER_HOLD: Duration = Duration::from_millis(5);

/// What the faulty endpoints did, summed over the bus.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Injected {
    pub sent: u64,
    pub lost: u64,
    pub duplicated: u64,
    pub reordered: u64,
    pub delayed: u64,
    /// Sends refused because the endpoint was bus-off.
    pub refused: u64,
}

/// A frame in a receive queue, and when it may be taken at the earliest.
type Queued = (Frame, Option<Instant>);

#[derive(Debug, Default)]
struct Medium {
    endpoints: Vec<(u64, SyncSender<Queued>)>,
    next_id: u64,
    dropped: u64,
    injected: Injected,
}

/// A bus in the process; make endpoints with [`LoopbackBus::endpoint`].
#[derive(Debug, Clone, Default)]
pub struct LoopbackBus {
    medium: Arc<Mutex<Medium>>,
}

/// One station on a [`LoopbackBus`].
#[derive(Debug)]
pub struct LoopbackEndpoint {
    id: u64,
    name: String,
    rx: Receiver<Queued>,
    medium: Arc<Mutex<Medium>>,
    /// Received frames that may not be taken yet, in arrival order.
    late: Vec<(Instant, Frame)>,
    injector: Option<Injector>,
}

#[derive(Debug)]
struct Injector {
    faults: Faults,
    rng: Xoshiro256PlusPlus,
    sent: u64,
    /// A reordered frame waiting to be overtaken, since when.
    held: Option<(Frame, Instant)>,
}

impl Injector {
    fn chance(&mut self, p: f64) -> bool {
        // Drawn whatever p is, so one fault's rate leaves the others'
        // draws alone.
        let u = (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        u < p
    }
}

impl LoopbackBus {
    pub fn new() -> LoopbackBus {
        LoopbackBus::default()
    }

    /// A new endpoint; it receives every frame sent after this call by any
    /// other endpoint.
    pub fn endpoint(&self, name: &str) -> LoopbackEndpoint {
        let (tx, rx) = sync_channel(QUEUE_CAPACITY);
        let mut medium = self.medium.lock().unwrap_or_else(PoisonError::into_inner);
        let id = medium.next_id;
        medium.next_id += 1;
        medium.endpoints.push((id, tx));
        LoopbackEndpoint {
            id,
            name: name.to_string(),
            rx,
            medium: Arc::clone(&self.medium),
            late: Vec::new(),
            injector: None,
        }
    }

    /// An endpoint that injects `faults` into the frames it sends.
    pub fn faulty_endpoint(&self, name: &str, faults: Faults) -> LoopbackEndpoint {
        let mut endpoint = self.endpoint(name);
        endpoint.injector = Some(Injector {
            rng: Xoshiro256PlusPlus::seed_from_u64(faults.seed),
            faults,
            sent: 0,
            held: None,
        });
        endpoint
    }

    /// What the faulty endpoints did so far.
    pub fn injected(&self) -> Injected {
        self.medium
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .injected
            .clone()
    }

    /// Frames dropped because an endpoint's queue was full.
    pub fn dropped(&self) -> u64 {
        self.medium
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .dropped
    }

    /// Endpoints currently on the bus.
    pub fn endpoints(&self) -> usize {
        self.medium
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .endpoints
            .len()
    }
}

impl Drop for LoopbackEndpoint {
    fn drop(&mut self) {
        let mut medium = self.medium.lock().unwrap_or_else(PoisonError::into_inner);
        medium.endpoints.retain(|(id, _)| *id != self.id);
    }
}

impl LoopbackEndpoint {
    /// Puts `frame` in every other endpoint's queue, not before `at`.
    fn deliver(&self, medium: &mut Medium, frame: Frame, at: Option<Instant>) {
        let Medium {
            endpoints, dropped, ..
        } = medium;
        endpoints.retain(|(id, tx)| {
            if *id == self.id {
                return true;
            }
            match tx.try_send((frame, at)) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) => {
                    *dropped += 1;
                    true
                }
                Err(TrySendError::Disconnected(_)) => false,
            }
        });
    }

    /// Delivers a reordered frame that waited long enough.
    fn release_held(&mut self, now: Instant) {
        let Some(injector) = &mut self.injector else {
            return;
        };
        if let Some((frame, since)) = injector.held
            && now >= since + REORDER_HOLD
        {
            injector.held = None;
            let mut medium = self.medium.lock().unwrap_or_else(PoisonError::into_inner);
            self.deliver(&mut medium, frame, None);
        }
    }
}

impl Bus for LoopbackEndpoint {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        let medium = Arc::clone(&self.medium);
        let mut medium = medium.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(injector) = &mut self.injector else {
            self.deliver(&mut medium, *frame, None);
            return Ok(());
        };
        if injector
            .faults
            .bus_off_after
            .is_some_and(|after| injector.sent >= after)
        {
            medium.injected.refused += 1;
            return Err(BusError::BusOff {
                iface: self.name.clone(),
            });
        }
        injector.sent += 1;
        medium.injected.sent += 1;
        let faults = injector.faults.clone();
        let active = injector.sent > faults.from_frame;
        let lost = injector.chance(faults.loss) && active;
        let duplicated = injector.chance(faults.duplicate) && active;
        let reordered = injector.chance(faults.reorder) && active;
        let delayed = injector.chance(faults.delay_probability) && active;
        let held = injector.held.take();
        let now = Instant::now();
        if lost {
            medium.injected.lost += 1;
        } else if reordered && held.is_none() {
            medium.injected.reordered += 1;
            if let Some(injector) = &mut self.injector {
                injector.held = Some((*frame, now));
            }
        } else {
            let at = delayed.then(|| now + faults.delay);
            medium.injected.delayed += u64::from(delayed);
            self.deliver(&mut medium, *frame, at);
            if duplicated {
                medium.injected.duplicated += 1;
                self.deliver(&mut medium, *frame, at);
            }
        }
        if let Some((earlier, _)) = held {
            self.deliver(&mut medium, earlier, None);
        }
        Ok(())
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        let deadline = Instant::now() + timeout;
        loop {
            let now = Instant::now();
            self.release_held(now);
            if let Some(i) = self.late.iter().position(|(at, _)| *at <= now) {
                return Ok(Some(self.late.remove(i).1));
            }
            let mut wait = deadline.saturating_duration_since(now);
            if let Some(earliest) = self.late.iter().map(|(at, _)| *at).min() {
                wait = wait.min(earliest.saturating_duration_since(now));
            }
            if let Some(injector) = &self.injector
                && let Some((_, since)) = injector.held
            {
                wait = wait.min((since + REORDER_HOLD).saturating_duration_since(now));
            }
            match self.rx.recv_timeout(wait) {
                Ok((frame, None)) => return Ok(Some(frame)),
                Ok((frame, Some(at))) if at <= Instant::now() => return Ok(Some(frame)),
                Ok((frame, Some(at))) => self.late.push((at, frame)),
                Err(RecvTimeoutError::Timeout) => {
                    let now = Instant::now();
                    if now >= deadline {
                        self.release_held(now);
                        let due = self.late.iter().position(|(at, _)| *at <= now);
                        return Ok(due.map(|i| self.late.remove(i).1));
                    }
                }
                // Unreachable while this endpoint is registered (the medium
                // holds its sender), kept for robustness.
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(BusError::Closed {
                        iface: self.name.clone(),
                    });
                }
            }
        }
    }

    fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(id: u16) -> Frame {
        Frame::standard(id, &[id as u8]).unwrap()
    }

    #[test]
    fn every_frame_reaches_every_other_endpoint_in_order_and_not_the_sender() {
        let bus = LoopbackBus::new();
        let mut a = bus.endpoint("a");
        let mut b = bus.endpoint("b");
        let mut c = bus.endpoint("c");
        a.send(&frame(1)).unwrap();
        b.send(&frame(2)).unwrap();
        a.send(&frame(3)).unwrap();
        let none = Duration::ZERO;
        let drain = |e: &mut LoopbackEndpoint| {
            std::iter::from_fn(|| e.receive(none).unwrap())
                .map(|f| f.raw_id())
                .collect::<Vec<_>>()
        };
        assert_eq!(drain(&mut a), [2]);
        assert_eq!(drain(&mut b), [1, 3]);
        assert_eq!(drain(&mut c), [1, 2, 3]);
        assert_eq!(a.receive(Duration::from_millis(1)).unwrap(), None);
    }

    #[test]
    fn endpoints_leave_when_dropped_and_late_ones_miss_earlier_frames() {
        let bus = LoopbackBus::new();
        let mut a = bus.endpoint("a");
        let b = bus.endpoint("b");
        a.send(&frame(1)).unwrap();
        assert_eq!(bus.endpoints(), 2);
        drop(b);
        assert_eq!(bus.endpoints(), 1);
        a.send(&frame(2)).unwrap();
        let mut late = bus.endpoint("late");
        assert_eq!(late.receive(Duration::ZERO).unwrap(), None);
        a.send(&frame(3)).unwrap();
        assert_eq!(late.receive(Duration::ZERO).unwrap(), Some(frame(3)));
        assert_eq!(bus.dropped(), 0);
    }

    #[test]
    fn a_full_queue_drops_and_counts() {
        let bus = LoopbackBus::new();
        let mut a = bus.endpoint("a");
        let _idle = bus.endpoint("idle");
        for _ in 0..QUEUE_CAPACITY + 5 {
            a.send(&frame(7)).unwrap();
        }
        assert_eq!(bus.dropped(), 5);
    }

    #[test]
    fn receive_waits_for_a_frame_from_another_thread() {
        let bus = LoopbackBus::new();
        let mut a = bus.endpoint("a");
        let mut b = bus.endpoint("b");
        let sender = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(20));
            a.send(&frame(9)).unwrap();
        });
        assert_eq!(b.receive(Duration::from_secs(5)).unwrap(), Some(frame(9)));
        sender.join().unwrap();
    }

    fn drain(e: &mut LoopbackEndpoint) -> Vec<u32> {
        std::iter::from_fn(|| e.receive(Duration::ZERO).unwrap())
            .map(|f| f.raw_id())
            .collect()
    }

    #[test]
    fn lost_duplicated_and_reordered_frames() {
        let bus = LoopbackBus::new();
        let all = |faults: Faults| {
            let mut a = bus.faulty_endpoint("a", faults);
            let mut b = bus.endpoint("b");
            for id in 1..=4 {
                a.send(&frame(id)).unwrap();
            }
            drain(&mut b)
        };
        let lose = Faults {
            loss: 1.0,
            ..Faults::default()
        };
        assert_eq!(all(lose), Vec::<u32>::new());
        let twice = Faults {
            duplicate: 1.0,
            ..Faults::default()
        };
        assert_eq!(all(twice), [1, 1, 2, 2, 3, 3, 4, 4]);
        let swap = Faults {
            reorder: 1.0,
            ..Faults::default()
        };
        assert_eq!(all(swap), [2, 1, 4, 3]);
        let injected = bus.injected();
        assert_eq!(
            (
                injected.sent,
                injected.lost,
                injected.duplicated,
                injected.reordered
            ),
            (12, 4, 4, 2)
        );
    }

    #[test]
    fn a_reordered_frame_with_nothing_after_it_still_arrives() {
        let bus = LoopbackBus::new();
        let swap = Faults {
            reorder: 1.0,
            ..Faults::default()
        };
        let mut a = bus.faulty_endpoint("a", swap);
        let mut b = bus.endpoint("b");
        a.send(&frame(5)).unwrap();
        assert_eq!(drain(&mut b), Vec::<u32>::new(), "held back");
        // The sender's next receive call lets it go.
        std::thread::sleep(REORDER_HOLD);
        assert_eq!(a.receive(Duration::ZERO).unwrap(), None);
        assert_eq!(drain(&mut b), [5]);
    }

    #[test]
    fn a_delayed_frame_is_overtaken_and_arrives_late() {
        let bus = LoopbackBus::new();
        let delay = Duration::from_millis(40);
        let late = Faults {
            delay_probability: 1.0,
            delay,
            ..Faults::default()
        };
        let mut slow = bus.faulty_endpoint("slow", late);
        let mut fast = bus.endpoint("fast");
        let mut b = bus.endpoint("b");
        let sent = Instant::now();
        slow.send(&frame(1)).unwrap();
        fast.send(&frame(2)).unwrap();
        assert_eq!(b.receive(Duration::ZERO).unwrap(), Some(frame(2)));
        assert_eq!(b.receive(Duration::ZERO).unwrap(), None, "not yet");
        assert_eq!(b.receive(Duration::from_secs(5)).unwrap(), Some(frame(1)));
        assert!(sent.elapsed() >= delay);
        assert_eq!(bus.injected().delayed, 1);
    }

    #[test]
    fn a_bus_off_endpoint_fails_every_send() {
        let bus = LoopbackBus::new();
        let off = Faults {
            bus_off_after: Some(2),
            ..Faults::default()
        };
        let mut a = bus.faulty_endpoint("can9", off);
        let mut b = bus.endpoint("b");
        a.send(&frame(1)).unwrap();
        a.send(&frame(2)).unwrap();
        for _ in 0..3 {
            let error = a.send(&frame(3)).unwrap_err();
            assert!(matches!(error, BusError::BusOff { .. }));
            assert!(
                error
                    .to_string()
                    .starts_with("can9: the CAN controller is bus-off")
            );
        }
        assert_eq!(drain(&mut b), [1, 2]);
        assert_eq!(bus.injected().refused, 3);
    }

    #[test]
    fn frames_are_lost_at_the_given_rate_and_reproducibly() {
        let frames = 5000u32;
        let run = |seed: u64| {
            let bus = LoopbackBus::new();
            let faults = Faults {
                seed,
                loss: 0.1,
                ..Faults::default()
            };
            let mut a = bus.faulty_endpoint("a", faults);
            let mut b = bus.endpoint("b");
            for id in 0..frames {
                a.send(&frame((id % 0x7ff) as u16)).unwrap();
            }
            drain(&mut b)
        };
        let received = run(3);
        // sqrt(5000 × 0.1 × 0.9) = 21.2 frames; 5 of them.
        let lost = f64::from(frames) - received.len() as f64;
        assert!((lost - 500.0).abs() <= 106.0, "{lost} of {frames} lost");
        assert_eq!(run(3), received, "the same seed loses the same frames");
        assert_ne!(run(4), received);
    }
}
