//! The sans-IO `Identifier` fed arbitrary parameters and an arbitrary
//! sequence of observations (contacts, readings anywhere, including NaN
//! and ±∞, observations out of turn): it returns an error or goes on, and
//! never panics; whatever it reports is a model of its space.
//!
//! Input: byte 0 picks the problem (arm4 order, gantry6 order or axes),
//! the strategy and the stop rule; the next bytes override parameters;
//! then an 8-byte seed; then one byte per step (bit 0: the contact flag,
//! bits 1..=2: the reading: the target, the start, four bytes per joint as
//! `f32`, or a second observation out of turn).
//!
//! Kept small so that a unit takes milliseconds: at most [`STEPS`] steps,
//! and the exact strategy's proposals and sample at most [`PROPOSALS`] and
//! [`SAMPLE`] (its defaults of 16 and 128 made one unit take seconds).
//! A byte of 255 in those overrides gives a value beyond the core's bound,
//! so refusals stay covered.
#![no_main]

use bodyschema_core::exact::{InlineScores, MAX_PROPOSALS, MAX_SAMPLE};
use bodyschema_core::identify::{Action, Identifier, StopRule, Strategy};
use bodyschema_core::kinematics::JointVector;
use bodyschema_core::space::ModelSpace;
use bodyschema_host::config::Problem;
use bodyschema_host::space::AnySpace;
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

type Small = Identifier<AnySpace, 64, 2048, InlineScores<1024>>;

/// Most observations fed to one identifier.
const STEPS: usize = 16;
/// Most motions the exact strategy proposes per test.
const PROPOSALS: usize = 4;
/// Most candidates of the moving arm the exact strategy judges a motion on.
const SAMPLE: usize = 16;

/// `byte` reduced to `0..=max`, or `beyond` (out of the core's range) for
/// 255.
fn bounded(byte: u8, max: usize, beyond: usize) -> usize {
    if byte == u8::MAX {
        beyond
    } else {
        usize::from(byte) % (max + 1)
    }
}

/// arm4 ships embedded; gantry6 (a prismatic module) is read from the
/// repository's configs/.
const PROBLEMS: [&str; 3] = [
    "embedded:arm4-order.toml",
    concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/gantry6-order.toml"),
    concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/gantry6-axes.toml"),
];

fn problems() -> &'static Vec<Problem> {
    static LOADED: OnceLock<Vec<Problem>> = OnceLock::new();
    LOADED.get_or_init(|| {
        PROBLEMS
            .iter()
            .map(|name| Problem::load(name).expect("a shipped config loads"))
            .collect()
    })
}

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn byte(&mut self) -> Option<u8> {
        let (&first, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(first)
    }

    fn f32(&mut self) -> Option<f32> {
        let mut bytes = [0u8; 4];
        for b in &mut bytes {
            *b = self.byte()?;
        }
        Some(f32::from_le_bytes(bytes))
    }

    fn u64(&mut self) -> Option<u64> {
        let mut bytes = [0u8; 8];
        for b in &mut bytes {
            *b = self.byte()?;
        }
        Some(u64::from_le_bytes(bytes))
    }
}

fuzz_target!(|input: &[u8]| {
    let mut bytes = Bytes(input);
    let Some(choice) = bytes.byte() else {
        return;
    };
    let Some(problem) = problems().get(usize::from(choice % 3)) else {
        return;
    };
    let rule = if choice & 0x10 == 0 {
        StopRule::Truth
    } else {
        StopRule::Confident
    };
    let Ok(mut params) = problem.params(rule) else {
        return;
    };
    params.strategy = if choice & 0x20 == 0 {
        Strategy::Exact
    } else {
        Strategy::Paper
    };
    params.exact.proposals = PROPOSALS;
    params.exact.sample = SAMPLE;
    // Parameter overrides, each present if its flag bit is set.
    let Some(overrides) = bytes.byte() else {
        return;
    };
    let mut set = |bit: u8, apply: &mut dyn FnMut(&mut Bytes<'_>) -> Option<()>| {
        if overrides & (1 << bit) != 0 {
            apply(&mut bytes)
        } else {
            Some(())
        }
    };
    let applied = (|| {
        set(0, &mut |b| {
            let family = usize::from(b.byte()? % 4);
            params.evolution.children_per_parent = family;
            params.population = (family + 1) * usize::from(b.byte()? % 24);
            Some(())
        })?;
        set(1, &mut |b| {
            params.selection.step_size = b.f32()?;
            Some(())
        })?;
        set(2, &mut |b| {
            params.tests_per_iteration = u32::from(b.byte()? % 12);
            params.max_iterations = u32::from(b.byte()? % 6);
            params.confirm_tests = u32::from(b.byte()? % 20);
            Some(())
        })?;
        set(3, &mut |b| {
            params.selection.proposals = usize::from(b.byte()? % 12);
            params.selection.samples = usize::from(b.byte()? % 12);
            params.selection.judges = usize::from(b.byte()?);
            params.selection.path_checks = usize::from(b.byte()? % 12);
            Some(())
        })?;
        set(4, &mut |b| {
            params.exact.flip_probability = b.f32()?;
            params.exact.confidence = b.f32()?;
            Some(())
        })?;
        set(5, &mut |b| {
            params.exact.proposals = bounded(b.byte()?, PROPOSALS, MAX_PROPOSALS + 1);
            params.exact.sample = bounded(b.byte()?, SAMPLE, MAX_SAMPLE + 1);
            params.exact.patience = u32::from(b.byte()? % 40);
            params.exact.barren_patience = u32::from(b.byte()? % 40);
            params.exact.check_spacing = b.f32()?;
            Some(())
        })?;
        set(6, &mut |b| {
            params.evolution.seed_probability = b.f32()?;
            params.evolution.max_redraws = u32::from(b.byte()?);
            params.evolution.tournament = usize::from(b.byte()?);
            Some(())
        })
    })();
    if applied.is_none() {
        return;
    }
    let Some(seed) = bytes.u64() else {
        return;
    };
    let setup = &problem.setup;
    let truth = (choice & 0x40 != 0)
        .then(|| problem.space.unrank(u128::from(seed) % problem.space.size()))
        .flatten();
    let Ok(identifier) = Small::new(
        setup.robot.clone(),
        setup.world.clone(),
        problem.space.clone(),
        params,
        setup.start,
        seed,
        truth,
    )
    .map(Box::new) else {
        return;
    };
    let mut identifier = identifier;
    let modules = setup.robot.module_count();
    for _ in 0..STEPS {
        let Some(step) = bytes.byte() else {
            break;
        };
        let target = match identifier.next_action() {
            Action::Finished(outcome) => {
                assert!(problem.space.rank(&outcome.fittest).is_some());
                break;
            }
            Action::MoveTo(target) => target,
        };
        assert!(setup.robot.within_limits(&target), "{target:?}");
        let collided = step & 1 == 1;
        let reading = match (step >> 1) & 3 {
            0 => target,
            1 => setup.start,
            2 => {
                let values: Option<Vec<f32>> = (0..modules).map(|_| bytes.f32()).collect();
                let Some(reading) = values.and_then(|v| JointVector::from_slice(&v)) else {
                    break;
                };
                reading
            }
            _ => {
                let _ = identifier.observe(collided, &target);
                target
            }
        };
        let _ = identifier.observe(collided, &reading);
    }
    let outcome = identifier.outcome();
    assert!(problem.space.rank(&outcome.fittest).is_some());
});
