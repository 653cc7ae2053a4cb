//! `coordinator export`: a campaign's dataset for other tools, loadable without
//! moorfarm. The `npz` format (numpy's `savez` layout: a zip of `.npy` arrays, stored
//! uncompressed so it can be memory-mapped) holds, for the `n` done cases in id order:
//!
//! | array        | dtype | shape             | content                               |
//! |--------------|-------|-------------------|---------------------------------------|
//! | `traces`     | `<f4` | `(n, 9, samples)` | surge, sway, heave [m], roll, pitch, yaw [deg], T1–T3 [N] |
//! | `labels`     | `<f8` | `(n, 3)`          | stiffness reductions of lines 1–3 (fractions) |
//! | `case_id`    | `<i8` | `(n,)`            | the coordinator's case ids            |
//! | `kind`       | `<U4` | `(n,)`            | `grid` or `lhs`                       |
//! | `index`      | `<i8` | `(n,)`            | index within the design               |
//! | `wave_seed`  | `<u8` | `(n,)`            | seed of the case's wave train         |
//! | `sea_state`  | `<f8` | `(n, 6)`          | its Hs [m], Tp [s], γ, wave heading [deg], current [m/s], current heading [deg] |
//! | `sim_wall_s` | `<f8` | `(n,)`            | simulation wall time (NaN if unknown) |
//! | `dt_s`       | `<f8` | `()`              | sampling step [s]                     |
//! | `channels`   | `<U5` | `(9,)`            | channel names                         |
//!
//! plus `campaign.json` (the campaign spec, model included). The `parquet` format is
//! the same data in long form: see [`parquet`]. The `dir` format is the dataset folder
//! the `train` command reads (`train fit|cv|evaluate --dataset DIR`, see
//! `train::dataset_dir`): `cases.json` and one binary trace per case in `traces/`,
//! plus `campaign.json`.

pub mod npy;
pub mod parquet;

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use proto::Trace;
use proto::api::{CaseInfo, CaseStatus};
use sim::progress::Progress;
use zip::write::SimpleFileOptions;

use coordinator::store::Store;

/// Export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// numpy `.npz` (zip of `.npy` arrays).
    Npz,
    /// Apache Parquet, one row per sample (pandas, polars, DuckDB, Spark).
    Parquet,
    /// A dataset folder for `train --dataset` (`cases.json` + `traces/ID.mftr`).
    Dir,
}

/// Flags of `coordinator export`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// SQLite database of the coordinator.
    #[arg(long, env = "MOORFARM_DB", default_value = "moorfarm.db")]
    pub db: PathBuf,
    /// Traces folder (default: `moorfarm-data` beside the database).
    #[arg(long, env = "MOORFARM_DATA_DIR")]
    pub data_dir: Option<PathBuf>,
    /// Campaign id.
    #[arg(long)]
    pub campaign: i64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Npz)]
    pub format: Format,
    /// Output file (a folder for `--format dir`).
    #[arg(long)]
    pub out: PathBuf,
}

/// What an export wrote.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Exported {
    /// Cases written.
    pub cases: usize,
    /// Samples per channel.
    pub samples: usize,
    /// File size [bytes].
    pub bytes: u64,
}

/// Exports the done cases of `campaign` to `out` in `format`.
///
/// # Errors
/// Unknown campaign, no done case, unreadable traces, unwritable output.
pub async fn export(
    store: &Store,
    campaign: i64,
    format: Format,
    out: &Path,
) -> anyhow::Result<Exported> {
    let info = store
        .campaign(campaign)
        .await?
        .with_context(|| format!("campaign {campaign} not found"))?;
    let cases = store.all_cases(campaign, Some(CaseStatus::Done)).await?;
    if cases.is_empty() {
        bail!("campaign {campaign} has no done case to export");
    }
    let mut paths = Vec::with_capacity(cases.len());
    for c in &cases {
        let t = store
            .trace_of(c.id)
            .await?
            .with_context(|| format!("case {} is done but has no trace", c.id))?;
        paths.push(t.path);
    }
    let spec = serde_json::to_vec_pretty(&info.spec)?;
    let out = out.to_owned();
    tokio::task::spawn_blocking(move || {
        // A bar on a terminal, a line every few seconds otherwise (sim::progress).
        let progress = Progress::new("export", "cases", cases.len() as u64);
        let written = match format {
            Format::Npz => write_npz(&out, &cases, &paths, &spec, &progress),
            Format::Parquet => write_parquet(&out, &cases, &paths, &progress),
            Format::Dir => write_dir(&out, &cases, &paths, &spec, &progress),
        };
        progress.finish();
        written
    })
    .await
    .context("export thread")?
}

