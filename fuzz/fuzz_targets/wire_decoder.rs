//! The CAN wire decoder on arbitrary frames: `Message::decode` never
//! panics, and every frame it accepts re-encodes to the same identifier,
//! kind and bytes.
//!
//! Input: byte 0 selects extended (bit 0) and remote (bit 1) frames,
//! bytes 1..5 are the identifier (little-endian, masked to 11 or 29 bits),
//! byte 5 the length (mod 9), the rest the data.
#![no_main]

use bodyschema_host::bus::Frame;
use bodyschema_core::wire::Message;
use embedded_can::{ExtendedId, Frame as _, Id, StandardId};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|input: &[u8]| {
    let Some((&flags, rest)) = input.split_first() else {
        return;
    };
    let mut id = [0u8; 4];
    let (id_bytes, rest) = rest.split_at(rest.len().min(4));
    id.get_mut(..id_bytes.len())
        .map(|prefix| prefix.copy_from_slice(id_bytes));
    let raw = u32::from_le_bytes(id);
    let id: Id = if flags & 1 == 1 {
        let Some(id) = ExtendedId::new(raw & 0x1fff_ffff) else {
            return;
        };
        id.into()
    } else {
        let Some(id) = StandardId::new((raw & 0x7ff) as u16) else {
            return;
        };
        id.into()
    };
    let (len, data) = match rest.split_first() {
        Some((&len, data)) => (usize::from(len % 9), data),
        None => (0, rest),
    };
    let frame = if flags & 2 == 2 {
        Frame::new_remote(id, len)
    } else {
        Frame::new(id, data.get(..len.min(data.len())).unwrap_or_default())
    };
    let Some(frame) = frame else {
        return;
    };
    if let Ok(message) = Message::decode(&frame) {
        let again: Frame = message.encode().expect("an accepted frame re-encodes");
        assert_eq!(again.id(), frame.id());
        assert_eq!(again.is_remote(), frame.is_remote());
        assert_eq!(again.data(), frame.data());
        assert_eq!(Message::decode(&again), Ok(message));
        let _ = message.source();
    }
});
