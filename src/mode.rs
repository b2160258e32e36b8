//! The loading modes of a strike-slip system: the vocabulary the datasets, the DEM and the
//! reports share (the DEM does not depend on the dataset layer for it).

use serde::{Deserialize, Serialize};

/// Loading mode of the strike-slip system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Pure strike-slip.
    Pss,
    /// Transtension (divergent).
    Transtension,
    /// Transpression (convergent).
    Transpression,
}

impl Mode {
    /// Every allowed spelling, in schema order.
    pub const NAMES: &'static [&'static str] = &["pss", "transtension", "transpression"];

    /// The CSV spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            Mode::Pss => "pss",
            Mode::Transtension => "transtension",
            Mode::Transpression => "transpression",
        }
    }

    /// Parse the CSV spelling (case-insensitive, surrounding blanks ignored).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "pss" => Some(Mode::Pss),
            "transtension" => Some(Mode::Transtension),
            "transpression" => Some(Mode::Transpression),
            _ => None,
        }
    }
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back() {
        for n in Mode::NAMES {
            assert_eq!(Mode::parse(n).unwrap().as_str(), *n);
            assert_eq!(
                Mode::parse(&format!(" {} ", n.to_uppercase()))
                    .unwrap()
                    .as_str(),
                *n
            );
        }
        assert_eq!(Mode::parse("strike-slip"), None);
    }
}
