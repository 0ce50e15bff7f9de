//! The commit this `acrl` was built from (`gpu-sweep/build.rs`), as `acrl
//! --version`, each sweep's `timing.json` and each report's provenance
//! name it, and the same for commits that other files record.
//!
//! A commit is written as one token: its short hash (`9bd2473`,
//! `0b5578f12ab3`), with `+changes` when the binary's sources had
//! uncommitted changes, `+unchecked` when git could not say, or `unknown`
//! when the binary was not built from a git checkout.

use serde_json::{Value, json};

/// This binary's commit token (`gpu-sweep/build.rs`).
pub const THIS_BUILD: &str = env!("ACRL_COMMIT_ID");

/// The commit an acrl binary was built from.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct BuildCommit {
    /// Its short hash; `None`: unknown (not built from a git checkout).
    pub hash: Option<String>,
    /// Whether its sources had uncommitted changes; `None`: not known.
    pub changes: Option<bool>,
}

impl BuildCommit {
    /// This binary's.
    pub fn this_build() -> Self {
        Self::parse(THIS_BUILD).expect("build.rs writes a valid token")
    }

    /// Parses a token (`HASH`, `HASH+changes`, `HASH+unchecked`,
    /// `unknown`; HASH 4 to 40 hex digits); `None` if it is none of these.
    pub fn parse(token: &str) -> Option<Self> {
        if token == "unknown" {
            return Some(Self {
                hash: None,
                changes: None,
            });
        }
        let (hash, changes) = match token.split_once('+') {
            None => (token, Some(false)),
            Some((h, "changes")) => (h, Some(true)),
            Some((h, "unchecked")) => (h, None),
            Some(_) => return None,
        };
        let hex = hash.bytes().all(|b| b.is_ascii_hexdigit());
        (hex && (4..=40).contains(&hash.len())).then(|| Self {
            hash: Some(hash.to_owned()),
            changes,
        })
    }

    /// The token [`BuildCommit::parse`] reads.
    pub fn token(&self) -> String {
        match (&self.hash, self.changes) {
            (None, _) => "unknown".into(),
            (Some(h), Some(false)) => h.clone(),
            (Some(h), Some(true)) => format!("{h}+changes"),
            (Some(h), None) => format!("{h}+unchecked"),
        }
    }

    /// In words, for report.md: `` commit `9bd2473` ``, with what is known
    /// of its sources.
    pub fn describe(&self) -> String {
        match (&self.hash, self.changes) {
            (None, _) => "an unknown commit (a binary not built from a git checkout)".into(),
            (Some(h), Some(false)) => format!("commit `{h}`"),
            (Some(h), Some(true)) => {
                format!("commit `{h}` with uncommitted changes to its sources")
            }
            (Some(h), None) => format!(
                "commit `{h}` (whether its sources had uncommitted changes was not recorded)"
            ),
        }
    }

    /// As findings.json writes it: `{"acrl_commit": HASH or null,
    /// "uncommitted_changes": true, false or null}`.
    pub fn json(&self) -> Value {
        json!({ "acrl_commit": self.hash, "uncommitted_changes": self.changes })
    }
}

#[cfg(test)]
mod tests {
    use super::BuildCommit;

    #[test]
    fn tokens_read_back() {
        for t in [
            "unknown",
            "9bd2473",
            "9bd2473+changes",
            "0b5578f12ab3+unchecked",
        ] {
            assert_eq!(BuildCommit::parse(t).unwrap().token(), t);
        }
        let dirty = BuildCommit::parse("9bd2473+changes").unwrap();
        assert_eq!(dirty.hash.as_deref(), Some("9bd2473"));
        assert_eq!(dirty.changes, Some(true));
        for bad in [
            "",
            "9bd",
            "9bd2473+",
            "9bd2473+dirty",
            "xyz1234",
            "unknown+changes",
        ] {
            assert_eq!(BuildCommit::parse(bad), None, "{bad}");
        }
        // This build's own token is one of them.
        assert_eq!(BuildCommit::this_build().token(), super::THIS_BUILD);
    }
}
