//! bodyschema-core: identify the discrete kinematics of a modular robot arm
//! (module order, joint axes) from one-bit collision sensors.
//!
//! The crate is `no_std`, allocates nothing and never panics on input: every
//! capacity is a constant of [`capacity`] or a const generic, and every
//! failure is an error value. It does no I/O: drivers move a real or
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

#[cfg(test)]
extern crate std;

pub mod capacity;
pub mod collision;
pub mod evolve;
pub mod exact;
pub mod geometry;
pub mod identify;
pub mod kinematics;
pub mod params;
pub mod plant;
pub mod predict;
pub mod random;
pub mod select;
pub mod sensor;
pub mod space;
#[cfg(test)]
mod testing;
pub mod wire;
pub mod world;
