//! Streaming writers for grasp records (FORMATS.md "Grasp records").
//!
//! Records are written as they are produced, through a buffered writer, so memory stays
//! flat however many there are.

mod records;

pub use records::{PatchShape, RecordFormat, RecordKind, RecordShape, RecordWriter};
