//! What the firmware measures about itself on the target: the high-water
//! mark of the stack (painted at reset), the ELF's section sizes (from the
//! linker's symbols) and elapsed time in target instructions (SysTick).
//!
//! Instructions: under `qemu-system-arm -icount shift=0` every instruction
//! advances the virtual clock by 1 ns, and the board's 32-bit APB timer
//! counts the 25 MHz peripheral clock, so a tick is 40 instructions.
//! [`Clock`] does not assume that: it calibrates ticks against a loop of a
//! known instruction count. (SysTick's 24-bit counter wraps after 671
//! million instructions, less than one selection of the exact strategy.) Emulated timing is an estimate of real hardware: qemu counts
//! instructions, not cycles (no wait states, no pipeline stalls).
//!
//! Besides `arena`, the only module with `unsafe` code: reading linker
//! symbols, painting the free RAM below the stack, the timer's registers,
//! the calibration loop.
#![allow(unsafe_code)]

use core::ptr::addr_of;
use cortex_m_rt::exception;

unsafe extern "C" {
    static __stext: u32;
    static __etext: u32;
    static __srodata: u32;
    static __erodata: u32;
    static __sdata: u32;
    static __edata: u32;
    static __sbss: u32;
    static __ebss: u32;
    static __sheap: u32;
    static _stack_start: u32;
}

/// Written over the free RAM at reset; a word the stack never reached still
/// holds it.
const PAINT: u32 = 0x5AFE_C0DE;
/// Left unpainted below the painter's own frame.
const PAINT_MARGIN: usize = 256;

fn address(symbol: &u32) -> usize {
    symbol as *const u32 as usize
}

/// Section sizes of the running image, from the linker's symbols.
#[derive(Clone, Copy, Debug)]
pub struct Image {
    /// `.data` + `.bss`.
    pub ram_static: usize,
    /// `.text` + `.rodata`.
    pub flash: usize,
    /// RAM between the end of the statics and the top of the stack.
    pub stack_room: usize,
}

pub fn image() -> Image {
    // SAFETY: only the addresses of the linker's symbols are taken.
    let (text, etext, rodata, erodata, data, edata, bss, ebss, heap, top) = unsafe {
        (
            address(&*addr_of!(__stext)),
            address(&*addr_of!(__etext)),
            address(&*addr_of!(__srodata)),
            address(&*addr_of!(__erodata)),
            address(&*addr_of!(__sdata)),
            address(&*addr_of!(__edata)),
            address(&*addr_of!(__sbss)),
            address(&*addr_of!(__ebss)),
            address(&*addr_of!(__sheap)),
            address(&*addr_of!(_stack_start)),
        )
    };
    Image {
        ram_static: (edata - data) + (ebss - bss),
        flash: (etext - text) + (erodata - rodata),
        stack_room: top - heap,
    }
}

fn stack_bounds() -> (usize, usize) {
    // SAFETY: only the addresses of the linker's symbols are taken.
    unsafe {
        (
            address(&*addr_of!(__sheap)),
            address(&*addr_of!(_stack_start)),
        )
    }
}

/// Paints the free RAM from the end of the statics up to just below the
/// caller's stack frame. Call it first thing in `main`.
#[inline(never)]
pub fn paint_stack() {
    let (bottom, _) = stack_bounds();
    let end = (cortex_m::register::msp::read() as usize).saturating_sub(PAINT_MARGIN);
    let mut at = bottom;
    while at + 4 <= end {
        // SAFETY: `at` is word-aligned RAM between the statics and the
        // stack pointer: no live object is there.
        unsafe { core::ptr::write_volatile(at as *mut u32, PAINT) };
        at += 4;
    }
}

