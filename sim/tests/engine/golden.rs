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
//! The digests were recorded from the engine as of the commits that solved the BEM with
//! the hull's whole D3 group: the OC4 mesh made exactly three-fold symmetric (its offset
//! columns moved by up to 5e-6 m), the wave-term table's interpolation weights from
//! reciprocals and its singular part's distance as `sqrt(r² + z²)`, the Rankine limits
//! in real arithmetic — deliberate changes of the database's last digits, which
//! `bash sim/reference/case_before_after.sh` shows in every channel. Before, from the
//! commit that made the lines' internal and seabed damping implicit, and before that
//! from commit 8ac05ee. They are SHA-256 of `Trace::to_bytes()` (the binary trace
//! format of `proto::trace`). The BEM solve is deterministic regardless of the thread
//! count: frequencies, and a frequency's irreducible parts, are solved in parallel,
//! each one sequentially (see `sim::bem::solver`).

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
            sha256: "b2cf5cc9efd6d8d34ad87cd61766663a3a7cf15e6f730e2fe4282730e7740f4d",
        },
        Golden {
            fractions: [0.0, 0.7, 0.0],
            kind: CaseKind::Grid,
            index: 5,
            sea: per_case,
            sha256: "62164ee8e941c15bcc570d2d26bfe1d55b6f6099994c25922058c22826ab214b",
        },
        Golden {
            fractions: [0.3, 0.0, 0.8],
            kind: CaseKind::Lhs,
            index: 2,
            sea: current,
            sha256: "718cb982827d82d8b3f48c5e3f413aec06d25a3d9c2b274c258d9c0b605ed825",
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
