//! WAMIT `.gdf` geometry files (low-order panels), so a user can bring a hull from
//! elsewhere and run other solvers on exactly our panels.
//!
//! Format: a header line; `ULEN GRAV`; `ISX ISY` (1 = the file holds half the body,
//! mirror about x = 0 / y = 0); `NPAN`; then 12 numbers per panel (4 vertices, in any
//! line layout), counter-clockwise seen from the fluid.

use std::fmt::Write as _;
use std::path::Path;

use crate::bem::mesh::{Mesh, Panel, Symmetry};
use crate::bem::wamit::WamitError;
use crate::math::Vec3;

/// Writes the full mesh (ISX = ISY = 0) with ULEN = 1 and gravity `g`.
///
/// # Errors
/// [`WamitError::Io`].
pub fn write_gdf(mesh: &Mesh, path: &Path, header: &str, g: f64) -> Result<(), WamitError> {
    let mut out = String::new();
    let _ = writeln!(out, "{header}");
    let _ = writeln!(out, "1.0 {g}");
    let _ = writeln!(out, "0 0");
    let _ = writeln!(out, "{}", mesh.len());
    for p in &mesh.panels {
        for v in &p.vertices {
            let _ = writeln!(out, "{:.10e} {:.10e} {:.10e}", v.x, v.y, v.z);
        }
    }
    std::fs::write(path, out).map_err(|source| WamitError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads a `.gdf` file, mirroring the panels when ISX/ISY are set.
///
/// # Errors
/// [`WamitError`] for a missing file or malformed content.
pub fn read_gdf(path: &Path) -> Result<Mesh, WamitError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| WamitError::Io {
        path: name.clone(),
        source,
    })?;
    let parse_err = |line: usize, reason: String| WamitError::Parse {
        path: name.clone(),
        line,
        reason,
    };
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 4 {
        return Err(parse_err(lines.len(), "truncated header".into()));
    }
    let numbers = |line: usize| -> Result<Vec<f64>, WamitError> {
        lines[line]
            .split_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .map_err(|e| parse_err(line + 1, e.to_string()))
            })
            .collect()
    };
    let ulen = *numbers(1)?
        .first()
        .ok_or_else(|| parse_err(2, "missing ULEN".into()))?;
    let sym = numbers(2)?;
    let (isx, isy) = (
        sym.first().copied().unwrap_or(0.0) != 0.0,
        sym.get(1).copied().unwrap_or(0.0) != 0.0,
    );
    let npan = numbers(3)?
        .first()
        .map(|v| *v as usize)
        .ok_or_else(|| parse_err(4, "missing NPAN".into()))?;
    let mut values = Vec::with_capacity(12 * npan);
    for (k, line) in lines.iter().enumerate().skip(4) {
        for t in line.split_whitespace() {
            values.push(
                t.parse::<f64>()
                    .map_err(|e| parse_err(k + 1, e.to_string()))?,
            );
        }
    }
    if values.len() < 12 * npan {
        return Err(parse_err(
            lines.len(),
            format!(
                "expected {} vertex coordinates, found {}",
                12 * npan,
                values.len()
            ),
        ));
    }
    let mut panels: Vec<Panel> = values
        .chunks_exact(12)
        .take(npan)
        .map(|c| {
            let v = |i: usize| Vec3::new(c[3 * i], c[3 * i + 1], c[3 * i + 2]) * ulen;
            Panel::new([v(0), v(1), v(2), v(3)])
        })
        .collect();
    // Mirror images reverse the orientation: reflect, then reverse the vertex order.
    let reflect = |panels: &[Panel], axis: usize| -> Vec<Panel> {
        panels
            .iter()
            .map(|p| {
                let mut v = p.vertices;
                for x in &mut v {
                    x[axis] = -x[axis];
                }
                Panel::new([v[3], v[2], v[1], v[0]])
            })
            .collect()
    };
    if isx {
        let m = reflect(&panels, 0);
        panels.extend(m);
    }
    if isy {
        let m = reflect(&panels, 1);
        panels.extend(m);
    }
    Ok(Mesh {
        panels,
        symmetry: Symmetry {
            mirror_y: isy,
            rotation: 1,
        },
    })
}
