//! One static slot for the run's identifier, sized for the largest of the
//! problems: whichever runs, it is built once, in place, and lives in
//! `.bss` (counted as static RAM), not on the stack where building it by
//! value would hold it twice.
#![allow(unsafe_code)]

use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicBool, Ordering};

/// Bytes of the slot; [`place`] refuses a larger value.
pub const BYTES: usize = crate::ARENA_BYTES;

#[repr(C, align(8))]
struct Slot(MaybeUninit<[u8; BYTES]>);

static mut SLOT: Slot = Slot(MaybeUninit::uninit());
static TAKEN: AtomicBool = AtomicBool::new(false);

/// `make()` written into the slot; `None` when the slot is taken already or
/// too small or too loosely aligned for `T`.
pub fn place<T>(make: impl FnOnce() -> T) -> Option<&'static mut T> {
    if size_of::<T>() > BYTES || align_of::<T>() > 8 || TAKEN.swap(true, Ordering::AcqRel) {
        return None;
    }
    // SAFETY: `TAKEN` hands the slot out once, so this is the only
    // reference to it; it is large and aligned enough for `T`, checked
    // above.
    let slot = unsafe { &mut *(&raw mut SLOT.0).cast::<MaybeUninit<T>>() };
    Some(fill(slot, make))
}

/// Out of line, with the slot as a unique reference: `make` then returns
/// straight into it instead of into a temporary on the stack.
#[inline(never)]
fn fill<T>(slot: &'static mut MaybeUninit<T>, make: impl FnOnce() -> T) -> &'static mut T {
    slot.write(make())
}
