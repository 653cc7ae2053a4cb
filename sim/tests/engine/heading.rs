//! Wave headings between the database's: the interpolated excitation against a direct
//! solve at the intermediate heading (docs/seas.md "Headings").

use num_complex::Complex64;
use sim::bem::database::HydroDatabase;
use sim::model::{BuildModel, ModelFile, ModelSpec};
use sim::platform::simulate::{HeadingWeights, heading_weights};

/// Database heading step of a campaign envelope [deg] (`proto::envelope::HEADING_STEP_DEG`).
const STEP_DEG: f64 = proto::envelope::HEADING_STEP_DEG;
/// Heading of the bracketing pair's lower end [deg]: off the symmetry plane, so that
/// every DOF is excited.
const LOWER_DEG: f64 = 20.0;
/// The energetic band of the envelope's seas (Tp 6–14 s: peaks 0.45–1.05 rad/s)
/// [rad/s].
const WAVE_BAND_RAD_S: (f64, f64) = (0.3, 1.2);
/// Largest interpolation error at the database step, in the wave band, as a fraction
/// of each DOF's largest excitation over the band. Linear interpolation errs by
/// `(Δβ/2)²/2 · |∂²X/∂β²|`; measured at twice the step it is about 2 %, so at the step
/// about 0.5 %.
const BAND_TOLERANCE: f64 = 0.01;
/// The same over the whole database band (to 2 rad/s), where the sea carries little
/// energy.
const FULL_TOLERANCE: f64 = 0.02;
/// Halving the step must cut the error by at least this (second order: 4).
const MIN_CONVERGENCE_RATIO: f64 = 3.0;

fn excitation(db: &HydroDatabase, i: usize, h: &HeadingWeights) -> [Complex64; 6] {
    let (a, b) = (&db.excitation[i][h.lower], &db.excitation[i][h.upper]);
    std::array::from_fn(|j| h.blend(a[j], b[j]))
}

/// Worst errors per DOF (wave band, whole band) of interpolating between headings
/// `LOWER_DEG` and `LOWER_DEG + step_deg` at their midpoint, against a direct solve.
fn midpoint_errors(spec: &ModelSpec, step_deg: f64) -> ([f64; 6], [f64; 6]) {
    let lower = LOWER_DEG.to_radians();
    let upper = (LOWER_DEG + step_deg).to_radians();
    let middle = (LOWER_DEG + step_deg / 2.0).to_radians();
    let (pair, _) = spec.database_for(&[lower, upper], None).unwrap();
    let (direct, _) = spec.database(middle, None).unwrap();
    let weights = heading_weights(&pair, middle).unwrap();
    assert_eq!((weights.lower, weights.upper), (0, 1));
    assert!((weights.weight - 0.5).abs() < 1e-9);
    let in_band = |w: f64| (WAVE_BAND_RAD_S.0..=WAVE_BAND_RAD_S.1).contains(&w);
    let mut worst_band = [0.0f64; 6];
    let mut worst_full = [0.0f64; 6];
    for dof in 0..6 {
        let peak = |band: bool| {
            (0..direct.omegas.len())
                .filter(|&i| !band || in_band(direct.omegas[i]))
                .map(|i| direct.excitation[i][0][dof].norm())
                .fold(0.0, f64::max)
        };
        let (scale_band, scale_full) = (peak(true), peak(false));
        for i in 0..direct.omegas.len() {
            let err = (excitation(&pair, i, &weights)[dof] - direct.excitation[i][0][dof]).norm();
            if in_band(direct.omegas[i]) {
                worst_band[dof] = worst_band[dof].max(err / scale_band);
            }
            worst_full[dof] = worst_full[dof].max(err / scale_full);
        }
    }
    (worst_band, worst_full)
}

#[test]
fn headings_select_or_bracket_and_refuse_the_rest() {
    let spec = ModelSpec::oc4_coarse();
    let (lower, upper) = (LOWER_DEG.to_radians(), (LOWER_DEG + STEP_DEG).to_radians());
    let (pair, _) = spec.database_for(&[lower, upper], None).unwrap();
    assert_eq!(
        heading_weights(&pair, upper).unwrap(),
        HeadingWeights::on(1)
    );
    let quarter = heading_weights(&pair, lower + 0.25 * (upper - lower)).unwrap();
    assert!((quarter.weight - 0.25).abs() < 1e-9);
    let outside = heading_weights(&pair, (LOWER_DEG - 1.0).to_radians()).unwrap_err();
    assert!(outside.to_string().contains("not covered"), "{outside}");
}

#[test]
fn excitation_between_database_headings_converges_to_a_direct_solve() {
    let spec = ModelSpec::oc4_coarse();
    let (band, full) = midpoint_errors(&spec, STEP_DEG);
    let (band2, _) = midpoint_errors(&spec, 2.0 * STEP_DEG);
    let round = |e: [f64; 6]| e.map(|x| (x * 1e4).round() / 1e4);
    eprintln!(
        "heading interpolation at mid-step: step {STEP_DEG}° wave band {:?}, full band {:?}; step {}° wave band {:?}",
        round(band),
        round(full),
        2.0 * STEP_DEG,
        round(band2)
    );
    for dof in 0..6 {
        assert!(band[dof] < BAND_TOLERANCE, "DOF {dof}: {band:?}");
        assert!(full[dof] < FULL_TOLERANCE, "DOF {dof}: {full:?}");
        // Second-order convergence where the error is above round-off.
        if band2[dof] > 1e-3 {
            assert!(
                band2[dof] / band[dof] > MIN_CONVERGENCE_RATIO,
                "DOF {dof}: {band2:?} → {band:?}"
            );
        }
    }
}
