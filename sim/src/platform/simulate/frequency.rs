//! The frequency-domain view of a case: RAOs on the linearised mooring at the static
//! equilibrium, and the mean drift coefficients Newman's approximation needs.

use num_complex::Complex64;

use crate::bem::green::finite::wavenumber;
use crate::math::Mat6;

use super::case_model::damaged_mooring;
use super::equilibrium::static_equilibrium;
use super::excitation::excitation_at;
use super::sea::HeadingWeights;
use super::{CaseModel, SimError};

/// Frequency-domain response amplitude operator at `omega` for heading index 0:
/// `ξ = [−ω²(M + A(ω)) − iωB(ω) + C + K_moor]⁻¹ X(ω)` (potential flow, linearised
/// mooring stiffness at the static equilibrium, no viscous damping), `e^{−iωt}`.
///
/// # Errors
/// The static equilibrium or the mooring stiffness fails; `None`-like singular system
/// is reported as [`SimError::Invalid`].
pub fn frequency_domain_rao(
    model: &CaseModel,
    reductions: &proto::Reductions,
    omega: f64,
) -> Result<[Complex64; 6], SimError> {
    rao_with_stiffness(model, &linear_stiffness(model, reductions)?, omega, 0)
}

/// Hydrostatic-plus-gravity restoring and the linearised mooring stiffness at the
/// static equilibrium on the damaged lines.
fn linear_stiffness(model: &CaseModel, reductions: &proto::Reductions) -> Result<Mat6, SimError> {
    let mooring = damaged_mooring(model, reductions);
    let pose = static_equilibrium(model, &mooring)?;
    let (c, _) = model.restoring();
    Ok(c + mooring.stiffness_matrix(&pose)?)
}

/// The RAO at `omega` for a given total linear stiffness and database heading index.
fn rao_with_stiffness(
    model: &CaseModel,
    stiffness: &Mat6,
    omega: f64,
    heading: usize,
) -> Result<[Complex64; 6], SimError> {
    let w = &model.hydro.omegas;
    let i = w.partition_point(|&x| x <= omega).clamp(1, w.len() - 1);
    let f = ((omega - w[i - 1]) / (w[i] - w[i - 1])).clamp(0.0, 1.0);
    let a = model.hydro.added_mass[i - 1] * (1.0 - f) + model.hydro.added_mass[i] * f;
    let b = model.hydro.damping[i - 1] * (1.0 - f) + model.hydro.damping[i] * f;
    let x = excitation_at(&model.hydro, omega, heading);
    let mut z = nalgebra::Matrix6::<Complex64>::zeros();
    for r in 0..6 {
        for col in 0..6 {
            let real =
                -omega * omega * (model.mass.matrix[(r, col)] + a[(r, col)]) + stiffness[(r, col)];
            z[(r, col)] = Complex64::new(real, -omega * b[(r, col)]);
        }
    }
    let rhs = nalgebra::Vector6::<Complex64>::from_iterator(x);
    let xi = z
        .lu()
        .solve(&rhs)
        .ok_or_else(|| SimError::Invalid("singular frequency-domain impedance".into()))?;
    Ok(std::array::from_fn(|j| xi[j]))
}

/// Mean drift coefficients `D(ω) = (F̄_x, F̄_y, M̄_z)/a²` [N/m², N·m/m²] at the database
/// frequencies for heading index 0: from the database's own mean drift when it has one
/// (WAMIT `.8`/`.9`), else with the body moving with its frequency-domain RAO on the
/// damaged lines (far-field formula of [`crate::bem::drift`]; no yaw moment); empty when
/// the database has neither.
///
/// # Errors
/// As [`frequency_domain_rao`].
pub fn mean_drift_coefficients(
    model: &CaseModel,
    reductions: &proto::Reductions,
) -> Result<Vec<[f64; 3]>, SimError> {
    drift_coefficients_for(model, reductions, 0)
}

/// [`mean_drift_coefficients`] for a heading on or between database headings: linear
/// in heading between the two bracketing headings' coefficients.
pub(super) fn drift_coefficients_between(
    model: &CaseModel,
    reductions: &proto::Reductions,
    heading: &HeadingWeights,
) -> Result<Vec<[f64; 3]>, SimError> {
    let lower = drift_coefficients_for(model, reductions, heading.lower)?;
    if heading.lower == heading.upper {
        return Ok(lower);
    }
    let upper = drift_coefficients_for(model, reductions, heading.upper)?;
    Ok(lower
        .iter()
        .zip(&upper)
        .map(|(a, b)| std::array::from_fn(|d| heading.blend(a[d], b[d])))
        .collect())
}

/// [`mean_drift_coefficients`] for database heading index `ih`.
fn drift_coefficients_for(
    model: &CaseModel,
    reductions: &proto::Reductions,
    ih: usize,
) -> Result<Vec<[f64; 3]>, SimError> {
    use crate::bem::drift::{mean_drift_force, total_kochin};
    let db = &model.hydro;
    if db.mean_drift.len() == db.omegas.len() && !db.omegas.is_empty() {
        return Ok(db
            .mean_drift
            .iter()
            .map(|d| d.get(ih).map_or([0.0; 3], |d| [d[0], d[1], d[5]]))
            .collect());
    }
    if db.kochin_radiation.len() != db.omegas.len() || db.kochin_diffraction.is_empty() {
        return Ok(Vec::new());
    }
    let heading = db.headings_rad.get(ih).copied().unwrap_or(0.0);
    let stiffness = linear_stiffness(model, reductions)?;
    db.omegas
        .iter()
        .enumerate()
        .map(|(i, &omega)| {
            let motion = rao_with_stiffness(model, &stiffness, omega, ih)?;
            let result = crate::bem::solver::FrequencyResult {
                omega,
                added_mass: db.added_mass[i],
                damping: db.damping[i],
                excitation: db.excitation[i].clone(),
                excitation_haskind: Vec::new(),
                froude_krylov: Vec::new(),
                kochin_radiation: db.kochin_radiation[i].clone(),
                kochin_diffraction: db.kochin_diffraction[i].clone(),
            };
            let kochin = total_kochin(&result, ih, &motion);
            let k = wavenumber(omega, model.env.gravity_m_s2, db.water_depth_m);
            let [fx, fy] = mean_drift_force(
                omega,
                k,
                db.water_depth_m,
                model.env.water_density_kg_m3,
                heading,
                &kochin,
            );
            Ok([fx, fy, 0.0])
        })
        .collect()
}
