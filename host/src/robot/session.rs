//! The robot driver on a bus: a thread runs the I/O loop around the
//! [`Driver`] state machine, and [`Session`] is the blocking handle the
//! identify loop uses.
//!
//! The I/O thread owns the bus. Each turn it checks the interrupt flag
//! (Ctrl-C), takes the caller's commands, polls the driver, sends what it
//! queued (logging every frame), hands its events over, and waits for the
//! next frame until the driver's next deadline (at most
//! [`MAX_WAIT`]), then takes every frame already waiting before it polls
//! the driver again, so that a thread descheduled for a while does not
//! time out replies that are in its queue. Because the thread keeps ticking while the caller
//! computes, the modules' watchdogs stay fed between moves.
//!
//! Every way out that is not [`Session::finish`] sends the emergency stop:
//! an error of the driver, an interrupt, a bus error, and dropping the
//! session (the RAII guard of the identify loop's error paths).

use super::config::DriverConfig;
use super::driver::{Discovery, Driver, DriverError, Event, MoveReport, Stats};
use crate::bus::Bus;
use crate::log::CandumpWriter;
use bodyschema_core::kinematics::JointVector;
use std::io::Write;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime};

/// Longest the I/O thread waits for a frame before it looks at its
/// commands and the interrupt flag again.
pub const MAX_WAIT: Duration = Duration::from_millis(5);

/// Most frames the I/O thread takes in one turn (a flood of frames does
/// not hold up what the driver sends).
const MAX_FRAMES_PER_POLL: usize = 1024;

/// A frame log: candump `-L` lines into any writer.
pub type FrameLog = CandumpWriter<Box<dyn Write + Send>>;

enum Command {
    Move(JointVector),
    Finish,
    Abort(DriverError),
}

/// What the I/O thread leaves behind.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SessionSummary {
    pub stats: Stats,
    /// Wall time from the start of discovery to the end.
    pub wall: Duration,
    /// Whether the emergency stop was sent.
    pub emergency_stop: bool,
    /// Lines written to the frame log.
    pub log_lines: u64,
    /// Why the frame log could not be written, if it could not.
    pub log_error: Option<String>,
}

/// A running driver; see the module documentation.
#[derive(Debug)]
pub struct Session {
    commands: Sender<Command>,
    events: Receiver<Event>,
    thread: Option<JoinHandle<SessionSummary>>,
    failure: Option<DriverError>,
}

impl std::fmt::Debug for Command {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Command::Move(_) => f.write_str("Move"),
            Command::Finish => f.write_str("Finish"),
            Command::Abort(e) => write!(f, "Abort({e})"),
        }
    }
}

impl Session {
    /// Starts the I/O thread; discovery begins at once.
    pub fn start(
        bus: Box<dyn Bus>,
        config: DriverConfig,
        log: Option<FrameLog>,
        interrupt: Arc<AtomicBool>,
    ) -> Session {
        let (commands, command_rx) = channel();
        let (event_tx, events) = channel();
        let thread = std::thread::Builder::new()
            .name("bodyschema-bus".into())
            .spawn(move || io_loop(bus, config, log, interrupt, command_rx, event_tx));
        let (thread, failure) = match thread {
            Ok(thread) => (Some(thread), None),
            Err(e) => (
                None,
                Some(DriverError::Aborted(format!(
                    "cannot start the bus thread: {e}"
                ))),
            ),
        };
        Session {
            commands,
            events,
            thread,
            failure,
        }
    }

    fn next_event(&mut self) -> Result<Event, DriverError> {
        if let Some(failure) = &self.failure {
            return Err(failure.clone());
        }
        match self.events.recv() {
            Ok(Event::Failed(error)) => {
                self.failure = Some(error.clone());
                Err(error)
            }
            Ok(event) => Ok(event),
            Err(_) => {
                let error = DriverError::Aborted("the bus thread stopped".into());
                self.failure = Some(error.clone());
                Err(error)
            }
        }
    }

    /// Waits for discovery and the first tick: the modules found and the
    /// start readings (wire units, module order).
    pub fn discover(&mut self) -> Result<(Discovery, Vec<i32>), DriverError> {
        let mut discovery = None;
        loop {
            match self.next_event()? {
                Event::Discovered(d) => discovery = Some(d),
                Event::Ready { reading } => {
                    let d = discovery
                        .take()
                        .ok_or_else(|| DriverError::Aborted("ready before discovery".into()))?;
                    return Ok((d, reading));
                }
                Event::MoveDone(_) | Event::Failed(_) => {}
            }
        }
    }

