//! The in-process loopback bus: endpoints on a shared broadcast medium.
//!
//! Sending takes the bus lock and copies the frame into every other
//! endpoint's receive queue, so all endpoints see all frames in one global
//! order, as on a CAN bus. A queue that is full drops the frame for that
//! endpoint only (like a socket's receive buffer overflowing) and counts it;
//! a dropped endpoint leaves the bus.

use super::{Bus, BusError, Frame};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

/// Frames an endpoint can hold before it drops new ones.
pub const QUEUE_CAPACITY: usize = 1 << 16;

#[derive(Debug, Default)]
struct Medium {
    endpoints: Vec<(u64, SyncSender<Frame>)>,
    next_id: u64,
    dropped: u64,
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
    rx: Receiver<Frame>,
    medium: Arc<Mutex<Medium>>,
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
        }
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

impl Bus for LoopbackEndpoint {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        let mut medium = self.medium.lock().unwrap_or_else(PoisonError::into_inner);
        let Medium {
            endpoints, dropped, ..
        } = &mut *medium;
        endpoints.retain(|(id, tx)| {
            if *id == self.id {
                return true;
            }
            match tx.try_send(*frame) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) => {
                    *dropped += 1;
                    true
                }
                Err(TrySendError::Disconnected(_)) => false,
            }
        });
        Ok(())
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        match self.rx.recv_timeout(timeout) {
            Ok(frame) => Ok(Some(frame)),
            Err(RecvTimeoutError::Timeout) => Ok(None),
            // Unreachable while this endpoint is registered (the medium
            // holds its sender), kept for robustness.
            Err(RecvTimeoutError::Disconnected) => Err(BusError::Closed {
                iface: self.name.clone(),
            }),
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
}
