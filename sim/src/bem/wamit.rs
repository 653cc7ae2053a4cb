//! WAMIT output files: `.1` (added mass and damping), `.3` (excitation), `.hst`
//! (hydrostatic restoring), written and read exactly as WAMIT nondimensionalises them
//! (WAMIT v7 manual, §4.1–4.2), with the length scale ULEN = 1 m by default.
//!
//! - `.1`: `PER I J Ā B̄` with `Ā = A/(ρ L^k)`, `B̄ = B/(ρ L^k ω)`, `k = 3, 4, 5` for
//!   0, 1, 2 rotational indices; `PER = −1` is ω → 0, `PER = 0` is ω → ∞ (`Ā` only).
//! - `.3`: `PER β[deg] I |X̄| arg X̄[deg] Re X̄ Im X̄` with `X̄ = X/(ρ g L^m)`, `m = 2`
//!   for forces and 3 for moments.
//! - `.hst`: `I J C̄` with `C̄ = C/(ρ g L^k)`, `k = 2 + number of rotational indices`.
//! - `.8` (read; written when the database carries mean drift): mean drift forces by
//!   momentum conservation, `PER β₁ β₂ I |F̄| arg F̄ Re F̄ Im F̄` with
//!   `F̄ = F/(ρ g A² L^m)`, `m = 1` for forces and 2 for moments (WAMIT manual §4.7);
//!   only unidirectional rows (β₁ = β₂) are kept. Without a `.8` the reader tries the
//!   pressure-integration `.9` of the same layout.
//!
//! WAMIT's time factor is `e^{+iωt}`: excitation phases are the conjugate of the
//! solver's `e^{−iωt}` amplitudes, converted on write and read.

use std::fmt::Write as _;
use std::path::Path;

use num_complex::Complex64;
use thiserror::Error;

use crate::bem::database::HydroDatabase;
use crate::math::Mat6;

/// Length scale ULEN [m] of the files we write.
pub const ULEN_M: f64 = 1.0;
/// Coefficients whose nondimensional magnitude is below this are not written (WAMIT
/// omits negligible entries too).
const NEGLIGIBLE: f64 = 0.0;

