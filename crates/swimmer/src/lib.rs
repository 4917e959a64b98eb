//! A self-propelled carangiform fish on top of the `flow` solver (paper Sec. II, the direct method).
//!
//! Lengths in the kinematics are in body lengths and times in seconds unless a name says otherwise;
//! the swimming run works in SI (metres, seconds, kilograms per unit depth in 2D).

pub mod filter;
