//! Reading a user's input files: a regular file (not `/dev/zero`, a FIFO or a folder), its size
//! capped before and while it is read, so no file can make a run read until memory runs out.

use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest CSV read (`stats`, stage files, replays): a results file of 10^6 rows is about 100 MiB.
pub const MAX_CSV_BYTES: u64 = 1 << 30;
/// Largest scene file: a scene of the most humans allowed is a few kilobytes.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Why an input file was not read; each names the file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read {path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{0}: is not a regular file (a device, FIFO or folder); name a file")]
    NotAFile(PathBuf),
    #[error("{path}: more than {max} bytes; a {what} is at most {max} bytes")]
    TooLarge { path: PathBuf, max: u64, what: &'static str },
    #[error("{0}: is not UTF-8 text; save it as UTF-8")]
    NotText(PathBuf),
}

/// The bytes of `path`, a regular file of at most `max` bytes (`what` it should be, for the
/// message). Symbolic links to a regular file are followed.
pub fn read_input(path: &Path, max: u64, what: &'static str) -> Result<Vec<u8>, InputError> {
    let io = |cause| InputError::Io { path: path.to_path_buf(), cause };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(InputError::NotAFile(path.to_path_buf()));
    }
    let too_large = || InputError::TooLarge { path: path.to_path_buf(), max, what };
    if meta.len() > max {
        return Err(too_large());
    }
    // Capped while read too: a file may grow after its size was looked at.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path).and_then(|f| f.take(max + 1).read_to_end(&mut bytes)).map_err(io)?;
    if bytes.len() as u64 > max {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text; a byte-order mark some editors write is not part of the text.
pub fn read_input_text(path: &Path, max: u64, what: &'static str) -> Result<String, InputError> {
    let text = String::from_utf8(read_input(path, max, what)?)
        .map_err(|_| InputError::NotText(path.to_path_buf()))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}
