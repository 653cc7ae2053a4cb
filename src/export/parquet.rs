//! The `parquet` export: one row per sample (long format, what pandas and SQL engines
//! read most directly), one row group per case, uncompressed plain encoding:
//!
//! `case_id INT64, kind UTF8, index INT64, r1 r2 r3 DOUBLE (reductions, fractions),
//! t_s DOUBLE, surge sway heave roll pitch yaw T1 T2 T3 FLOAT, wave_seed UINT64,
//! hs_m tp_s gamma heading_deg current_m_s current_heading_deg DOUBLE`
//! (the seed of the case's wave train and the sea state it was simulated in; after
//! the others, so the earlier columns keep their positions)
//!
//! `pandas.read_parquet(f).pivot(...)` or `groupby("case_id")` gives the traces back.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context as _;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, FloatType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use proto::Trace;
use proto::api::CaseInfo;

/// The file's schema.
pub const SCHEMA: &str = "message moorfarm_dataset {
    REQUIRED INT64 case_id;
    REQUIRED BYTE_ARRAY kind (UTF8);
    REQUIRED INT64 index;
    REQUIRED DOUBLE r1;
    REQUIRED DOUBLE r2;
    REQUIRED DOUBLE r3;
    REQUIRED DOUBLE t_s;
    REQUIRED FLOAT surge;
    REQUIRED FLOAT sway;
    REQUIRED FLOAT heave;
    REQUIRED FLOAT roll;
    REQUIRED FLOAT pitch;
    REQUIRED FLOAT yaw;
    REQUIRED FLOAT T1;
    REQUIRED FLOAT T2;
    REQUIRED FLOAT T3;
    REQUIRED INT64 wave_seed (INTEGER(64, false));
    REQUIRED DOUBLE hs_m;
    REQUIRED DOUBLE tp_s;
    REQUIRED DOUBLE gamma;
    REQUIRED DOUBLE heading_deg;
    REQUIRED DOUBLE current_m_s;
    REQUIRED DOUBLE current_heading_deg;
}";

/// Writes `cases` (with their traces, read one at a time from `load`) to `out`.
///
/// # Errors
/// A trace cannot be read, or the file cannot be written.
pub fn write(
    out: &Path,
    cases: &[CaseInfo],
    mut load: impl FnMut(usize) -> anyhow::Result<Trace>,
) -> anyhow::Result<usize> {
    let schema = Arc::new(parse_message_type(SCHEMA)?);
    let props = Arc::new(WriterProperties::builder().build());
    let file = std::fs::File::create(out).with_context(|| out.display().to_string())?;
    let mut writer = SerializedFileWriter::new(file, schema, props)?;
    let mut rows = 0;
    for (k, c) in cases.iter().enumerate() {
        let t = load(k)?;
        let n = t.len();
        let mut group = writer.next_row_group()?;
        let mut column = 0usize;
        while let Some(mut col) = group.next_column()? {
            match column {
                0 => col
                    .typed::<Int64Type>()
                    .write_batch(&vec![c.id; n], None, None)?,
                1 => col.typed::<ByteArrayType>().write_batch(
                    &vec![ByteArray::from(c.kind.as_str()); n],
                    None,
                    None,
                )?,
                2 => col.typed::<Int64Type>().write_batch(
                    &vec![i64::from(c.index); n],
                    None,
                    None,
                )?,
                3..=5 => col.typed::<DoubleType>().write_batch(
                    &vec![c.reductions[column - 3]; n],
                    None,
                    None,
                )?,
                6 => {
                    let times: Vec<f64> = (0..n).map(|i| i as f64 * t.dt_s).collect();
                    col.typed::<DoubleType>().write_batch(&times, None, None)?
                }
                7..=15 => {
                    col.typed::<FloatType>()
                        .write_batch(&t.channels[column - 7], None, None)?
                }
                // Parquet stores an unsigned 64-bit column as INT64 bits.
                16 => col.typed::<Int64Type>().write_batch(
                    &vec![i64::from_le_bytes(c.wave_seed.to_le_bytes()); n],
                    None,
                    None,
                )?,
                _ => col.typed::<DoubleType>().write_batch(
                    &vec![c.sea_state.parameters()[column - 17]; n],
                    None,
                    None,
                )?,
            };
            col.close()?;
            column += 1;
        }
        group.close()?;
        rows += n;
    }
    writer.close()?;
    Ok(rows)
}