/// The deepest the stack has been since [`paint_stack`], in bytes from the
/// top of RAM; `None` when no painted word is left (the stack reached the
/// statics, or the paint was never applied).
pub fn stack_peak() -> Option<usize> {
    let (bottom, top) = stack_bounds();
    let mut at = bottom;
    while at < top {
        // SAFETY: word-aligned RAM inside the image's RAM region.
        let word = unsafe { core::ptr::read_volatile(at as *const u32) };
        if word != PAINT {
            break;
        }
        at += 4;
    }
    (at > bottom).then_some(top - at)
}

/// The CMSDK APB timer 0 of the MPS2 boards: a 32-bit down counter on the
/// 25 MHz peripheral clock (wraps after 171 s of emulated time).
const TIMER0: usize = 0x4000_0000;
const TIMER_CTRL: usize = TIMER0;
const TIMER_VALUE: usize = TIMER0 + 0x4;
const TIMER_RELOAD: usize = TIMER0 + 0x8;

/// A free-running 32-bit timer, and how many instructions one tick is.
#[derive(Debug)]
pub struct Clock {
    instructions_per_tick: f32,
}

impl Clock {
    pub fn start() -> Clock {
        // SAFETY: the timer's documented registers, written once.
        unsafe {
            core::ptr::write_volatile(TIMER_RELOAD as *mut u32, u32::MAX);
            core::ptr::write_volatile(TIMER_VALUE as *mut u32, u32::MAX);
            core::ptr::write_volatile(TIMER_CTRL as *mut u32, 1);
        }
        let mut clock = Clock {
            instructions_per_tick: 1.0,
        };
        clock.instructions_per_tick = clock.calibrate();
        clock
    }

    /// Ticks since the timer started, modulo 2^32.
    pub fn ticks(&self) -> u32 {
        // SAFETY: reading the timer's value register has no side effect.
        let value = unsafe { core::ptr::read_volatile(TIMER_VALUE as *const u32) };
        u32::MAX - value
    }

    pub fn instructions_per_tick(&self) -> f32 {
        self.instructions_per_tick
    }

    /// Instructions executed between two readings of [`Clock::ticks`] less
    /// than 2^32 ticks apart.
    pub fn instructions(&self, from: u32, to: u32) -> u64 {
        (f64::from(to.wrapping_sub(from)) * f64::from(self.instructions_per_tick)) as u64
    }

    /// Ticks over a loop of exactly 2 × `LOOPS` instructions.
    fn calibrate(&self) -> f32 {
        const LOOPS: u32 = 1_000_000;
        let start = self.ticks();
        // SAFETY: a register-only countdown loop: `subs` and `bne` per turn.
        unsafe {
            core::arch::asm!(
                "1:",
                "subs {0}, {0}, #1",
                "bne 1b",
                inout(reg) LOOPS => _,
                options(nomem, nostack),
            );
        }
        let ticks = self.ticks().wrapping_sub(start).max(1);
        (2 * LOOPS) as f32 / ticks as f32
    }
}

/// The semihosting command line (qemu's `-append`) into `buffer`; its
/// length, or `None` when the debugger has none.
pub fn command_line(buffer: &mut [u8]) -> Option<usize> {
    let mut block = [buffer.as_mut_ptr() as usize, buffer.len()];
    // SAFETY: SYS_GET_CMDLINE writes at most `block[1]` bytes into the
    // buffer and the length it wrote into `block[1]`.
    let status = unsafe {
        cortex_m_semihosting::syscall1(
            cortex_m_semihosting::nr::GET_CMDLINE,
            block.as_mut_ptr() as usize,
        )
    };
    (status == 0).then(|| block[1].min(buffer.len()))
}

/// A hard fault (a stack overflow into the statics shows as one, as do
/// bad memory accesses) is reported like a panic, and the run fails.
#[exception]
unsafe fn HardFault(frame: &cortex_m_rt::ExceptionFrame) -> ! {
    cortex_m_semihosting::hprintln!(
        "bodyschema-mcu: panic=hard fault at pc {:#010x}",
        frame.pc()
    );
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
