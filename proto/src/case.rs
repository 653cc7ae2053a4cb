//! One simulation of a campaign: which design it belongs to and its damage.

use serde::{Deserialize, Serialize};

use crate::Reductions;

/// Which part of the design of experiments a case belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    /// Full-factorial grid case: training and validation data (paper: 1,000 cases).
    Grid,
    /// Latin-hypercube case: test data only, never seen in training (paper: 100 cases).
    Lhs,
}

impl CaseKind {
    /// The lowercase name used on the wire, in SQL and in file names.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Grid => "grid",
            Self::Lhs => "lhs",
        }
    }
}

/// One case: its place in the design and the stiffness reductions it simulates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Case {
    /// Grid or Latin-hypercube case.
    pub kind: CaseKind,
    /// Position within its design (0-based, stable for a given design).
    pub index: u32,
    /// Axial-stiffness reductions of lines 1–3.
    pub reductions: Reductions,
}

impl Case {
    /// A stable human-readable label, e.g. `grid-0042`.
    pub fn label(&self) -> String {
        format!("{}-{:04}", self.kind.as_str(), self.index)
    }
}

/// A case of a campaign with its trace, as a dataset lists it: the `cases.json` of a
/// dataset folder (`coordinator export --format dir`, read by the `train` CLI), the
/// cases a training run trains on, the store's done cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// Case id (the coordinator's).
    pub id: i64,
    /// Grid (train/validation) or LHS (test).
    pub kind: CaseKind,
    /// Index within its design.
    pub index: u32,
    /// Reductions of lines 1–3 (fractions).
    pub reductions: [f64; crate::LINE_COUNT],
    /// Seed of the wave train the case was simulated in, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wave_seed: Option<u64>,
    /// The sea state the case was simulated in, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea_state: Option<crate::SeaState>,
    /// Trace file: relative to a dataset folder, or a path the reader can open.
    pub trace: String,
}
