//! Predictions of a trained network: batched over cases of a dataset, scored with the
//! paper's metrics, or for one trace — through this crate's CPU kernels on the flex
//! backend and burn's forward pass on a GPU.

use burn::tensor::{Device, Tensor, TensorData};

use super::{FitError, Trained};
use crate::data::{Dataset, Normalisation};
use crate::infer::CpuCnn;
use crate::model::{CHANNELS, Cnn, OUTPUTS};

/// Predictions [%] of `model` for cases `ids`, whose standardised records `inputs`
/// holds (indexed like `data`; inference, batched).
pub fn predict_cases(
    model: &Cnn,
    inputs: &[Vec<f32>],
    data: &Dataset,
    ids: &[usize],
    batch_size: usize,
    device: &Device,
) -> Vec<[f32; OUTPUTS]> {
    let records: Vec<&[f32]> = ids.iter().map(|&i| inputs[i].as_slice()).collect();
    predict_records(model, &records, data.samples, batch_size, device)
}

/// Scores `model` on cases `ids` of `data`, standardising just those records with
/// `normalisation`: the metrics of eqs. 11a–c and the predictions [%], in `ids` order.
pub fn score(
    model: &Cnn,
    normalisation: &Normalisation,
    data: &Dataset,
    ids: &[usize],
    device: &Device,
) -> (crate::metrics::Metrics, Vec<[f32; OUTPUTS]>) {
    score_reporting(model, normalisation, data, ids, device, &|_| {})
}

/// As [`score`], calling `on_records` with the number of records of each block of
/// [`SCORING_BLOCK`] as it is predicted (for a progress display). Only a block's
/// records are standardised at a time, so a large dataset is not held twice.
pub fn score_reporting(
    model: &Cnn,
    normalisation: &Normalisation,
    data: &Dataset,
    ids: &[usize],
    device: &Device,
    on_records: &dyn Fn(usize),
) -> (crate::metrics::Metrics, Vec<[f32; OUTPUTS]>) {
    let cpu = cpu_network(model, data.samples, device);
    let mut predicted = Vec::with_capacity(ids.len());
    for block in ids.chunks(SCORING_BLOCK) {
        let standardised: Vec<Vec<f32>> = block
            .iter()
            .map(|&i| normalisation.apply(&data.examples[i].input, data.samples))
            .collect();
        let records: Vec<&[f32]> = standardised.iter().map(Vec::as_slice).collect();
        predicted.extend(match &cpu {
            Some(cpu) => cpu.forward(&records),
            None => burn_forward(model, &records, data.samples, SCORING_BATCH, device),
        });
        on_records(block.len());
    }
    (
        crate::metrics::metrics(&data.labels(ids), &predicted),
        predicted,
    )
}

/// Records standardised and predicted at a time by [`score_reporting`]: enough for
/// every core and a GPU's batches, few enough to report progress every second or so.
pub const SCORING_BLOCK: usize = 256;

/// Records per batch where [`score`] uses burn's forward pass (a GPU); the CPU path
/// streams one record at a time.
const SCORING_BATCH: usize = 32;

/// Predictions [%] of `model` for standardised `9 × samples` records (inference,
/// batched). On the flex backend the records go through [`crate::infer`]'s kernels
/// (the same function, ≈ 5× faster than burn's forward pass on this network); on a
/// GPU through burn.
fn predict_records(
    model: &Cnn,
    records: &[&[f32]],
    samples: usize,
    batch_size: usize,
    device: &Device,
) -> Vec<[f32; OUTPUTS]> {
    if let Some(cpu) = cpu_network(model, samples, device) {
        return cpu.forward(records);
    }
    burn_forward(model, records, samples, batch_size, device)
}

/// Predictions [%] through burn's forward pass, `batch_size` records at a time.
fn burn_forward(
    model: &Cnn,
    records: &[&[f32]],
    samples: usize,
    batch_size: usize,
    device: &Device,
) -> Vec<[f32; OUTPUTS]> {
    let mut out = Vec::with_capacity(records.len());
    for chunk in records.chunks(batch_size.max(1)) {
        let x: Vec<f32> = chunk.concat();
        let x = Tensor::from_data(TensorData::new(x, [chunk.len(), CHANNELS, samples]), device);
        let y = model.forward(x).into_data();
        let values: Vec<f32> = y.try_to_vec::<f32>().unwrap_or_default();
        out.extend(values.chunks_exact(OUTPUTS).map(|r| [r[0], r[1], r[2]]));
    }
    out
}

/// `model` for [`crate::infer`] when `device` is flex's (none on a GPU).
fn cpu_network(model: &Cnn, samples: usize, device: &Device) -> Option<CpuCnn> {
    (*device == Device::flex())
        .then(|| CpuCnn::new(model, samples).ok())
        .flatten()
}

/// The reductions [%] a trained network predicts for one trace.
///
/// # Errors
/// A trace whose length differs from the training records.
pub fn predict(trained: &Trained, trace: &proto::Trace) -> Result<[f32; OUTPUTS], FitError> {
    if trace.len() != trained.samples || trace.channels.len() != CHANNELS {
        return Err(FitError::Invalid(format!(
            "trace is {} × {}, the model expects 9 × {}",
            trace.channels.len(),
            trace.len(),
            trained.samples
        )));
    }
    let device = crate::device::inference()?;
    let x = trained
        .normalisation
        .apply(&trace.channels.concat(), trained.samples);
    let cpu = (device == Device::flex())
        .then(|| {
            trained
                .cpu
                .get_or_init(|| CpuCnn::new(&trained.model, trained.samples).ok())
                .as_ref()
        })
        .flatten();
    if let Some(cpu) = cpu {
        return Ok(cpu.forward_one(&x));
    }
    let x = Tensor::<3>::from_data(TensorData::new(x, [1, CHANNELS, trained.samples]), &device);
    let y: Vec<f32> = trained
        .model
        .forward(x)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap_or_default();
    Ok([y[0], y[1], y[2]])
}
