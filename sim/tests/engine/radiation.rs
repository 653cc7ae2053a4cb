//! The radiation kernel against the frequency-domain coefficients it comes from.

use sim::bem::mesh::hemisphere;
use sim::bem::solver::Prepared;
use sim::environment::Environment;
use sim::math::Vec3;
use sim::radiation::RadiationKernel;

#[test]
fn kernel_reproduces_damping_and_ogilvie_recovers_the_infinite_frequency_added_mass() {
    // Floating hemisphere (a = 1 m), B(ω) computed to ka = 9 where B has decayed to
    // < 1 % of its peak. Ogilvie: A∞ = A(ω) + (1/ω)∫K(t) sin(ωt) dt at every ω;
    // docs/bem.md reports 0.4 % (surge) / 0.01 % (heave) agreement for the OC4 columns.
    let env = Environment::default();
    let g = env.gravity_m_s2;
    let mesh = hemisphere(1.0, 8, 32);
    let prep = Prepared::new(&mesh, None, &env, Vec3::zeros()).unwrap();
    let omegas: Vec<f64> = (1..=90).map(|i| (0.1 * i as f64 * g).sqrt()).collect();
    let results = prep.solve_frequencies(&omegas, &[0.0]).unwrap();
    let damping: Vec<_> = results.iter().map(|r| r.damping).collect();
    let kernel = RadiationKernel::from_damping(&omegas, &damping, 0.01, 40.0);
    let a_inf = prep.limit_added_mass(-1.0).unwrap();
    for idx in [9, 19] {
        let r = &results[idx];
        let recovered = kernel.ogilvie_added_mass_inf(r.omega, &r.added_mass);
        // Heave damping has decayed by ka = 9; surge damping has not (it falls slowly,
        // and the missing tail enters A(ω) − A∞ through the Kramers–Kronig relation):
        // surge is checked at ka = 1 only, loosely.
        let checks: &[(usize, f64)] = if idx == 9 {
            &[(0, 0.03), (2, 0.01)]
        } else {
            &[(2, 0.01)]
        };
        for &(dof, tol) in checks {
            let e = (recovered[(dof, dof)] / a_inf[(dof, dof)] - 1.0).abs();
            assert!(
                e < tol,
                "ω={:.2} dof {dof}: Ogilvie {:.1} vs BEM {:.1}",
                r.omega,
                recovered[(dof, dof)],
                a_inf[(dof, dof)]
            );
        }
        // The sampled kernel transforms back to the damping it came from.
        let b = kernel.damping_at(r.omega);
        for dof in [0, 2] {
            let e = (b[(dof, dof)] - r.damping[(dof, dof)]).abs() / r.damping.amax();
            assert!(
                e < 0.01,
                "ω={:.2} dof {dof}: {} vs {}",
                r.omega,
                b[(dof, dof)],
                r.damping[(dof, dof)]
            );
        }
    }
}
