//! Platforms and their commissioning records: how an identifier referenced to
//! commissioning is trained and tested.
//!
//! A load cell's calibration offset and a motion reference's misalignment are the
//! instruments', not the record's: every record of one platform carries the same
//! ones. Compared with the platform's commissioning record (intact lines, another
//! sea, the same instruments) they cancel from the change of mean tension and mean
//! offset, which is what a stiffness loss moves (docs/identification.md).
//!
//! The protocol: every record of a dataset is a platform of its own, commissioned
//! with a few records drawn from a pool of intact records in seas of the envelope
//! (its baseline averages them). The platform's constant offsets are drawn once
//! ([`SensorModel::biases`], from the record's own seed) and added to all its
//! records; every other instrument error is each record's own. Records that train or
//! calibrate draw from one share of the pool, records that test from the other, so a
//! tested platform was commissioned in seas no training record was compared with.

use proto::sensor::{Biases, SensorModel, record_seed};
use proto::{CaseKind, Trace};

pub use proto::training::DEFAULT_RECORDS_PER_PLATFORM;
/// Every this-many-th commissioning record serves the tested platforms.
const TEST_EVERY: usize = 3;
/// Separates the commissioning records' noise seeds from the dataset's records'.
const COMMISSIONING_SALT: u64 = 0xC0_3315_0105;

/// The intact records platforms are commissioned with, as simulated.
#[derive(Debug, Clone)]
pub struct Commissioning {
    /// The records, as simulated (the instruments are applied per platform).
    pub traces: Vec<Trace>,
}

/// Which platforms a commissioning record may serve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pool {
    /// Platforms that train or calibrate the identifier.
    Fit,
    /// Platforms it is tested on.
    Test,
}

impl Commissioning {
    /// The indices of the records of `pool`.
    pub fn pool(&self, pool: Pool) -> Vec<usize> {
        let n = self.traces.len();
        // With fewer than two records the one serves both.
        if n < 2 {
            return (0..n).collect();
        }
        (0..n)
            .filter(|k| (k % TEST_EVERY == TEST_EVERY - 1) == (pool == Pool::Test))
            .collect()
    }

    /// The commissioning records of the platform of record `(kind, index)`: `count`
    /// different ones of `pool` (all of it when smaller), drawn from the seed.
    pub fn pick(
        &self,
        pool: Pool,
        seed: u64,
        (kind, index): (CaseKind, u32),
        count: usize,
    ) -> Vec<usize> {
        use rand::SeedableRng;
        use rand::seq::SliceRandom;
        let mut ids = self.pool(pool);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(record_seed(
            seed ^ COMMISSIONING_SALT,
            kind,
            index,
        ));
        ids.shuffle(&mut rng);
        ids.truncate(count);
        ids
    }

    /// Record `(kind, index)` and commissioning records `ks` as one platform's
    /// instruments read them (`sensor` under the run's `seed`; unchanged without a
    /// sensor model): the same constant offsets in all, each record's own noise. The
    /// offsets' scale is the first commissioning record's.
    pub fn measure(
        &self,
        sensor: Option<&SensorModel>,
        seed: u64,
        record: &Trace,
        (kind, index): (CaseKind, u32),
        ks: &[usize],
    ) -> (Trace, Vec<Trace>) {
        let Some(model) = sensor else {
            return (
                record.clone(),
                ks.iter().map(|&k| self.traces[k].clone()).collect(),
            );
        };
        let own = record_seed(seed, kind, index);
        let scale = ks.first().map_or(record, |&k| &self.traces[k]);
        let biases: Biases = model.biases(scale, own);
        let commissioned = ks
            .iter()
            .map(|&k| {
                let noise = record_seed(seed ^ COMMISSIONING_SALT, CaseKind::Grid, k as u32) ^ own;
                model.apply_with(&self.traces[k], noise, &biases)
            })
            .collect();
        (model.apply_with(record, own, &biases), commissioned)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(level: f32) -> Trace {
        Trace {
            dt_s: 0.05,
            channels: (0..proto::trace::CHANNELS)
                .map(|c| {
                    (0..200)
                        .map(|k| level * (1.0 + c as f32) + (k as f32 * 0.3).sin())
                        .collect()
                })
                .collect(),
        }
    }

    #[test]
    fn fit_and_test_platforms_are_commissioned_from_disjoint_records() {
        let c = Commissioning {
            traces: (0..9).map(|k| flat(k as f32)).collect(),
        };
        let (fit, test) = (c.pool(Pool::Fit), c.pool(Pool::Test));
        assert_eq!(fit.len() + test.len(), 9);
        assert!(fit.iter().all(|k| !test.contains(k)));
        for index in 0..50 {
            let f = c.pick(Pool::Fit, 7, (CaseKind::Grid, index), 2);
            let t = c.pick(Pool::Test, 7, (CaseKind::Lhs, index), 2);
            assert_eq!((f.len(), t.len()), (2, 2));
            assert_ne!(f[0], f[1]);
            assert!(f.iter().all(|k| fit.contains(k)) && t.iter().all(|k| test.contains(k)));
            // The same record meets the same commissioning records in every run.
            assert_eq!(c.pick(Pool::Fit, 7, (CaseKind::Grid, index), 2), f);
        }
        // Asked for more than the pool holds: all of it.
        assert_eq!(
            c.pick(Pool::Test, 7, (CaseKind::Lhs, 0), 10).len(),
            test.len()
        );
    }

    #[test]
    fn a_platforms_two_records_share_their_instrument_offsets() {
        let c = Commissioning {
            traces: vec![flat(1e3), flat(2e3)],
        };
        let model = SensorModel {
            noise_fraction: 0.0,
            tension_step_n: 0.0,
            position_step_m: 0.0,
            angle_step_deg: 0.0,
            dropouts_per_h: 0.0,
            tension_drift_fraction_per_h: 0.0,
            ..SensorModel::default()
        };
        let record = flat(1.5e3);
        let (r, ks) = c.measure(Some(&model), 3, &record, (CaseKind::Lhs, 4), &[1]);
        let k = &ks[0];
        let mut moved = 0;
        for ch in 0..proto::trace::CHANNELS {
            let dr = f64::from(r.channels[ch][0]) - f64::from(record.channels[ch][0]);
            let dk = f64::from(k.channels[ch][0]) - f64::from(c.traces[1].channels[ch][0]);
            // f32 at ≤ 2e4: ≤ 2e-3 rounding.
            assert!((dr - dk).abs() < 4e-3, "channel {ch}: {dr} vs {dk}");
            moved += usize::from(dr.abs() > 1e-3);
        }
        assert!(moved >= 6, "only {moved} channels got an offset");
        // Another platform, other offsets.
        let (r2, _) = c.measure(Some(&model), 3, &record, (CaseKind::Lhs, 5), &[1]);
        assert_ne!(r.channels[6][0], r2.channels[6][0]);
    }
}
