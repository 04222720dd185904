//! Streaming writers for grasp records (FORMATS.md "Grasp records").
//!
//! Records are written as they are produced, through a buffered writer, so memory stays
//! flat however many there are; [`BackgroundWriter`] moves the system calls to a thread
//! of their own.

mod background;
mod records;

pub use background::BackgroundWriter;

pub use records::{PatchShape, RecordFormat, RecordKind, RecordShape, RecordWriter};
