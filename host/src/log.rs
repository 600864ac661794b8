//! Frame logs in candump's `-L` format, which can-utils' `canplayer` and
//! python-can's `CanutilsLogReader` read:
//!
//! ```text
//! (1700000000.123456) vcan0 021#40420F00F4010201
//! (1700000000.123500) vcan0 000#
//! (1700000000.123600) vcan0 12345678#DEADBEEF
//! (1700000000.123700) vcan0 123#R
//! ```
//!
//! Seconds and microseconds since the Unix epoch, the interface, then the
//! identifier (3 hex digits for a standard frame, 8 for an extended one),
//! `#` and the data bytes as uppercase hex (nothing for an empty frame, `R`
//! and an optional length digit for a remote frame). [`parse_line`] reads
//! the format back, for tests and for checking a log.

use crate::bus::{Frame, extended_frame};
use std::fmt;
use std::io::{self, Write};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// One line of a log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogEntry {
    /// Since the Unix epoch, to the microsecond.
    pub time: Duration,
    pub iface: String,
    pub frame: Frame,
}

impl fmt::Display for LogEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "({:010}.{:06}) {} {}",
            self.time.as_secs(),
            self.time.subsec_micros(),
            self.iface,
            self.frame
        )
    }
}

/// One log line for `frame` seen at `time` on `iface` (no newline).
pub fn format_line(time: SystemTime, iface: &str, frame: &Frame) -> String {
    let since = time.duration_since(UNIX_EPOCH).unwrap_or_default();
    LogEntry {
        time: Duration::new(since.as_secs(), since.subsec_micros() * 1000),
        iface: iface.to_string(),
        frame: *frame,
    }
    .to_string()
}

/// Writes every frame it is given as a candump `-L` line.
#[derive(Debug)]
pub struct CandumpWriter<W: Write> {
    out: W,
    iface: String,
    lines: u64,
}

impl<W: Write> CandumpWriter<W> {
    pub fn new(out: W, iface: &str) -> Self {
        CandumpWriter {
            out,
            iface: iface.to_string(),
            lines: 0,
        }
    }

    pub fn write(&mut self, time: SystemTime, frame: &Frame) -> io::Result<()> {
        self.lines += 1;
        writeln!(self.out, "{}", format_line(time, &self.iface, frame))
    }