fn write_npz(
    out: &Path,
    cases: &[CaseInfo],
    paths: &[PathBuf],
    spec: &[u8],
    progress: &Progress,
) -> anyhow::Result<Exported> {
    let tmp = out.with_extension("npz.partial");
    let file = std::fs::File::create(&tmp).with_context(|| tmp.display().to_string())?;
    let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(file));
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(true);
    let n = cases.len();
    // The first trace fixes the layout; every other must match it.
    let first = read_trace(&paths[0])?;
    let (samples, dt_s) = (first.len(), first.dt_s);
    zip.start_file("traces.npy", options)?;
    zip.write_all(&npy::header("<f4", &[n, proto::trace::CHANNELS, samples]))?;
    for (c, path) in cases.iter().zip(paths) {
        let t = read_trace(path)?;
        if t.len() != samples || (t.dt_s - dt_s).abs() > 1e-12 {
            bail!(
                "case {}: {} samples at {} s, expected {samples} at {dt_s} s",
                c.id,
                t.len(),
                t.dt_s
            );
        }
        for ch in &t.channels {
            for v in ch {
                zip.write_all(&v.to_le_bytes())?;
            }
        }
        progress.inc("");
    }
    zip.start_file("labels.npy", options)?;
    let labels: Vec<f64> = cases.iter().flat_map(|c| c.reductions).collect();
    npy::write_f64(&mut zip, &[n, 3], &labels)?;
    zip.start_file("case_id.npy", options)?;
    npy::write_i64(
        &mut zip,
        &[n],
        &cases.iter().map(|c| c.id).collect::<Vec<_>>(),
    )?;
    zip.start_file("kind.npy", options)?;
    let kinds: Vec<&str> = cases.iter().map(|c| c.kind.as_str()).collect();
    npy::write_str(&mut zip, &kinds)?;
    zip.start_file("index.npy", options)?;
    npy::write_i64(
        &mut zip,
        &[n],
        &cases.iter().map(|c| i64::from(c.index)).collect::<Vec<_>>(),
    )?;
    zip.start_file("wave_seed.npy", options)?;
    npy::write_u64(
        &mut zip,
        &[n],
        &cases.iter().map(|c| c.wave_seed).collect::<Vec<_>>(),
    )?;
    zip.start_file("sea_state.npy", options)?;
    let seas: Vec<f64> = cases
        .iter()
        .flat_map(|c| c.sea_state.parameters())
        .collect();
    npy::write_f64(&mut zip, &[n, proto::sea_state::SEA_PARAMETERS], &seas)?;
    zip.start_file("sim_wall_s.npy", options)?;
    npy::write_f64(
        &mut zip,
        &[n],
        &cases
            .iter()
            .map(|c| c.sim_wall_s.unwrap_or(f64::NAN))
            .collect::<Vec<_>>(),
    )?;
    zip.start_file("dt_s.npy", options)?;
    npy::write_f64(&mut zip, &[], &[dt_s])?;
    zip.start_file("channels.npy", options)?;
    npy::write_str(&mut zip, &proto::trace::CHANNEL_NAMES)?;
    zip.start_file("campaign.json", options)?;
    zip.write_all(spec)?;
    let mut inner = zip.finish()?;
    inner.flush()?;
    drop(inner);
    std::fs::rename(&tmp, out).with_context(|| out.display().to_string())?;
    Ok(Exported {
        cases: n,
        samples,
        bytes: std::fs::metadata(out)?.len(),
    })
}

