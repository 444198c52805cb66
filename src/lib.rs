//! whipple: a batch design-space explorer for the self-stability of bicycles.
//!
//! The engine: bicycle descriptions ([`bike`]), the linearized benchmark equations ([`linear`]),
//! polynomials and their real roots ([`poly`]), exact stable speeds ([`stability`]) and eigenvalues
//! ([`eigen`]). It never prints and never reads the terminal or the environment.

#![deny(clippy::print_stdout, clippy::print_stderr)]
#![warn(missing_docs)]

pub mod bike;
pub mod eigen;
pub mod linear;
pub mod poly;
pub mod stability;
