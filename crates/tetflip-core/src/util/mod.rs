//! Small deterministic helpers: a seeded generator and a fast hasher.

pub(crate) mod hash;
pub mod rng;
