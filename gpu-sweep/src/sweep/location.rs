//! Where in a spec file something is: byte offsets to line numbers, and the
//! dotted key (`grid.alpha_v`) a position belongs to, for error messages;
//! and how user text is echoed in them: cut to [`MAX_ECHO`] characters.

/// The most characters of user text (a value, a key name) an error message
/// echoes; longer text is cut, with its total length.
pub const MAX_ECHO: usize = 60;

/// The 1-based line holding byte `offset` of `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The dotted key whose value covers byte `offset`: the nearest `[table]`
/// header above it joined with the nearest `key =` at or above its line
/// (after that header). Best effort: dotted keys and inline tables are not
/// followed. `None` when no key is found.
pub fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let mut key: Option<&str> = None;
    for line in text[..line_end].lines().rev() {
        let line = line.trim_start();
        if let Some(rest) = line.strip_prefix('[') {
            let table = rest.split(']').next().unwrap_or("").trim();
            return Some(match key {
                Some(k) => format!("{table}.{k}"),
                None => table.to_owned(),
            });
        }
        if key.is_none()
            && let Some((lhs, _)) = line.split_once('=')
        {
            let lhs = lhs.trim();
            let bare = !lhs.is_empty()
                && lhs
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if bare {
                key = Some(lhs);
            }
        }
    }
    key.map(str::to_owned)
}

/// The key as written on the line of byte `offset`, when `offset` lies in
/// that line's `key =` part (before its first `=`), trimmed; `None` on a
/// table header, a line without `=`, or in the value. For errors about the
/// key itself (`runsé = 10`), which [`key_at`] would put under the last
/// well-formed key above.
pub fn written_key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = &text[start..end];
    let eq = line.find('=')?;
    let lhs = line[..eq].trim();
    let in_lhs = offset - start <= eq;
    (in_lhs && !lhs.is_empty() && !lhs.starts_with(['[', '#'])).then(|| lhs.to_owned())
}

/// `text` between two `quote` characters, cut to [`MAX_ECHO`] characters:
/// `` `abc` ``, or `` `abc…` (1000000 characters) `` when longer.
pub fn quoted(text: &str, quote: char) -> String {
    let total = text.chars().count();
    if total <= MAX_ECHO {
        return format!("{quote}{text}{quote}");
    }
    let cut: String = text.chars().take(MAX_ECHO).collect();
    format!("{quote}{cut}…{quote} ({total} characters)")
}

/// `message` with every run of text between backticks or double quotes (as
/// toml, serde and our own messages quote user text) cut by [`quoted`]; an
/// unclosed quote runs to the end. Escaped quotes (`\"`) inside double
/// quotes are followed.
pub fn shorten_quoted(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4 * MAX_ECHO));
    let mut rest = message;
    while let Some(open) = rest.find(['`', '"']) {
        let quote = rest[open..].chars().next().unwrap_or('"');
        out.push_str(&rest[..open]);
        let inner = &rest[open + 1..];
        let close = closing_quote(inner, quote);
        out.push_str(&quoted(&inner[..close.unwrap_or(inner.len())], quote));
        rest = close.map_or("", |c| &inner[c + 1..]);
    }
    out.push_str(rest);
    out
}

/// The byte offset of the `quote` that closes `inner` (the text after the
/// opening one), skipping backslash escapes inside double quotes.
fn closing_quote(inner: &str, quote: char) -> Option<usize> {
    let mut escaped = false;
    for (i, c) in inner.char_indices() {
        match c {
            _ if escaped => escaped = false,
            '\\' if quote == '"' => escaped = true,
            c if c == quote => return Some(i),
            _ => {}
        }
    }
    None
}

/// `x` for a message: its shortest round-trip form, or in exponent form
/// (`-1e300`) where that would be long.
pub fn number(x: f64) -> String {
    let plain = x.to_string();
    if plain.len() <= 24 {
        plain
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "task = \"x\"\n[grid]\nalpha_v = [\n  1,\n  -2,\n]\n[length]\nsteps = 3\n";

    #[test]
    fn lines_count_from_one() {
        assert_eq!(line_of(TEXT, 0), 1);
        assert_eq!(line_of(TEXT, TEXT.find("-2").unwrap()), 5);
    }

    #[test]
    fn keys_are_dotted_under_their_table() {
        assert_eq!(key_at(TEXT, 2).as_deref(), Some("task"));
        assert_eq!(
            key_at(TEXT, TEXT.find("-2").unwrap()).as_deref(),
            Some("grid.alpha_v")
        );
        assert_eq!(
            key_at(TEXT, TEXT.find("[length]").unwrap()).as_deref(),
            Some("length")
        );
        assert_eq!(
            key_at(TEXT, TEXT.find("3").unwrap()).as_deref(),
            Some("length.steps")
        );
    }

    #[test]
    fn the_key_as_written_is_found_only_before_the_equals_sign() {
        let text = "runs = 1\nrunsé = 10\n[grid]\nal pha = [1]\n";
        let at = |s: &str| written_key_at(text, text.find(s).unwrap());
        assert_eq!(at("é").as_deref(), Some("runsé"));
        assert_eq!(at("pha").as_deref(), Some("al pha"));
        assert_eq!(at("10"), None);
        assert_eq!(at("[grid]"), None);
    }

    #[test]
    fn long_quoted_text_is_cut_with_its_length() {
        let long = "x".repeat(100);
        assert_eq!(quoted("ab", '`'), "`ab`");
        let cut = quoted(&long, '`');
        assert_eq!(cut, format!("`{}…` (100 characters)", "x".repeat(MAX_ECHO)));
        let msg = format!("invalid type: string \"{long}\\\"y\", expected `i64`");
        let short = shorten_quoted(&msg);
        assert!(short.starts_with("invalid type: string \"xxx"), "{short}");
        assert!(
            short.ends_with("(103 characters), expected `i64`"),
            "{short}"
        );
        assert_eq!(shorten_quoted("unclosed `abc"), "unclosed `abc`");
    }

    #[test]
    fn huge_numbers_are_shown_with_an_exponent() {
        assert_eq!(number(-1.0), "-1");
        assert_eq!(number(0.005), "0.005");
        assert_eq!(number(-1e300), "-1e300");
    }
}
