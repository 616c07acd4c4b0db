//! Experiments built on the engine: each scene builds its particles, drives them and samples
//! only what it needs. [`run`] turns a spec into a report.

pub mod channel;
pub mod collapse;
pub mod hydrostatic;
pub mod oscillatory;
pub mod pipe;
pub mod run;
pub mod slab;
