//! What the master prints comes partly from FMUs: names, descriptions and log messages
//! of files anyone may have written. Control characters in them would reach the terminal
//! raw (an escape sequence in a variable's description can retitle or clear it), so
//! every such text goes through [`escape_controls`] on its way out.

use std::borrow::Cow;

/// `text` with every control character (C0, DEL, C1) written as `\u{..}`; `keep_newlines`
/// keeps `\n` and `\t` for multi-line output whose layout is ours.
pub fn escape_controls(text: &str, keep_newlines: bool) -> Cow<'_, str> {
    let escaped = |c: char| c.is_control() && !(keep_newlines && (c == '\n' || c == '\t'));
    if !text.chars().any(escaped) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if escaped(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::escape_controls;

    #[test]
    fn escapes_terminal_sequences_and_keeps_plain_text() {
        assert_eq!(escape_controls("speed [m/s]", false), "speed [m/s]");
        assert_eq!(
            escape_controls("\u{1b}]0;pwned\u{7}\u{1b}[2J", false),
            "\\u{1b}]0;pwned\\u{7}\\u{1b}[2J"
        );
        assert_eq!(escape_controls("a\nb\tc\u{9b}", true), "a\nb\tc\\u{9b}");
        assert_eq!(escape_controls("a\nb", false), "a\\u{a}b");
    }
}
