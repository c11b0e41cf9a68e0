//! Code shared by the test binaries (and, through `#[path]`, the examples).

// Each test binary uses a part of the support code only.
#![allow(dead_code)]

pub mod cavity;
pub mod jet;