    /// Lines written so far.
    pub fn lines(&self) -> u64 {
        self.lines
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    pub fn into_inner(self) -> W {
        self.out
    }
}

/// Why a line is not a candump `-L` line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError(pub String);

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseError {}

fn err<T>(message: impl Into<String>) -> Result<T, ParseError> {
    Err(ParseError(message.into()))
}

fn hex_byte(pair: &[u8]) -> Option<u8> {
    let text = std::str::from_utf8(pair).ok()?;
    u8::from_str_radix(text, 16).ok()
}

/// Parses one line (without its newline).
pub fn parse_line(line: &str) -> Result<LogEntry, ParseError> {
    let mut parts = line.split(' ');
    let (Some(stamp), Some(iface), Some(body), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return err("expected `(SECONDS.MICROS) IFACE ID#DATA`");
    };
    let Some(stamp) = stamp.strip_prefix('(').and_then(|s| s.strip_suffix(')')) else {
        return err("the timestamp must be in parentheses");
    };
    let Some((secs, micros)) = stamp.split_once('.') else {
        return err("the timestamp must be SECONDS.MICROS");
    };
    let (Ok(secs), Ok(micros)) = (secs.parse::<u64>(), micros.parse::<u32>()) else {
        return err("the timestamp must be SECONDS.MICROS in decimal");
    };
    if stamp.len() - stamp.find('.').unwrap_or(0) != 7 || micros >= 1_000_000 {
        return err("the timestamp must have six digits of microseconds");
    }
    if iface.is_empty() {
        return err("missing interface");
    }
    let Some((id_text, data_text)) = body.split_once('#') else {
        return err("expected ID#DATA");
    };
    if data_text.starts_with('#') {
        return err("CAN FD frames (ID##...) are not used by this protocol");
    }
    let Ok(id) = u32::from_str_radix(id_text, 16) else {
        return err(format!("bad identifier `{id_text}`"));
    };
    let frame = match (id_text.len(), data_text.strip_prefix('R')) {
        (3 | 8, Some(len)) => {
            let dlc = match len {
                "" => 0,
                digit => match digit.parse::<usize>() {
                    Ok(n) if n <= 8 => n,
                    _ => return err(format!("bad remote frame length `{digit}`")),
                },
            };
            remote_frame(id, id_text.len() == 8, dlc)
        }
        (3 | 8, None) => {
            let bytes = data_text.as_bytes();
            if bytes.len() % 2 != 0 || bytes.len() > 16 {
                return err(format!("bad data `{data_text}`: expected 0 to 8 hex bytes"));
            }
            let mut data = Vec::with_capacity(8);
            for pair in bytes.chunks(2) {
                match hex_byte(pair) {
                    Some(b) => data.push(b),
                    None => return err(format!("bad data `{data_text}`: not hex")),
                }
            }
            if id_text.len() == 3 {
                u16::try_from(id)
                    .ok()
                    .and_then(|id| Frame::standard(id, &data))
            } else {
                extended_frame(id, &data)
            }
        }
        _ => {
            return err(format!(
                "identifier `{id_text}` must have 3 or 8 hex digits"
            ));
        }
    };
    let Some(frame) = frame else {
        return err(format!("identifier `{id_text}` out of range"));
    };
    Ok(LogEntry {
        time: Duration::new(secs, micros * 1000),
        iface: iface.to_string(),
        frame,
    })
}

fn remote_frame(id: u32, extended: bool, dlc: usize) -> Option<Frame> {
    use embedded_can::{ExtendedId, Frame as _, StandardId};
    if extended {
        Frame::new_remote(ExtendedId::new(id)?, dlc)
    } else {
        Frame::new_remote(StandardId::new(u16::try_from(id).ok()?)?, dlc)
    }
}

/// Parses a whole log; the error names the 1-based line.
pub fn parse_log(text: &str) -> Result<Vec<LogEntry>, (usize, ParseError)> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.is_empty())
        .map(|(i, line)| parse_line(line).map_err(|e| (i + 1, e)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bodyschema_core::wire::{Message, NodeId, Setpoint};

    #[test]
    fn formats_like_candump() {
        let time = UNIX_EPOCH + Duration::from_micros(1_700_000_000_123_456);
        let frame = Frame::standard(0x123, &[0xde, 0xad, 0xbe, 0xef]).unwrap();
        assert_eq!(
            format_line(time, "vcan0", &frame),
            "(1700000000.123456) vcan0 123#DEADBEEF"
        );
        let stop = Frame::standard(0, &[]).unwrap();
        assert_eq!(
            format_line(UNIX_EPOCH, "can1", &stop),
            "(0000000000.000000) can1 000#"
        );
        let ext = extended_frame(0x1234_5678, &[1]).unwrap();
        assert_eq!(
            format_line(time, "vcan0", &ext),
            "(1700000000.123456) vcan0 12345678#01"
        );
    }

    #[test]
    fn protocol_example_round_trips() {
        let setpoint = Message::Setpoint(Setpoint {
            node: NodeId::new(1).unwrap(),
            position: 1_000_000,
            speed_limit: 500,
            sequence: 0x0102,
        });
        let frame: Frame = setpoint.encode().unwrap();
        let line = format_line(UNIX_EPOCH + Duration::from_secs(5), "vcan0", &frame);
        assert_eq!(line, "(0000000005.000000) vcan0 021#40420F00F4010201");
        let entry = parse_line(&line).unwrap();
        assert_eq!(Message::decode(&entry.frame).unwrap(), setpoint);
        assert_eq!(entry.to_string(), line);
    }

    #[test]
    fn every_length_and_remote_frames_round_trip() {
        for len in 0..=8usize {
            let data: Vec<u8> = (0..len as u8).map(|b| b.wrapping_mul(37)).collect();
            for frame in [
                Frame::standard(0x7ff, &data).unwrap(),
                extended_frame(0x1fff_ffff, &data).unwrap(),
                remote_frame(0x7a, false, len).unwrap(),
                remote_frame(0x7a, true, len).unwrap(),
            ] {
                let line = format_line(UNIX_EPOCH + Duration::from_micros(42), "vcan0", &frame);
                let back = parse_line(&line).unwrap();
                assert_eq!(back.frame, frame, "{line}");
                assert_eq!(back.to_string(), line);
            }
        }
    }

    #[test]
    fn rejects_malformed_lines() {
        for line in [
            "",
            "vcan0 123#00",
            "(1.5) vcan0 123#00",
            "(1.000000) vcan0 123",
            "(1.000000) vcan0 1234#00",
            "(1.000000) vcan0 800#00",
            "(1.000000) vcan0 123#0",
            "(1.000000) vcan0 123#GG",
            "(1.000000) vcan0 123#000102030405060708",
            "(1.000000) vcan0 123##100",
            "(1.000000) vcan0 123#R9",
            "(1.000000) vcan0 123#00 extra",
        ] {
            assert!(parse_line(line).is_err(), "{line:?} parsed");
        }
        assert_eq!(parse_log("(1.000000) a 001#\nbad\n").unwrap_err().0, 2);
    }
}