    /// Executes one move and waits for it.
    pub fn move_to(&mut self, target: &JointVector) -> Result<MoveReport, DriverError> {
        if let Some(failure) = &self.failure {
            return Err(failure.clone());
        }
        // If the thread is gone its Failed event is waiting.
        let _ = self.commands.send(Command::Move(*target));
        loop {
            match self.next_event()? {
                Event::MoveDone(report) => return Ok(report),
                Event::Discovered(_) | Event::Ready { .. } | Event::Failed(_) => {}
            }
        }
    }

    fn join(&mut self) -> SessionSummary {
        self.thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default()
    }

    /// Ends a successful run: streaming stops without an emergency stop (the
    /// modules hold on their watchdogs).
    pub fn finish(mut self) -> SessionSummary {
        let _ = self.commands.send(Command::Finish);
        self.join()
    }

    /// Ends the run with the emergency stop.
    pub fn abort(mut self, reason: DriverError) -> SessionSummary {
        let _ = self.commands.send(Command::Abort(reason));
        self.join()
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.commands.send(Command::Abort(DriverError::Aborted(
                "the identify run ended early".into(),
            )));
            self.join();
        }
    }
}

fn io_loop(
    mut bus: Box<dyn Bus>,
    config: DriverConfig,
    mut log: Option<FrameLog>,
    interrupt: Arc<AtomicBool>,
    commands: Receiver<Command>,
    events: Sender<Event>,
) -> SessionSummary {
    let started = Instant::now();
    let mut driver = Driver::new(config, started);
    let mut log_error: Option<String> = None;
    let mut emergency_stop = false;
    let mut write_log = |log: &mut Option<FrameLog>, frame: &crate::bus::Frame| {
        if let Some(writer) = log
            && let Err(e) = writer.write(SystemTime::now(), frame)
        {
            log_error.get_or_insert_with(|| e.to_string());
        }
    };
    loop {
        let now = Instant::now();
        if interrupt.load(Ordering::Relaxed) {
            driver.abort(DriverError::Interrupted);
        }
        loop {
            match commands.try_recv() {
                Ok(Command::Move(target)) => {
                    if let Err(e) = driver.move_to(&target) {
                        driver.abort(e);
                    }
                }
                Ok(Command::Finish) => driver.finish(),
                Ok(Command::Abort(e)) => driver.abort(e),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    driver.abort(DriverError::Aborted("the identify run went away".into()));
                    break;
                }
            }
        }
        let deadline = driver.poll(now);
        while let Some(frame) = driver.poll_transmit() {
            // The log holds what went on the bus; a frame the bus refused
            // did not.
            match bus.send(&frame) {
                Ok(()) => {
                    emergency_stop |= frame.raw_id() == 0 && !frame.is_extended();
                    write_log(&mut log, &frame);
                }
                Err(e) => driver.abort(DriverError::Bus(e.to_string())),
            }
        }
        while let Some(event) = driver.poll_event() {
            let _ = events.send(event);
        }
        if driver.is_finished() {
            break;
        }
        let wait = deadline
            .map_or(MAX_WAIT, |d| d.saturating_duration_since(Instant::now()))
            .min(MAX_WAIT);
        let mut wait = wait;
        for _ in 0..MAX_FRAMES_PER_POLL {
            match bus.receive(wait) {
                Ok(Some(frame)) => {
                    write_log(&mut log, &frame);
                    driver.handle_frame(Instant::now(), &frame);
                    wait = Duration::ZERO;
                }
                Ok(None) => break,
                Err(e) => {
                    driver.abort(DriverError::Bus(e.to_string()));
                    break;
                }
            }
        }
    }
    let mut log_lines = 0;
    if let Some(mut writer) = log {
        if let Err(e) = writer.flush() {
            log_error.get_or_insert_with(|| e.to_string());
        }
        log_lines = writer.lines();
    }
    SessionSummary {
        stats: driver.stats().clone(),
        wall: started.elapsed(),
        emergency_stop,
        log_lines,
        log_error,
    }
}