/// Errors reading or writing WAMIT files.
#[derive(Debug, Error)]
pub enum WamitError {
    /// File system error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A line that is not in the expected format.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

fn rotational(i: usize) -> i32 {
    i32::from(i >= 3)
}

/// `L^k` for the added mass and damping of DOFs i, j (0-based).
fn radiation_scale(i: usize, j: usize) -> f64 {
    ULEN_M.powi(3 + rotational(i) + rotational(j))
}

/// WAMIT-style scientific notation: mantissa in [1, 10), 6 decimals, signed 2-digit
/// exponent (`-1.234567E+02`).
fn sci(x: f64) -> String {
    let s = format!("{x:.6E}");
    match s.split_once('E') {
        Some((m, e)) => {
            let exp: i32 = e.parse().unwrap_or(0);
            format!("{m}E{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
        }
        None => s,
    }
}

/// Period column: 2π/ω, or −1 (ω → 0) and 0 (ω → ∞).
fn period(omega: f64) -> f64 {
    2.0 * std::f64::consts::PI / omega
}

/// Writes `stem.1`, `stem.3` and `stem.hst` in `dir`.
///
/// # Errors
/// [`WamitError::Io`].
pub fn write(db: &HydroDatabase, dir: &Path, stem: &str) -> Result<(), WamitError> {
    let rho = db.water_density_kg_m3;
    let rg = rho * db.gravity_m_s2;
    let mut one = String::new();
    let limit_rows = |out: &mut String, per: f64, a: &Mat6| {
        for i in 0..6 {
            for j in 0..6 {
                let abar = a[(i, j)] / (rho * radiation_scale(i, j));
                if abar.abs() > NEGLIGIBLE {
                    let _ = writeln!(out, "{} {:5} {:5} {}", sci(per), i + 1, j + 1, sci(abar));
                }
            }
        }
    };
    limit_rows(&mut one, -1.0, &db.added_mass_zero);
    limit_rows(&mut one, 0.0, &db.added_mass_inf);
    for (k, &w) in db.omegas.iter().enumerate() {
        for i in 0..6 {
            for j in 0..6 {
                let s = rho * radiation_scale(i, j);
                let (abar, bbar) = (
                    db.added_mass[k][(i, j)] / s,
                    db.damping[k][(i, j)] / (s * w),
                );
                if abar.abs() > NEGLIGIBLE || bbar.abs() > NEGLIGIBLE {
                    let _ = writeln!(
                        one,
                        "{} {:5} {:5} {} {}",
                        sci(period(w)),
                        i + 1,
                        j + 1,
                        sci(abar),
                        sci(bbar)
                    );
                }
            }
        }
    }
    let mut three = String::new();
    for (k, &w) in db.omegas.iter().enumerate() {
        for (h, beta) in db.headings_rad.iter().enumerate() {
            for i in 0..6 {
                // e^{−iωt} → e^{+iωt}: conjugate.
                let x = db.excitation[k][h][i].conj() / (rg * ULEN_M.powi(2 + rotational(i)));
                let _ = writeln!(
                    three,
                    "{} {} {:5} {} {} {} {}",
                    sci(period(w)),
                    sci(beta.to_degrees()),
                    i + 1,
                    sci(x.norm()),
                    sci(x.arg().to_degrees()),
                    sci(x.re),
                    sci(x.im)
                );
            }
        }
    }
    let mut hst = String::new();
    for i in 0..6 {
        for j in 0..6 {
            let c = db.restoring[(i, j)] / (rg * ULEN_M.powi(2 + rotational(i) + rotational(j)));
            let _ = writeln!(hst, "{:5} {:5} {}", i + 1, j + 1, sci(c));
        }
    }
    let mut eight = String::new();
    for (k, &w) in db.omegas.iter().enumerate() {
        for (h, beta) in db.headings_rad.iter().enumerate() {
            let Some(d) = db.mean_drift.get(k).and_then(|d| d.get(h)) else {
                continue;
            };
            for i in [0, 1, 5] {
                let f = d[i] / (rg * ULEN_M.powi(1 + rotational(i)));
                let b = sci(beta.to_degrees());
                let _ = writeln!(
                    eight,
                    "{} {b} {b} {:5} {} {} {} {}",
                    sci(period(w)),
                    i + 1,
                    sci(f.abs()),
                    sci(if f < 0.0 { 180.0 } else { 0.0 }),
                    sci(f),
                    sci(0.0)
                );
            }
        }
    }
    let mut files = vec![("1", one), ("3", three), ("hst", hst)];
    if !eight.is_empty() {
        files.push(("8", eight));
    }
    for (ext, text) in files {
        let path = dir.join(format!("{stem}.{ext}"));
        std::fs::write(&path, text).map_err(|source| WamitError::Io {
            path: path.display().to_string(),
            source,
        })?;
    }
    Ok(())
}

fn read_rows(path: &Path, min_cols: usize) -> Result<Vec<Vec<f64>>, WamitError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| WamitError::Io {
        path: name.clone(),
        source,
    })?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cols: Result<Vec<f64>, _> = line
            .split_whitespace()
            .map(|t| t.replace(['D', 'd'], "E").parse::<f64>())
            .collect();
        let cols = cols.map_err(|e| WamitError::Parse {
            path: name.clone(),
            line: n + 1,
            reason: format!("not a number: {e}"),
        })?;
        if cols.len() < min_cols {
            return Err(WamitError::Parse {
                path: name.clone(),
                line: n + 1,
                reason: format!("expected at least {min_cols} columns, found {}", cols.len()),
            });
        }
        rows.push(cols);
    }
    Ok(rows)
}

fn dof_index(v: f64, path: &Path, line: usize) -> Result<usize, WamitError> {
    let i = v.round() as i64;
    if (1..=6).contains(&i) {
        Ok((i - 1) as usize)
    } else {
        Err(WamitError::Parse {
            path: path.display().to_string(),
            line,
            reason: format!("mode index {v} outside 1..6"),
        })
    }
}

/// Key of a frequency (bit pattern of the period as written).
fn key(per: f64) -> u64 {
    per.to_bits()
}

