//! The integration tests: one binary (matklad), one module per subject.

mod architecture;
mod benchmark;
mod bicycleparameters;
mod bike;
mod bounds;
mod cli;
mod finish;
mod fuzz;
mod hostile;
mod import;
mod integrity;
mod labels;
mod margins;
mod plot;
mod properties;
mod readme;
mod sensitivity;
mod study;
mod support;
