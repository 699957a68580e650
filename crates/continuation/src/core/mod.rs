//! The family-independent core: the pseudo-arclength driver ([`palc`]) with its settings,
//! observers and detection-and-location engine, the inner product of its arclength
//! ([`arclength`]), dense linear algebra ([`linalg`]) and the typed
//! errors ([`error`]).

pub mod arclength;
pub mod error;
pub mod linalg;
pub mod palc;
