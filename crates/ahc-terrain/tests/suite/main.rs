//! Integration tests of `ahc-terrain`, one binary with one module per concept.

mod common;
mod config;
mod curriculum;
mod determinism;
mod discrete;
mod eval;
mod grid;
mod heightfield;
mod hurdle;
mod png_out;
mod slope;
