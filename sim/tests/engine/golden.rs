//! Bit-for-bit reproducibility of campaign traces.
//!
//! The worker's path for one case — the model file (here the smoke preset's coarse
//! OC4 model), its hydrodynamic database, the case's sea (shared or per-case wave
//! train, with and without current) and the time-domain run — must give the same
//! trace bytes as the code that recorded the digests below. Refactoring the engine
//! (splitting the time-domain loop into stages, moving types between crates) is
//! behaviour-preserving only if these stay equal; a deliberate physics change updates
//! them in the same commit and says why.
//!
//! The digests were recorded from the engine as of commit 8ac05ee (before the
//! time-domain loop was cut into stages). They are SHA-256 of `Trace::to_bytes()` (the binary trace format of
//! `proto::trace`). The BEM solve is deterministic regardless of the thread count:
//! frequencies are solved in parallel, each one sequentially (see `sim::bem::solver`).

use proto::{CaseKind, Reductions, SeaState, SimSettings, WaveSeeds};
use sha2::{Digest, Sha256};
use sim::model::{BuildModel, ModelFile, ModelSpec};
use sim::platform::simulate::{IntegrationParameters, SeaInput, simulate};

/// Length of each recorded case [s]: past the 20 s wave ramp, short enough for CI.
const GOLDEN_DURATION_S: f64 = 30.0;

/// The smoke preset's model: OC4 with 8 m panels and 20 frequencies.
fn smoke_model() -> ModelSpec {
    ModelSpec::oc4_coarse()
}

/// One recorded case: its damage, its design position, the campaign sea and the digest.
struct Golden {
    fractions: [f64; 3],
    kind: CaseKind,
    index: u32,
    sea: SeaState,
    sha256: &'static str,
}

fn goldens() -> Vec<Golden> {
    let per_case = SeaState {
        seeds: WaveSeeds::PerCase,
        ..SeaState::default()
    };
    let current = SeaState {
        heading_deg: 30.0,
        current_m_s: 0.5,
        current_heading_deg: 10.0,
        ..per_case
    };
    vec![
        Golden {
            fractions: [0.0, 0.0, 0.0],
            kind: CaseKind::Grid,
            index: 0,
            sea: SeaState::default(),
            sha256: "100a278b37c1dd7247e05c0d373b124b506c5af8b7f2547f86d0bc4c5d85dd75",
        },
        Golden {
            fractions: [0.0, 0.7, 0.0],
            kind: CaseKind::Grid,
            index: 5,
            sea: per_case,
            sha256: "ae58d3f5c6254837ce673b2e1003e5883751d5cba61d509ac768dc09ea436d64",
        },
        Golden {
            fractions: [0.3, 0.0, 0.8],
            kind: CaseKind::Lhs,
            index: 2,
            sea: current,
            sha256: "563566434639b7603d666e90ce83fc31fb16c889bee97a29ee1a9171df16d57f",
        },
    ]
}

#[test]
fn campaign_traces_are_bit_identical_to_the_recorded_ones() {
    let spec = smoke_model();
    let settings = SimSettings {
        duration_s: GOLDEN_DURATION_S,
        ..SimSettings::default()
    };
    let mut got = Vec::new();
    for g in goldens() {
        let sea = g.sea.for_case(g.kind, g.index);
        let model = spec
            .build(
                sea.heading_deg.to_radians(),
                settings.segments as usize,
                None,
            )
            .unwrap();
        let reductions = Reductions::from_fractions(g.fractions).unwrap();
        let trace = simulate(
            &model,
            &reductions,
            &SeaInput::from_state(&sea),
            &IntegrationParameters::from(&settings),
        )
        .unwrap();
        let digest = format!("{:x}", Sha256::digest(trace.to_bytes()));
        got.push((g.sha256, digest));
    }
    for (i, (want, digest)) in got.iter().enumerate() {
        assert_eq!(want, digest, "case {i}: trace bytes changed (all: {got:?})");
    }
}
