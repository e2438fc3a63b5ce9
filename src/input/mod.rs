//! A user's input files, read safely: [`file`] reads only regular files, capped in size before
//! and while they are read; [`csv`] is the one CSV reader (RFC 4180, by the `csv` crate).

pub mod csv;
pub mod file;

pub use file::{InputError, MAX_CSV_BYTES, MAX_SCENE_BYTES, read_input, read_input_text};
