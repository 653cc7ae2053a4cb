//! NumPy's `.npy` format, version 1.0 (what `numpy.load` reads without pickle): the
//! magic `\x93NUMPY`, a little-endian header length, a Python-literal header dict
//! padded with spaces to a multiple of 64 bytes, then the raw C-order data.
//! <https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html>

use std::io::{Read, Write};

/// The format's magic bytes.
const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Header alignment required by the format [bytes].
const ALIGN: usize = 64;

/// The header of an array of dtype `descr` (e.g. `<f4`) and `shape`.
pub fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [] => String::new(),
        [n] => format!("{n},"),
        _ => shape
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({dims}), }}");
    let unpadded = MAGIC.len() + 2 + 2 + dict.len() + 1;
    dict.push_str(&" ".repeat(unpadded.next_multiple_of(ALIGN) - unpadded));
    dict.push('\n');
    let mut out = Vec::with_capacity(MAGIC.len() + 4 + dict.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&u16::try_from(dict.len()).unwrap_or(u16::MAX).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes a whole array of dtype `descr` from its scalars' little-endian bytes.
fn write_le<const N: usize>(
    w: &mut impl Write,
    descr: &str,
    shape: &[usize],
    values: impl Iterator<Item = [u8; N]>,
) -> std::io::Result<()> {
    w.write_all(&header(descr, shape))?;
    for v in values {
        w.write_all(&v)?;
    }
    Ok(())
}

/// Writes a whole `float64` array.
///
/// # Errors
/// The writer fails.
pub fn write_f64(w: &mut impl Write, shape: &[usize], values: &[f64]) -> std::io::Result<()> {
    write_le(w, "<f8", shape, values.iter().map(|v| v.to_le_bytes()))
}

/// Writes a whole `int64` array.
///
/// # Errors
/// The writer fails.
pub fn write_i64(w: &mut impl Write, shape: &[usize], values: &[i64]) -> std::io::Result<()> {
    write_le(w, "<i8", shape, values.iter().map(|v| v.to_le_bytes()))
}

/// Writes a whole `uint64` array.
///
/// # Errors
/// The writer fails.
pub fn write_u64(w: &mut impl Write, shape: &[usize], values: &[u64]) -> std::io::Result<()> {
    write_le(w, "<u8", shape, values.iter().map(|v| v.to_le_bytes()))
}

/// Writes a 1-D array of fixed-width Unicode strings (`<U{width}`, UTF-32LE, padded
/// with NULs), as numpy stores `str` arrays.
///
/// # Errors
/// The writer fails.
pub fn write_str(w: &mut impl Write, values: &[&str]) -> std::io::Result<()> {
    let width = values
        .iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(1)
        .max(1);
    w.write_all(&header(&format!("<U{width}"), &[values.len()]))?;
    for s in values {
        let mut n = 0;
        for c in s.chars() {
            w.write_all(&u32::from(c).to_le_bytes())?;
            n += 1;
        }
        for _ in n..width {
            w.write_all(&[0; 4])?;
        }
    }
    Ok(())
}

/// A parsed `.npy` array: dtype, shape and raw data bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// The dtype string (`<f4`, `<i8`, `<U5`, …).
    pub descr: String,
    /// The shape.
    pub shape: Vec<usize>,
    /// Raw little-endian data.
    pub data: Vec<u8>,
}

impl Array {
    /// The data as `N`-byte little-endian words.
    fn words<const N: usize>(&self) -> impl Iterator<Item = [u8; N]> + '_ {
        self.data
            .chunks_exact(N)
            .map(|b| b.try_into().unwrap_or([0; N]))
    }

    /// The data as `f32` (for `<f4` arrays).
    pub fn f32s(&self) -> Vec<f32> {
        self.words().map(f32::from_le_bytes).collect()
    }

    /// The data as `f64` (for `<f8` arrays).
    pub fn f64s(&self) -> Vec<f64> {
        self.words().map(f64::from_le_bytes).collect()
    }

    /// The data as `i64` (for `<i8` arrays).
    pub fn i64s(&self) -> Vec<i64> {
        self.words().map(i64::from_le_bytes).collect()
    }

    /// The data as `u64` (for `<u8` arrays).
    pub fn u64s(&self) -> Vec<u64> {
        self.words().map(u64::from_le_bytes).collect()
    }
}

/// Reads a version-1.0 `.npy` array (for tests and round trips).
///
/// # Errors
/// Not a `.npy` stream, or a header this reader does not understand.
pub fn read(r: &mut impl Read) -> std::io::Result<Array> {
    let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_owned());
    let mut pre = [0u8; 10];
    r.read_exact(&mut pre)?;
    if &pre[..6] != MAGIC || pre[6] != 1 {
        return Err(bad("not a version-1 .npy stream"));
    }
    let len = usize::from(u16::from_le_bytes([pre[8], pre[9]]));
    let mut dict = vec![0u8; len];
    r.read_exact(&mut dict)?;
    let dict = String::from_utf8(dict).map_err(|_| bad("header is not UTF-8"))?;
    let field = |key: &str| -> Option<&str> {
        let start = dict.find(&format!("'{key}': "))? + key.len() + 4;
        Some(&dict[start..])
    };
    let descr = field("descr")
        .and_then(|s| s.strip_prefix('\''))
        .and_then(|s| s.split('\'').next())
        .ok_or_else(|| bad("no descr"))?
        .to_owned();
    let shape_text = field("shape")
        .and_then(|s| s.strip_prefix('('))
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("no shape"))?;
    let shape = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<Result<Vec<_>, _>>()?;
    let mut data = Vec::new();
    r.read_to_end(&mut data)?;
    Ok(Array { descr, shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_aligned_to_64_bytes_and_read_back() {
        for shape in [vec![], vec![3], vec![2, 9, 1201]] {
            let h = header("<f4", &shape);
            assert_eq!(h.len() % ALIGN, 0, "{shape:?}");
            assert_eq!(*h.last().unwrap(), b'\n');
            let mut bytes = h.clone();
            let n: usize = shape.iter().product();
            bytes.extend((0..n).flat_map(|i| (i as f32).to_le_bytes()));
            let a = read(&mut bytes.as_slice()).unwrap();
            assert_eq!((a.descr.as_str(), a.shape.clone()), ("<f4", shape));
            assert_eq!(a.f32s(), (0..n).map(|i| i as f32).collect::<Vec<_>>());
        }
        // numpy writes 1-D shapes as "(n,)".
        assert!(String::from_utf8_lossy(&header("<i8", &[7])).contains("'shape': (7,)"));
    }

    #[test]
    fn strings_are_fixed_width_utf32() {
        let mut out = Vec::new();
        write_str(&mut out, &["grid", "lhs"]).unwrap();
        let a = read(&mut out.as_slice()).unwrap();
        assert_eq!(a.descr, "<U4");
        assert_eq!(a.data.len(), 2 * 4 * 4);
        assert_eq!(&a.data[16..20], &u32::from('l').to_le_bytes());
        assert_eq!(&a.data[28..32], &[0; 4], "padding");
    }
}
