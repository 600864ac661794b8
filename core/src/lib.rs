//! bodyschema-core: identify the discrete kinematics of a modular robot arm
//! (module order, joint axes) from one-bit collision sensors.
//!
//! The crate is `no_std`, allocates nothing and never panics on input: every
//! capacity is a constant of [`capacity`] or a const generic, and every
//! failure is an error value. It does no I/O. Drivers move a real or
//! simulated robot and feed the results back into an [`identify::Identifier`].
#![no_std]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::indexing_slicing,
        clippy::panic
    )
)]

pub mod capacity;
pub mod geometry;
pub mod wire;
