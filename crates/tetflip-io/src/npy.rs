//! NumPy `.npy` arrays (format versions 1–3): an `(n, k)` array, `k >= 3`, of
//! floats or integers of any size and byte order, C or Fortran order. x, y, z are
//! columns 1–3 unless [`ReadOptions::columns`] picks others (by 1-based number);
//! the other columns become per-point fields `column4`, `column5`, ....

use std::path::Path;

use super::points::{at_byte, pick_xyz, Collector, Columns, PointSet, ReadOptions};
use super::scalar::Scalar;
use super::Error;

/// The array's description, from the header dictionary.
struct Header {
    scalar: Scalar,
    little: bool,
    fortran: bool,
    shape: Vec<u64>,
    start: usize,
}

fn header(path: &Path, bytes: &[u8]) -> Result<Header, Error> {
    if !bytes.starts_with(b"\x93NUMPY") || bytes.len() < 10 {
        return Err(Error::in_file(path, "not a NumPy .npy file (no \\x93NUMPY magic)"));
    }
    let (len, at): (usize, usize) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(Error::in_file(path, format!("unsupported .npy format version {v}"))),
    };
    let dict = bytes
        .get(at..at.saturating_add(len))
        .ok_or_else(|| at_byte(path, bytes.len(), "truncated .npy header"))?;
    let dict = std::str::from_utf8(dict).map_err(|_| at_byte(path, at, "the .npy header is not text"))?;
    let value = |key: &str| -> Result<&str, Error> {
        let k = dict
            .find(&format!("'{key}'"))
            .ok_or_else(|| at_byte(path, at, format!("the .npy header has no '{key}'")))?;
        let rest = dict[k + key.len() + 2..].trim_start();
        Ok(rest.strip_prefix(':').unwrap_or(rest).trim_start())
    };
    let descr = value("descr")?;
    if descr.starts_with('[') {
        return Err(at_byte(
            path,
            at,
            "structured .npy arrays are not supported; save an (n, 3) float array",
        ));
    }
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or_else(|| at_byte(path, at, "the .npy 'descr' is not a string"))?;
    let mut chars = descr.chars();
    let order = chars.next();
    let ty = chars.as_str();
    let little = match order {
        Some('<' | '|' | '=') => true,
        Some('>') => false,
        _ => return Err(at_byte(path, at, format!("unsupported .npy dtype '{descr}'"))),
    };
    let scalar = match ty {
        "f4" => Scalar::F32,
        "f8" => Scalar::F64,
        "i1" => Scalar::I8,
        "u1" => Scalar::U8,
        "i2" => Scalar::I16,
        "u2" => Scalar::U16,
        "i4" => Scalar::I32,
        "u4" => Scalar::U32,
        "i8" => Scalar::I64,
        "u8" => Scalar::U64,
        _ => {
            return Err(at_byte(
                path,
                at,
                format!("unsupported .npy dtype '{descr}' (floats or integers of 1 to 8 bytes)"),
            ))
        }
    };
    let fortran = value("fortran_order")?.starts_with("True");
    let shape = value("shape")?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| at_byte(path, at, "the .npy 'shape' is not a tuple"))?;
    let shape: Vec<u64> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<u64>())
        .collect::<Result<_, _>>()
        .map_err(|_| at_byte(path, at, format!("invalid .npy shape ({shape})")))?;
    Ok(Header {
        scalar,
        little,
        fortran,
        shape,
        start: at + len,
    })
}

