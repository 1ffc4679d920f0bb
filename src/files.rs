//! Reading input files with a size limit: a URDF, sidecar, hold set or scenario larger than
//! its limit (or an endless device such as `/dev/zero`) is refused after at most the limit
//! plus one byte has been read, never read whole.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest URDF read (bytes): 64 MiB.
pub const MAX_URDF_BYTES: u64 = 64 << 20;
/// The largest sidecar, hold set or scenario read (bytes): 16 MiB.
pub const MAX_YAML_BYTES: u64 = 16 << 20;

/// The bytes of `path`, at most `limit` of them; `what` names the file's role in errors.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened or read; [`Error::InvalidInput`] when it is
/// larger than `limit`.
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(Error::invalid(
            format!("{what} {}", path.display()),
            format!(
                "is larger than the maximum of {} MiB (not read further)",
                limit >> 20
            ),
        ));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
///
/// # Errors
/// As [`read_bounded`]; [`Error::InvalidInput`] for text that is not UTF-8.
pub fn read_text(path: &Path, limit: u64, what: &str) -> Result<String> {
    String::from_utf8(read_bounded(path, limit, what)?).map_err(|e| {
        Error::invalid(
            format!("{what} {}", path.display()),
            format!("is not UTF-8 text ({e})"),
        )
    })
}
