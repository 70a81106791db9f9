//! The paper (Joe 1989): insertion order (§5), face configurations and the
//! transformation procedure (§3, §5), the local optimality criteria (§2, §6),
//! stack S and TRSPH1/2/3, TRMMSA1/2/3 and the improvement by flips (§4, §6,
//! MSA3a), and the test problems P1–P12 of §7.

pub(crate) mod configuration;
pub(crate) mod criteria;
pub mod hash_table;
pub(crate) mod improve;
pub(crate) mod order;
pub mod problems;
pub(crate) mod stack;
pub(crate) mod trsph;
