//! The dataset: traces as `[9, N]` rows with labels in percent, per-channel
//! standardisation fitted on a training split, seeded splits and k-fold partitions.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::model::{CHANNELS, MIN_SAMPLES, OUTPUTS};

/// Dataset errors.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DataError {
    /// Traces of different lengths, or too short for the network.
    #[error("trace {index} has {got} samples, expected {expected}")]
    Shape {
        /// Which trace.
        index: usize,
        /// Its samples.
        got: usize,
        /// The dataset's.
        expected: usize,
    },
    /// Not enough cases for the requested split.
    #[error("{0}")]
    Split(String),
}

/// One case: its trace and its labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    /// `[channel][sample]`, channel-major, `9 × samples` values.
    pub input: Vec<f32>,
    /// Reductions of lines 1–3 [%].
    pub label: [f32; OUTPUTS],
}

/// Equal-length traces with labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Samples per channel.
    pub samples: usize,
    /// Sampling step [s].
    pub dt_s: f64,
    /// The cases.
    pub examples: Vec<Example>,
}

impl Dataset {
    /// A dataset from traces and their reductions (fractions, converted to percent).
    ///
    /// # Errors
    /// Unequal or too short traces.
    pub fn from_traces(
        traces: &[proto::Trace],
        reductions: &[[f64; OUTPUTS]],
    ) -> Result<Self, DataError> {
        let samples = traces.first().map_or(0, proto::Trace::len);
        let mut examples = Vec::with_capacity(traces.len());
        for (index, (t, r)) in traces.iter().zip(reductions).enumerate() {
            if t.len() != samples || samples < MIN_SAMPLES || t.channels.len() != CHANNELS {
                return Err(DataError::Shape {
                    index,
                    got: t.len(),
                    expected: samples.max(MIN_SAMPLES),
                });
            }
            examples.push(Example {
                input: t.channels.concat(),
                label: r.map(|f| (f * 100.0) as f32),
            });
        }
        Ok(Self {
            samples,
            dt_s: traces.first().map_or(0.0, |t| t.dt_s),
            examples,
        })
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.examples.len()
    }

    /// Whether there are no cases.
    pub fn is_empty(&self) -> bool {
        self.examples.is_empty()
    }

    /// The labels [%] of cases `ids`, in `ids` order.
    pub fn labels(&self, ids: &[usize]) -> Vec<[f32; OUTPUTS]> {
        ids.iter().map(|&i| self.examples[i].label).collect()
    }
}

/// Per-channel mean and standard deviation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normalisation {
    /// Mean per channel.
    pub mean: [f64; CHANNELS],
    /// Standard deviation per channel (1 where a channel is constant).
    pub std: [f64; CHANNELS],
}

impl Normalisation {
    /// Statistics over every sample of the cases `indices` of `data` only.
    pub fn fit(data: &Dataset, indices: &[usize]) -> Self {
        let n = data.samples;
        let mut sum = [0.0f64; CHANNELS];
        let mut sq = [0.0f64; CHANNELS];
        for &i in indices {
            for c in 0..CHANNELS {
                for v in &data.examples[i].input[c * n..(c + 1) * n] {
                    let v = f64::from(*v);
                    sum[c] += v;
                    sq[c] += v * v;
                }
            }
        }
        let count = (indices.len() * n).max(1) as f64;
        let mean = sum.map(|s| s / count);
        let std = std::array::from_fn(|c| {
            let var = (sq[c] / count - mean[c] * mean[c]).max(0.0);
            let s = var.sqrt();
            if s > 1e-12 * mean[c].abs().max(1.0) {
                s
            } else {
                1.0
            }
        });
        Self { mean, std }
    }

    /// The standardised copy of a `9 × n` input.
    pub fn apply(&self, input: &[f32], samples: usize) -> Vec<f32> {
        let mut out = Vec::with_capacity(input.len());
        for c in 0..CHANNELS {
            let (m, s) = (self.mean[c], self.std[c]);
            out.extend(
                input[c * samples..(c + 1) * samples]
                    .iter()
                    .map(|v| ((f64::from(*v) - m) / s) as f32),
            );
        }
        out
    }
}

impl Normalisation {
    /// Every case of `data`, standardised.
    pub fn apply_all(&self, data: &Dataset) -> Vec<Vec<f32>> {
        data.examples
            .iter()
            .map(|e| self.apply(&e.input, data.samples))
            .collect()
    }
}

/// A seeded shuffle of `0..n`.
pub fn shuffled(n: usize, seed: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    idx
}

