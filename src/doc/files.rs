//! Reading the text of a bike, rider or study file safely ([`read_text`]), and showing text from a
//! file without its control characters ([`visible_controls`]).

use std::path::Path;

/// The largest bike, rider or study file whipple reads (64 MB): a larger file is an error, not a
/// read until memory runs out.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// The text of a bike, rider or study file, read with the checks that keep a read from hanging or
/// exhausting memory: only a regular file is read (a FIFO, a device such as `/dev/zero`, a
/// directory or a socket is refused before it is opened), and at most [`MAX_FILE_BYTES`].
///
/// # Errors
///
/// The operating system's error, or one of kind `InvalidInput` that says what the path is (`it is
/// a FIFO, not a regular file`) or that the file is too large. The caller adds the path.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let refuse = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, m);
    let kind = |t: std::fs::FileType| {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt as _;
            if t.is_fifo() {
                return "a FIFO (named pipe)";
            } else if t.is_char_device() {
                return "a character device";
            } else if t.is_block_device() {
                return "a block device";
            } else if t.is_socket() {
                return "a socket";
            }
        }
        if t.is_dir() {
            "a directory"
        } else {
            "something else"
        }
    };
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(format!(
            "it is {}, not a regular file",
            kind(meta.file_type())
        )));
    }
    let too_large = || {
        refuse(format!(
            "the file is larger than {} MB, the limit for bike, rider and study files",
            MAX_FILE_BYTES / (1024 * 1024)
        ))
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_large());
    }
    read_bounded(std::fs::File::open(path)?, MAX_FILE_BYTES).map_err(|e| match e.kind() {
        std::io::ErrorKind::FileTooLarge => too_large(),
        _ => e,
    })
}

/// The text read from `r` (an open file), at most `limit` bytes: more is an error of kind
/// `FileTooLarge`, not a read until memory runs out.
///
/// # Errors
///
/// The reading error, `InvalidData` for text that is not UTF-8, or `FileTooLarge`.
pub fn read_bounded(r: impl std::io::Read, limit: u64) -> std::io::Result<String> {
    use std::io::Read as _;
    let mut text = String::new();
    r.take(limit.saturating_add(1)).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!("the file is larger than {} MB", limit / (1024 * 1024)),
        ));
    }
    Ok(text)
}

/// `text` with its control characters made visible, for a terminal or a picture: ESC is `\x1b`, BEL
/// `\x07`, DEL `\x7f`, a C1 control `\u{85}`; with `keep_lines`, newlines and tabs stay as they are.
/// Anything else, backslashes included, is unchanged.
pub fn visible_controls(text: &str, keep_lines: bool) -> std::borrow::Cow<'_, str> {
    // Controls, and the bidirectional formatting characters (U+200E/F, U+202A–202E, U+2066–2069,
    // U+061C), which reorder what a terminal shows after them ("Trojan Source").
    let bidi = |c: char| matches!(c, '\u{200e}' | '\u{200f}' | '\u{061c}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
    let escaped =
        |c: char| (c.is_control() && !(keep_lines && matches!(c, '\n' | '\t'))) || bidi(c);
    if !text.chars().any(escaped) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            c if !escaped(c) => out.push(c),
            c if (c as u32) < 0x80 => out.push_str(&format!("\\x{:02x}", c as u32)),
            c => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
        }
    }
    std::borrow::Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_made_visible() {
        assert_eq!(
            visible_controls("a\u{1b}[2J\u{7}b", false),
            "a\\x1b[2J\\x07b"
        );
        assert_eq!(
            visible_controls("a\nb\tc\r\u{85}", false),
            "a\\x0ab\\x09c\\x0d\\u{85}"
        );
        assert_eq!(visible_controls("a\nb\tc\r", true), "a\nb\tc\\x0d");
        // Bidirectional overrides and isolates are shown too, not sent to the terminal.
        assert_eq!(
            visible_controls("bike\u{202e}lmth.exe\u{2066}x\u{2069}", true),
            "bike\\u{202e}lmth.exe\\u{2066}x\\u{2069}"
        );
        assert!(matches!(
            visible_controls("plain \\ é", false),
            std::borrow::Cow::Borrowed("plain \\ é")
        ));
    }

    #[test]
    fn only_regular_files_are_read() {
        let e = read_text(Path::new("/dev/null")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "it is a character device, not a regular file"
        );
        let e = read_text(Path::new("/")).unwrap_err();
        assert_eq!(e.to_string(), "it is a directory, not a regular file");
    }
}
