//! rheolab's integration tests, one binary.

mod parity;