/// Train/validation split of `0..n` with `validation` cases held out (paper: 800/200).
///
/// # Errors
/// Fewer than two cases, or nothing left to train on.
pub fn train_validation_split(
    n: usize,
    validation: usize,
    seed: u64,
) -> Result<(Vec<usize>, Vec<usize>), DataError> {
    if validation == 0 || validation >= n {
        return Err(DataError::Split(format!(
            "cannot hold out {validation} of {n} cases"
        )));
    }
    let idx = shuffled(n, seed);
    let (val, train) = idx.split_at(validation);
    Ok((train.to_vec(), val.to_vec()))
}

/// `k` disjoint folds covering `0..n` (sizes differ by at most one), seeded.
///
/// # Errors
/// `k < 2` or more folds than cases.
pub fn folds(n: usize, k: usize, seed: u64) -> Result<Vec<Vec<usize>>, DataError> {
    if k < 2 || k > n {
        return Err(DataError::Split(format!(
            "cannot make {k} folds of {n} cases"
        )));
    }
    let idx = shuffled(n, seed);
    Ok((0..k)
        .map(|f| idx.iter().skip(f).step_by(k).copied().collect())
        .collect())
}

/// The damage state of each of `indices`, as a group number (0, 1, … in order of
/// first appearance): cases with equal labels are replicates of one damage state in
/// different seas, and must stay on one side of every split — else a model is
/// validated on the damage it trained on.
pub fn damage_groups(data: &Dataset, indices: &[usize]) -> Vec<usize> {
    let mut seen: std::collections::HashMap<[u32; OUTPUTS], usize> =
        std::collections::HashMap::new();
    indices
        .iter()
        .map(|&i| {
            let key = data.examples[i].label.map(f32::to_bits);
            let next = seen.len();
            *seen.entry(key).or_insert(next)
        })
        .collect()
}

/// The members of each group, in position order, with the groups in a seeded order.
fn shuffled_groups(groups: &[usize], seed: u64) -> Vec<Vec<usize>> {
    let count = groups.iter().max().map_or(0, |g| g + 1);
    let mut members = vec![Vec::new(); count];
    for (position, &g) in groups.iter().enumerate() {
        members[g].push(position);
    }
    shuffled(count, seed)
        .into_iter()
        .map(|g| std::mem::take(&mut members[g]))
        .collect()
}

/// [`train_validation_split`] over positions `0..groups.len()` that keeps each group
/// whole: groups go to validation in a seeded order until it holds at least
/// `validation` cases. With one case per group it is exactly
/// [`train_validation_split`].
///
/// # Errors
/// Nothing to hold out, or nothing left to train on.
pub fn grouped_split(
    groups: &[usize],
    validation: usize,
    seed: u64,
) -> Result<(Vec<usize>, Vec<usize>), DataError> {
    let n = groups.len();
    if validation == 0 || validation >= n {
        return Err(DataError::Split(format!(
            "cannot hold out {validation} of {n} cases"
        )));
    }
    let (mut train, mut val) = (Vec::new(), Vec::new());
    for members in shuffled_groups(groups, seed) {
        if val.len() < validation {
            val.extend(members);
        } else {
            train.extend(members);
        }
    }
    if train.is_empty() {
        return Err(DataError::Split(format!(
            "holding out {validation} of {n} cases in whole damage states leaves none to train on"
        )));
    }
    Ok((train, val))
}

/// [`folds`] over positions `0..groups.len()` that keeps each group in one fold. With
/// one case per group it is exactly [`folds`].
///
/// # Errors
/// `k < 2` or more folds than groups.
pub fn grouped_folds(groups: &[usize], k: usize, seed: u64) -> Result<Vec<Vec<usize>>, DataError> {
    let order = shuffled_groups(groups, seed);
    if k < 2 || k > order.len() {
        return Err(DataError::Split(format!(
            "cannot make {k} folds of {} damage states",
            order.len()
        )));
    }
    let mut parts = vec![Vec::new(); k];
    for (p, members) in order.into_iter().enumerate() {
        parts[p % k].extend(members);
    }
    Ok(parts)
}

