//! The seeds of a run: one run seed and a trial index give the seeds of
//! the trial's hidden truth, its identifier and its plant, so that a
//! result depends on neither the thread count nor the driver (`simulate`,
//! `identify`, the module simulator and the firmware all derive theirs the
//! same way, from the core's derivation).

pub use bodyschema_core::random::TrialSeeds;
