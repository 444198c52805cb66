//! whipple: a batch design-space explorer for the self-stability of bicycles.
//!
//! The engine: bicycle descriptions ([`bike`]), the linearized benchmark equations ([`linear`]),
//! polynomials and their real roots ([`poly`]), derived quantities of a design ([`derived`]) and
//! the expressions of constraints and objectives ([`expr`]), exact stable speeds ([`stability`]) and eigenvalues
//! ([`eigen`]), the control view: state space, transfer functions, the weave's period and phase
//! lag ([`control`]); study files ([`study`]), the parallel, resumable runner ([`run`]) and its tables
//! ([`output`]), and pictures ([`plot`]). It never prints and never reads the terminal or the
//! environment.

#![deny(clippy::print_stdout, clippy::print_stderr)]
#![warn(missing_docs)]

pub mod analysis;
pub mod ball;
pub mod benchmark;
pub mod bike;
pub mod charpoly;
pub mod control;
pub mod derived;
pub mod doc;
pub mod dual;
pub mod eigen;
pub mod exact;
pub mod expr;
pub mod grid;
pub mod linear;
pub mod nonlinear;
pub mod output;
pub mod plot;
pub mod poly;
pub mod run;
pub mod sampling;
pub mod stability;
pub mod study;
