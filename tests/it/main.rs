//! The integration tests: one binary (matklad), one module per subject.

mod benchmark;
mod bike;
mod properties;
mod support;
