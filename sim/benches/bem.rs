//! BEM benchmarks: one frequency (assembly + LU + 6 radiation and 1 diffraction
//! solves) against panel count, on hemisphere meshes of 256, 1024 and 4096 panels.
//!
//! Run with `cargo bench -p moorfarm-sim --bench bem`. The frequency-independent
//! Rankine integrals and the Green-function table are setup, outside the timed part.
//! One frequency runs on one thread, as in the database solve (frequencies are the
//! parallel unit).

use sim::bem::mesh::hemisphere;
use sim::bem::solver::Prepared;
use sim::environment::Environment;
use sim::math::Vec3;

/// ka = 1 for the unit hemisphere.
const OMEGA_RAD_S: f64 = 3.131_557;

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    divan::main();
}

fn prepared(n_polar: usize, n_azimuth: usize) -> Prepared {
    let mesh = hemisphere(1.0, n_polar, n_azimuth);
    Prepared::new(&mesh, None, &Environment::default(), Vec3::zeros())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// One frequency of the floating hemisphere with `(n_polar, n_azimuth)` panels.
#[divan::bench(args = [(8, 32), (16, 64), (32, 128)], sample_count = 3, sample_size = 1)]
fn bem_solve_one_frequency(bencher: divan::Bencher, shape: (usize, usize)) {
    let prep = prepared(shape.0, shape.1);
    sim::bem::green::table::WaveTable::global();
    bencher.bench(|| prep.solve_frequency(OMEGA_RAD_S, &[0.0]));
}

/// Frequency-independent setup: Rankine integrals of every panel pair.
#[divan::bench(args = [(8, 32), (16, 64)], sample_count = 3, sample_size = 1)]
fn bem_prepare(shape: (usize, usize)) -> Prepared {
    prepared(shape.0, shape.1)
}
