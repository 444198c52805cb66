//! The integration tests: one binary (matklad), one module per subject.

mod architecture;
mod benchmark;
mod bicycleparameters;
mod bike;
mod bounds;
mod cli;
mod constraints;
mod derived;
mod design;
mod finish;
mod fuzz;
mod hostile;
mod hostile_search;
mod import;
mod integrity;
mod labels;
mod margins;
mod plot;
mod properties;
mod readme;
mod sampling;
mod search;
mod sensitivity;
mod shipped;
mod study;
mod support;
