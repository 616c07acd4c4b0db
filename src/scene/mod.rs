//! Experiments built on the engine: each scene builds its particles, drives them and samples
//! only what it needs.

pub mod channel;
pub mod hydrostatic;
pub mod slab;
