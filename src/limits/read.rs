//! Reading a file no larger than a limit.

use std::io::Read;
use std::path::Path;

use super::docs::group_digits;

/// Read a text file of at most `max_bytes` bytes (invalid UTF-8 is replaced, a leading UTF-8
/// byte-order mark is dropped). A larger file, or a stream that does not end (`/dev/zero`),
/// is refused after reading `max_bytes + 1` bytes, with a message naming the limit.
pub fn read_text(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    let bytes = read_bytes(path, max_bytes)?;
    let text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    };
    Ok(strip_bom(&text).to_string())
}

/// Read a file of at most `max_bytes` bytes; a larger file, or a stream that does not end, is
/// refused as [`read_text`] refuses it.
pub fn read_bytes(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("file is larger than the limit of {} bytes", group_digits(max_bytes)),
        )
    };
    if file.metadata().is_ok_and(|m| m.is_file() && m.len() > max_bytes) {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(max_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(bytes)
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}
