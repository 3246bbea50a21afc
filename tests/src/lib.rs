//! Support for the cross-crate tests: a catalogue of scenes that covers every primitive and
//! operation, a deterministic random source, independent references (surface sampling,
//! exact ray intersections) and the conformance suite that every evaluator backend runs.

pub mod catalogue;
pub mod conformance;
pub mod exact;
pub mod rng;
pub mod scenes;
pub mod surface;
pub mod traced;