/// Parse a `.npy` point array.
pub fn parse_npy(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    let h = header(path, bytes)?;
    let (n, k) = match h.shape.as_slice() {
        [n, k] if *k >= 3 => (*n, *k),
        _ => {
            let s: Vec<String> = h.shape.iter().map(u64::to_string).collect();
            return Err(Error::in_file(
                path,
                format!(
                    "expected an array of shape (n, 3) or (n, k >= 3), found ({})",
                    s.join(", ")
                ),
            ));
        }
    };
    super::points::check_count(path, n)?;
    if k > crate::text::MAX_COLUMNS as u64 {
        return Err(Error::in_file(
            path,
            format!(
                "the array has {k} columns; at most {} are read",
                crate::text::MAX_COLUMNS
            ),
        ));
    }
    let size = h.scalar.size() as u128;
    let need = u128::from(n) * u128::from(k) * size;
    let have = (bytes.len() - h.start) as u128;
    if need > have {
        return Err(at_byte(
            path,
            bytes.len(),
            format!("truncated: the array ({n}, {k}) needs {need} bytes but {have} follow the header"),
        ));
    }
    if let Some(Columns::Names(_)) = opts.columns {
        return Err(Error::in_file(
            path,
            "a .npy array has no column names; give --columns as numbers",
        ));
    }
    let names: Vec<String> = (1..=k).map(|c| format!("column{c}")).collect();
    let xyz =
        pick_xyz(&names, opts.columns.as_ref(), true, "column", "columns").map_err(|e| Error::in_file(path, e))?;
    let (n, k) = (n as usize, k as usize);
    let s = h.scalar.size();
    let at = |i: usize, j: usize| h.start + s * if h.fortran { j * n + i } else { i * k + j };
    let extra: Vec<usize> = (0..k).filter(|j| !xyz.contains(j)).collect();
    let mut out = Collector::new(extra.len(), n, opts);
    let read = |i: usize, j: usize| h.scalar.read(bytes, at(i, j), h.little).expect("size checked above");
    for i in 0..n {
        let p = [read(i, xyz[0]), read(i, xyz[1]), read(i, xyz[2])];
        if out.push(p, extra.iter().map(|&j| read(i, j))).is_err() {
            return Err(at_byte(path, at(i, 0), format!("row {i}: non-finite coordinate")));
        }
    }
    Ok(out.finish(extra.iter().map(|&j| names[j].clone()).collect(), Vec::new()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An .npy file as numpy writes it (version 1, header padded to 64 bytes).
    pub(crate) fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut dict = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + dict.len() + 1) % 64 != 0 {
            dict.push(' ');
        }
        dict.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&(dict.len() as u16).to_le_bytes());
        b.extend_from_slice(dict.as_bytes());
        b.extend_from_slice(data);
        b
    }

    fn parse(b: &[u8], opts: &ReadOptions) -> Result<PointSet, String> {
        parse_npy(Path::new("a.npy"), b, opts).map_err(|e| e.to_string())
    }

    #[test]
    fn orders_and_types() {
        let vals = [1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0];
        let le: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let s = parse(&npy("<f8", false, "(2, 3)", &le), &ReadOptions::default()).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        let s = parse(&npy("<f8", true, "(2, 3)", &le), &ReadOptions::default()).unwrap();
        assert_eq!(s.points, vec![[1.0, 3.0, 5.0], [2.0, 4.0, 6.0]]);
        let be: Vec<u8> = vals.iter().flat_map(|v| (*v as f32).to_be_bytes()).collect();
        let s = parse(&npy(">f4", false, "(2, 3)", &be), &ReadOptions::default()).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        let ints: Vec<u8> = (0i32..8).flat_map(|v| v.to_le_bytes()).collect();
        let opts = ReadOptions {
            columns: Some("2,3,4".parse().unwrap()),
            ..Default::default()
        };
        let s = parse(&npy("<i4", false, "(2, 4)", &ints), &opts).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [5.0, 6.0, 7.0]]);
        assert_eq!(s.fields[0].name, "column1");
        assert_eq!(s.fields[0].values, vec![0.0, 4.0]);
    }

    #[test]
    fn malformed_arrays() {
        let d = ReadOptions::default();
        let le: Vec<u8> = [1.0f64; 5].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert!(parse(&npy("<f8", false, "(2, 3)", &le), &d)
            .unwrap_err()
            .contains("truncated: the array (2, 3) needs 48 bytes but 40 follow"));
        assert_eq!(
            parse(&npy("<f8", false, "(6,)", &le), &d).unwrap_err(),
            "a.npy: expected an array of shape (n, 3) or (n, k >= 3), found (6)"
        );
        assert!(parse(&npy("<c16", false, "(1, 3)", &le), &d)
            .unwrap_err()
            .contains("unsupported .npy dtype '<c16'"));
        assert_eq!(
            parse(b"\x93NUMPX", &d).unwrap_err(),
            "a.npy: not a NumPy .npy file (no \\x93NUMPY magic)"
        );
        let nan: Vec<u8> = [1.0, f64::NAN, 3.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert!(parse(&npy("<f8", false, "(1, 3)", &nan), &d)
            .unwrap_err()
            .ends_with("row 0: non-finite coordinate"));
    }
}