/// `n` traces of `samples` uniform random values with labels far from zero, for the
/// training tests (the same data for the same `n` and `samples`).
#[cfg(test)]
pub(crate) fn random_dataset(n: usize, samples: usize) -> Dataset {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    Dataset {
        samples,
        dt_s: 0.05,
        examples: (0..n)
            .map(|i| Example {
                input: (0..CHANNELS * samples)
                    .map(|_| rng.random::<f32>())
                    .collect(),
                label: [10.0 * i as f32, 80.0 - 15.0 * i as f32, 45.0],
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dataset(n: usize, samples: usize) -> Dataset {
        Dataset {
            samples,
            dt_s: 0.05,
            examples: (0..n)
                .map(|i| Example {
                    input: (0..CHANNELS * samples)
                        .map(|k| (i * 1000 + k) as f32 * if k / samples == 8 { 1e5 } else { 1.0 })
                        .collect(),
                    label: [i as f32; 3],
                })
                .collect(),
        }
    }

    #[test]
    fn folds_are_disjoint_covering_balanced_and_seeded() {
        let f = folds(1000, 5, 7).unwrap();
        let mut all: Vec<usize> = f.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..1000).collect::<Vec<_>>());
        assert!(f.iter().all(|x| x.len() == 200));
        assert_eq!(f, folds(1000, 5, 7).unwrap());
        assert_ne!(f, folds(1000, 5, 8).unwrap());
        let g = folds(11, 3, 1).unwrap();
        assert_eq!(g.iter().map(Vec::len).collect::<Vec<_>>(), vec![4, 4, 3]);
        assert!(folds(3, 5, 1).is_err());
    }

    #[test]
    fn replicates_of_a_damage_state_stay_on_one_side() {
        // 50 damage states, 3 replicates each, in position order s·3 + r.
        let groups: Vec<usize> = (0..150).map(|i| i / 3).collect();
        let (train, val) = grouped_split(&groups, 30, 5).unwrap();
        assert_eq!(val.len(), 30, "ten whole states");
        assert_eq!(train.len() + val.len(), 150);
        for v in &val {
            assert!(
                train.iter().all(|t| groups[*t] != groups[*v]),
                "state {}",
                groups[*v]
            );
        }
        let parts = grouped_folds(&groups, 4, 5).unwrap();
        assert_eq!(parts.iter().map(Vec::len).sum::<usize>(), 150);
        for (a, pa) in parts.iter().enumerate() {
            for pb in &parts[a + 1..] {
                assert!(
                    pa.iter()
                        .all(|x| pb.iter().all(|y| groups[*x] != groups[*y]))
                );
            }
        }
        assert!(grouped_folds(&groups, 51, 5).is_err());
    }

    #[test]
    fn damage_groups_follow_the_labels() {
        let mut data = random_dataset(6, 64);
        data.examples[4].label = data.examples[1].label;
        assert_eq!(
            damage_groups(&data, &[0, 1, 2, 3, 4, 5]),
            vec![0, 1, 2, 3, 1, 4]
        );
        assert_eq!(damage_groups(&data, &[4, 1]), vec![0, 0]);
    }

    #[test]
    fn split_holds_out_the_requested_cases() {
        let (train, val) = train_validation_split(1000, 200, 3).unwrap();
        // One case per group: the grouped forms are the plain ones.
        let singletons: Vec<usize> = (0..1000).collect();
        assert_eq!(
            grouped_split(&singletons, 200, 3).unwrap(),
            (train.clone(), val.clone())
        );
        assert_eq!(
            grouped_folds(&singletons, 5, 7).unwrap(),
            folds(1000, 5, 7).unwrap()
        );
        assert_eq!((train.len(), val.len()), (800, 200));
        assert!(train.iter().all(|i| !val.contains(i)));
    }

    #[test]
    fn normalisation_uses_only_the_training_cases() {
        let d = dataset(10, 20);
        let train: Vec<usize> = (0..5).collect();
        let norm = Normalisation::fit(&d, &train);
        // Channel 0 of cases 0–4: values i·1000 + k, k = 0..20.
        let expected: f64 = train
            .iter()
            .flat_map(|i| (0..20).map(move |k| (i * 1000 + k) as f64))
            .sum::<f64>()
            / 100.0;
        assert!((norm.mean[0] - expected).abs() < 1e-9);
        // Fitting on all cases moves the mean: the held-out cases were not used.
        assert!(
            Normalisation::fit(&d, &(0..10).collect::<Vec<_>>()).mean[0] > norm.mean[0] + 1000.0
        );
        // Standardised training data has zero mean and unit variance per channel.
        let z: Vec<f32> = train
            .iter()
            .flat_map(|&i| norm.apply(&d.examples[i].input, 20)[8 * 20..].to_vec())
            .collect();
        let m = z.iter().map(|v| f64::from(*v)).sum::<f64>() / z.len() as f64;
        let v = z.iter().map(|x| (f64::from(*x) - m).powi(2)).sum::<f64>() / z.len() as f64;
        assert!(m.abs() < 1e-4 && (v - 1.0).abs() < 1e-3, "{m} {v}");
    }
}