/// The dataset folder of `train --dataset`, written into `out.partial` and renamed
/// when complete (an interrupted export leaves no folder that looks whole).
fn write_dir(
    out: &Path,
    cases: &[CaseInfo],
    paths: &[PathBuf],
    spec: &[u8],
    progress: &Progress,
) -> anyhow::Result<Exported> {
    if out.exists() {
        bail!("{} exists: export into a new folder", out.display());
    }
    let tmp = out.with_extension("partial");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).with_context(|| tmp.display().to_string())?;
    }
    std::fs::create_dir_all(tmp.join("traces")).with_context(|| tmp.display().to_string())?;
    let mut index = Vec::with_capacity(cases.len());
    let (mut samples, mut bytes_written) = (None, 0_u64);
    for (c, path) in cases.iter().zip(paths) {
        let bytes = proto::trace_file::read_binary(path)?;
        let t = Trace::from_bytes(&bytes).with_context(|| path.display().to_string())?;
        if *samples.get_or_insert(t.len()) != t.len() {
            bail!(
                "case {}: {} samples, the first case has {samples:?}",
                c.id,
                t.len()
            );
        }
        let rel = format!("traces/{}.mftr", c.id);
        std::fs::write(tmp.join(&rel), &bytes).with_context(|| rel.clone())?;
        bytes_written += bytes.len() as u64;
        index.push(train::dataset_dir::DatasetCase {
            id: c.id,
            kind: c.kind,
            index: c.index,
            reductions: c.reductions,
            wave_seed: Some(c.wave_seed),
            sea_state: Some(c.sea_state),
            trace: rel,
        });
        progress.inc("");
    }
    train::artifacts::write_json(&tmp.join("cases.json"), &index)?;
    std::fs::write(tmp.join("campaign.json"), spec)?;
    std::fs::rename(&tmp, out).with_context(|| out.display().to_string())?;
    Ok(Exported {
        cases: cases.len(),
        samples: samples.unwrap_or(0),
        bytes: bytes_written,
    })
}

fn read_trace(path: &Path) -> anyhow::Result<Trace> {
    Ok(proto::trace_file::read(path)?)
}

fn write_parquet(
    out: &Path,
    cases: &[CaseInfo],
    paths: &[PathBuf],
    progress: &Progress,
) -> anyhow::Result<Exported> {
    let tmp = out.with_extension("parquet.partial");
    let first = read_trace(&paths[0])?;
    let samples = first.len();
    parquet::write(&tmp, cases, |k| {
        let t = read_trace(&paths[k])?;
        if t.len() != samples {
            bail!(
                "case {}: {} samples, expected {samples}",
                cases[k].id,
                t.len()
            );
        }
        progress.inc("");
        Ok(t)
    })?;
    std::fs::rename(&tmp, out).with_context(|| out.display().to_string())?;
    Ok(Exported {
        cases: cases.len(),
        samples,
        bytes: std::fs::metadata(out)?.len(),
    })
}

/// Entry point of `coordinator export`.
///
/// # Errors
/// As [`export_npz`], or the database cannot be opened.
pub async fn run(args: ExportArgs) -> anyhow::Result<()> {
    let mut config = coordinator::config::Config::new(args.db.clone());
    if let Some(d) = &args.data_dir {
        config.data_dir.clone_from(d);
    }
    let store = Store::open(&config.db, &config.data_dir).await?;
    let result = export(&store, args.campaign, args.format, &args.out).await;
    store.close().await;
    let e = result?;
    println!(
        "{}: {} cases × 9 channels × {} samples ({:.1} MB)",
        args.out.display(),
        e.cases,
        e.samples,
        e.bytes as f64 / 1e6
    );
    Ok(())
}
