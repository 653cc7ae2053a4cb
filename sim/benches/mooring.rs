//! Mooring benchmarks: 200 s of prescribed 5 m / 10 s surge for the three OC4 lines.
//!
//! Run with `cargo bench -p moorfarm-sim --bench mooring`. Line construction (catenary
//! and the Newton static equilibrium) is setup, outside the timed part. Divan runs on
//! one thread.

use sim::mooring::{DynamicMooring, LumpedLineParams, MooringSystem};
use sim::motion::{Dof, SinusoidalMotion};
use sim::pose::Pose;

/// Simulated time of one run [s].
const DURATION_S: f64 = 200.0;
/// Output step [s].
const OUTPUT_DT_S: f64 = 0.05;

fn main() {
    divan::main();
}

fn lines(segments: usize) -> DynamicMooring {
    let params = LumpedLineParams {
        segments,
        ..LumpedLineParams::default()
    };
    // The OC4 default is a valid model: construction cannot fail.
    DynamicMooring::at_rest(&MooringSystem::oc4_intact(), &Pose::default(), params)
        .unwrap_or_else(|e| panic!("OC4 lines: {e}"))
}

fn run(mut lines: DynamicMooring) -> f64 {
    let motion = SinusoidalMotion {
        dof: Dof::Surge,
        amplitude: 5.0,
        period_s: 10.0,
        base: Pose::default(),
    };
    let steps = (DURATION_S / OUTPUT_DT_S).round() as usize;
    let mut peak = 0.0_f64;
    for k in 1..=steps {
        lines
            .step_to(k as f64 * OUTPUT_DT_S, &|t| motion.at(t))
            .unwrap_or_else(|e| panic!("diverged: {e}"));
        peak = peak.max(lines.fairlead_tensions_n()[1]);
    }
    peak
}

/// 200 s of surge for the three lines with N segments each.
#[divan::bench(args = [20, 40, 80], sample_count = 10, sample_size = 1)]
fn surge_200s_three_lines(bencher: divan::Bencher, segments: usize) {
    bencher.with_inputs(|| lines(segments)).bench_values(run);
}

/// Building the three lines at rest (catenary + Newton equilibrium).
#[divan::bench(args = [20, 80])]
fn lines_at_rest(segments: usize) -> DynamicMooring {
    lines(segments)
}

/// Quasi-static loads and the 6×6 stiffness by central differences.
#[divan::bench]
fn stiffness_matrix_oc4() -> sim::math::Mat6 {
    MooringSystem::oc4_intact()
        .stiffness_matrix(&Pose::default())
        .unwrap_or_else(|e| panic!("{e}"))
}
