//! Where in a spec file something is: byte offsets to line numbers, and the
//! dotted key (`grid.alpha_v`) a position belongs to, for error messages.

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
}
