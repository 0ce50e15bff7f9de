//! Names and settings: which of the paper's five algorithms, in which setting.

/// The five algorithms of the paper's empirical study (Section V).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Algorithm {
    /// Actor only: AC with α_v = 0 — no critic, the baseline is 0 (like REINFORCE / OLPOMDP).
    A,
    /// Actor–critic with eligibility traces (Section III-B).
    AC,
    /// AC with the compatible features scaled by σ² (Section IV).
    ACS,
    /// Incremental natural actor–critic (Section III-B).
    INAC,
    /// INAC with the compatible features scaled by σ².
    INACS,
}

impl Algorithm {
    /// All five, in the paper's order.
    pub const ALL: [Algorithm; 5] = [Self::A, Self::AC, Self::ACS, Self::INAC, Self::INACS];

    /// The paper's (and the trace format's) spelling: `A`, `AC`, `AC-S`, `INAC`, `INAC-S`.
    pub fn name(self) -> &'static str {
        match self {
            Self::A => "A",
            Self::AC => "AC",
            Self::ACS => "AC-S",
            Self::INAC => "INAC",
            Self::INACS => "INAC-S",
        }
    }

    /// The accepted spellings, in the paper's order: [`Algorithm::name`] of
    /// each of [`Algorithm::ALL`], for messages that list them.
    pub const NAMES: [&'static str; 5] = ["A", "AC", "AC-S", "INAC", "INAC-S"];

    /// Parses [`Algorithm::name`]'s spelling, exactly: `AC-S`, not `ACS` or
    /// `ac-s` (one spelling everywhere: specs, flags, traces, CSV files).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == s)
    }

    /// Whether the actor follows the natural gradient estimate w (INAC, INAC-S).
    pub fn is_natural(self) -> bool {
        matches!(self, Self::INAC | Self::INACS)
    }

    /// Whether the algorithm learns a critic (all but A).
    pub fn has_critic(self) -> bool {
        !matches!(self, Self::A)
    }

    /// The σ² scaling the paper's Section V uses with this algorithm: both
    /// parts for AC-S and INAC-S, none otherwise.
    pub fn default_sigma_scaling(self) -> crate::policy::SigmaScaling {
        match self {
            Self::ACS | Self::INACS => crate::policy::SigmaScaling::Both,
            _ => crate::policy::SigmaScaling::None,
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The two settings of Section II-A.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Setting {
    /// Continuing task, objective the average reward; γ = 1 and α_r > 0 by the
    /// paper's convention. Traces are never reset.
    AverageReward,
    /// Episodic task from a start state, objective the discounted return;
    /// α_r = 0, traces reset at each episode start, a terminal s′ has zero features.
    StartingState,
}

impl Setting {
    /// The trace format's spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::AverageReward => "average-reward",
            Self::StartingState => "starting-state",
        }
    }

    /// Parses [`Setting::name`]'s spelling.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "average-reward" => Some(Self::AverageReward),
            "starting-state" => Some(Self::StartingState),
            _ => None,
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_exactly_and_only_so() {
        for (a, name) in Algorithm::ALL.into_iter().zip(Algorithm::NAMES) {
            assert_eq!(a.name(), name);
            assert_eq!(Algorithm::from_name(name), Some(a));
        }
        for other in ["ACS", "INACS", "ac", "inac-s", "Ac-S", " AC", "AC "] {
            assert_eq!(Algorithm::from_name(other), None, "{other}");
        }
    }
}