/// Reads `stem.1`, `stem.3` and `stem.hst` from `dir` with density `rho` [kg/m³] and
/// gravity `g` [m/s²] (WAMIT files carry neither).
///
/// # Errors
/// [`WamitError`] for missing files or malformed lines.
pub fn read(dir: &Path, stem: &str, rho: f64, g: f64) -> Result<HydroDatabase, WamitError> {
    let p1 = dir.join(format!("{stem}.1"));
    let p3 = dir.join(format!("{stem}.3"));
    let ph = dir.join(format!("{stem}.hst"));
    let rg = rho * g;
    let mut a_zero = Mat6::zeros();
    let mut a_inf = Mat6::zeros();
    let mut a: std::collections::BTreeMap<u64, (f64, Mat6, Mat6)> = Default::default();
    for (n, row) in read_rows(&p1, 4)?.iter().enumerate() {
        let (i, j) = (
            dof_index(row[1], &p1, n + 1)?,
            dof_index(row[2], &p1, n + 1)?,
        );
        let s = rho * radiation_scale(i, j);
        let per = row[0];
        if per < 0.0 {
            a_zero[(i, j)] = row[3] * s;
        } else if per == 0.0 {
            a_inf[(i, j)] = row[3] * s;
        } else {
            let w = period(per);
            let e = a
                .entry(key(per))
                .or_insert_with(|| (w, Mat6::zeros(), Mat6::zeros()));
            e.1[(i, j)] = row[3] * s;
            e.2[(i, j)] = row.get(4).copied().unwrap_or(0.0) * s * w;
        }
    }
    // Frequencies increasing.
    let mut freq: Vec<(f64, Mat6, Mat6)> = a.into_values().collect();
    freq.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut headings: Vec<f64> = Vec::new();
    let rows3 = read_rows(&p3, 7)?;
    for row in &rows3 {
        let beta = row[1];
        if !headings.contains(&beta) {
            headings.push(beta);
        }
    }
    let mut excitation = vec![vec![[Complex64::new(0.0, 0.0); 6]; headings.len()]; freq.len()];
    for (n, row) in rows3.iter().enumerate() {
        let w = period(row[0]);
        let k = freq
            .iter()
            .position(|f| (f.0 - w).abs() <= 1e-9 * w)
            .ok_or_else(|| WamitError::Parse {
                path: p3.display().to_string(),
                line: n + 1,
                reason: format!("period {} not in the .1 file", row[0]),
            })?;
        let h = headings.iter().position(|&b| b == row[1]).unwrap_or(0);
        let i = dof_index(row[2], &p3, n + 1)?;
        let scale = rg * ULEN_M.powi(2 + rotational(i));
        // e^{+iωt} → e^{−iωt}: conjugate.
        excitation[k][h][i] = Complex64::new(row[5], row[6]).conj() * scale;
    }
    let mut restoring = Mat6::zeros();
    for (n, row) in read_rows(&ph, 3)?.iter().enumerate() {
        let (i, j) = (
            dof_index(row[0], &ph, n + 1)?,
            dof_index(row[1], &ph, n + 1)?,
        );
        restoring[(i, j)] = row[2] * rg * ULEN_M.powi(2 + rotational(i) + rotational(j));
    }
    let omegas: Vec<f64> = freq.iter().map(|f| f.0).collect();
    let mean_drift = read_mean_drift(dir, stem, &omegas, &headings, rg)?;
    Ok(HydroDatabase {
        mean_drift,
        water_density_kg_m3: rho,
        gravity_m_s2: g,
        water_depth_m: f64::INFINITY,
        omegas,
        headings_rad: headings.iter().map(|b| b.to_radians()).collect(),
        added_mass: freq.iter().map(|f| f.1).collect(),
        damping: freq.iter().map(|f| f.2).collect(),
        excitation,
        added_mass_inf: a_inf,
        added_mass_zero: a_zero,
        restoring,
        kochin_radiation: Vec::new(),
        kochin_diffraction: Vec::new(),
    })
}

/// Mean drift per frequency and heading from `stem.8` (else `stem.9`) in `dir`, on the
/// `.1`/`.3` frequencies and headings [deg]; empty when neither file exists.
fn read_mean_drift(
    dir: &Path,
    stem: &str,
    omegas: &[f64],
    headings_deg: &[f64],
    rg: f64,
) -> Result<Vec<Vec<[f64; 6]>>, WamitError> {
    let Some(path) = ["8", "9"]
        .iter()
        .map(|ext| dir.join(format!("{stem}.{ext}")))
        .find(|p| p.exists())
    else {
        return Ok(Vec::new());
    };
    let mut drift = vec![vec![[0.0; 6]; headings_deg.len()]; omegas.len()];
    for (n, row) in read_rows(&path, 8)?.iter().enumerate() {
        if row[0] <= 0.0 || (row[1] - row[2]).abs() > 1e-6 {
            continue;
        }
        let w = period(row[0]);
        let parse_err = |reason: String| WamitError::Parse {
            path: path.display().to_string(),
            line: n + 1,
            reason,
        };
        let k = omegas
            .iter()
            .position(|f| (f - w).abs() <= 1e-6 * w)
            .ok_or_else(|| parse_err(format!("period {} not in the .1 file", row[0])))?;
        let Some(h) = headings_deg.iter().position(|b| (b - row[1]).abs() < 1e-3) else {
            continue;
        };
        let i = dof_index(row[3], &path, n + 1)?;
        drift[k][h][i] = row[6] * rg * ULEN_M.powi(1 + rotational(i));
    }
    Ok(drift)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scientific_format_is_wamit_like() {
        assert_eq!(sci(123.456789), "1.234568E+02");
        assert_eq!(sci(-0.00123), "-1.230000E-03");
        assert_eq!(sci(0.0), "0.000000E+00");
    }
}
