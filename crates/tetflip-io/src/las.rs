//! ASPRS LAS and LAZ (compressed LAS) LiDAR files, read with the `las` crate
//! (`laz` feature for LAZ).
//!
//! A LAS point stores x, y, z as 32-bit integers; the coordinate is `integer ×
//! scale + offset` with the scale and offset of the header. This reader computes it
//! with one fused multiply-add, so each coordinate is the `f64` nearest to the
//! exact value (the `las` crate's own accessor rounds twice). Per-point fields:
//! `intensity`, `classification`, `rgb` (16-bit) and `gps_time` where the point
//! format has them.

use std::io::Cursor;
use std::path::Path;

use super::points::{no_columns, PointSet, ReadOptions};
use super::{Error, Field, Point};

/// Points decoded per batch (bounds the memory a lying header can claim).
const BATCH: u64 = 1 << 20;

/// The little-endian unsigned field of `n` bytes at byte `o`, where the bytes
/// hold it.
fn le_field(bytes: &[u8], o: u64, n: usize) -> Option<u64> {
    let o = usize::try_from(o).ok()?;
    bytes
        .get(o..o.checked_add(n)?)
        .map(|b| b.iter().rev().fold(0u64, |v, &x| (v << 8) | u64::from(x)))
}

/// The point count, record length and offset to the points a LAS header
/// announces (the 64-bit count of LAS 1.4 where the legacy 32-bit one is 0, as
/// the `las` crate reads them), where the bytes hold them.
fn announced(bytes: &[u8]) -> Option<(u64, u64, u64)> {
    let le = |o: u64, n: usize| le_field(bytes, o, n);
    let (minor, offset, len, legacy) = (le(25, 1)?, le(96, 4)?, le(105, 2)?, le(107, 4)?);
    let count = match (minor >= 4, legacy) {
        (true, 0) => le(247, 8).unwrap_or(0),
        _ => legacy,
    };
    Some((count, len, offset))
}

/// Where the first extended VLR of a LAS 1.4 file starts and the length its
/// header announces, where the bytes hold both (the `las` crate reads only that
/// one: its data are allocated before they are read).
fn first_evlr(bytes: &[u8]) -> Option<(u64, u64)> {
    let le = |o: u64, n: usize| le_field(bytes, o, n);
    let (major, minor) = (le(24, 1)?, le(25, 1)?);
    if (major, minor) < (1, 4) {
        return None;
    }
    let (start, count) = (le(235, 8)?, le(243, 4)?);
    if start == 0 || count == 0 {
        return None;
    }
    // Its header: reserved (2), user id (16), record id (2), then the length.
    Some((start, le(start.checked_add(20)?, 8)?))
}

/// Parse a LAS or LAZ file.
pub fn parse_las(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    no_columns(path, opts, "LAS")?;
    let bad = |e: las::Error| Error::in_file(path, format!("not a readable LAS/LAZ file: {e}"));
    // The las crate may panic on input it does not expect; a panic here is a bad file.
    let guarded = |f: &mut dyn FnMut() -> Result<PointSet, Error>| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|_| {
            Err(Error::in_file(
                path,
                "not a readable LAS/LAZ file (the LAS reader failed on it)",
            ))
        })
    };
    // A count whose bytes pass 2^64 is a bad file (the crate multiplies unchecked).
    if let Some((count, len, offset)) = announced(bytes) {
        if count.checked_mul(len).and_then(|b| b.checked_add(offset)).is_none() {
            return Err(Error::in_file(
                path,
                format!("not a readable LAS/LAZ file: the header announces {count} points of {len} bytes"),
            ));
        }
    }
    // An extended VLR that would run past the end of the file: the crate
    // would allocate its announced length first (for a huge one, an abort).
    if let Some((start, len)) = first_evlr(bytes) {
        let end = start.checked_add(60).and_then(|e| e.checked_add(len));
        if end.is_none_or(|e| e > bytes.len() as u64) {
            return Err(Error::in_file(
                path,
                format!(
                    "truncated: the extended VLR at byte {start} announces {len} bytes of data, but the file has {} bytes",
                    bytes.len()
                ),
            ));
        }
    }
    guarded(&mut || {
        let mut reader = las::Reader::new(Cursor::new(bytes.to_vec())).map_err(bad)?;
        let header = reader.header().clone();
        let n = header.number_of_points();
        let t = *header.transforms();
        super::points::check_count(path, n)?;
        let record = u64::from(header.point_format().len());
        if !header.point_format().is_compressed && n.saturating_mul(record) > bytes.len() as u64 {
            return Err(Error::in_file(
                path,
                format!(
                    "truncated: the header announces {n} points of {record} bytes but the file has {} bytes",
                    bytes.len()
                ),
            ));
        }
        let cap = n.min(bytes.len() as u64) as usize;
        let mut points: Vec<Point> = Vec::with_capacity(cap);
        let mut intensity = Vec::with_capacity(cap);
        let mut class = Vec::with_capacity(cap);
        let mut rgb = Vec::new();
        let mut gps = Vec::new();
        let mut skipped = 0u64;
        let mut read = 0u64;
        while read < n {
            let pd = reader.read_points(BATCH.min(n - read)).map_err(|e| match e {
                las::Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => Error::in_file(
                    path,
                    format!(
                        "truncated: the header announces {n} points of {record} bytes; the file ends before point {}",
                        read + BATCH.min(n - read)
                    ),
                ),
                e => bad(e),
            })?;
            if pd.is_empty() {
                break;
            }
            read += pd.len() as u64;
            let xs = pd.x_raw().zip(pd.y_raw()).zip(pd.z_raw());
            let mut keep = Vec::with_capacity(pd.len());
            for ((x, y), z) in xs {
                let p = [
                    f64::from(x).mul_add(t.x.scale, t.x.offset),
                    f64::from(y).mul_add(t.y.scale, t.y.offset),
                    f64::from(z).mul_add(t.z.scale, t.z.offset),
                ];
                let ok = p.iter().all(|c| c.is_finite());
                if !ok && !opts.skip_non_finite {
                    return Err(Error::in_file(
                        path,
                        format!(
                            "point {}: non-finite coordinate (the header's scale or offset)",
                            points.len()
                        ),
                    ));
                }
                skipped += u64::from(!ok);
                keep.push(ok);
                if ok {
                    points.push(p);
                }
            }
            let kept = |v: &bool| *v;
            intensity.extend(
                pd.intensity()
                    .zip(&keep)
                    .filter(|(_, k)| kept(k))
                    .map(|(v, _)| f64::from(v)),
            );
            class.extend(
                pd.classification()
                    .zip(&keep)
                    .filter(|(_, k)| kept(k))
                    .map(|(v, _)| f64::from(v)),
            );
            if let Some(c) = pd.rgb() {
                for ((r, g, b), _) in c.zip(&keep).filter(|(_, k)| kept(k)) {
                    rgb.extend([f64::from(r), f64::from(g), f64::from(b)]);
                }
            }
            if let Some(g) = pd.gps_time() {
                gps.extend(g.zip(&keep).filter(|(_, k)| kept(k)).map(|(v, _)| v));
            };
        }
        if read < n {
            return Err(Error::in_file(
                path,
                format!("the header announces {n} points but the file holds {read}"),
            ));
        }
        let mut fields = vec![
            Field::new("intensity", 1, intensity),
            Field::new("classification", 1, class),
        ];
        if !rgb.is_empty() {
            fields.push(Field::new("rgb", 3, rgb));
        }
        if !gps.is_empty() {
            fields.push(Field::new("gps_time", 1, gps));
        }
        let mut notes = Vec::new();
        if skipped > 0 {
            notes.push(super::points::skipped_note(skipped));
        }
        Ok(PointSet {
            points,
            index_base: 0,
            fields,
            notes,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A LAS file of `pts` (raw integers) with the given scale and offset.
    fn las_file(pts: &[(f64, f64, f64)], scale: f64, offset: f64) -> Vec<u8> {
        file(pts, scale, offset, false)
    }

    /// The same, compressed (LAZ) when `laz`.
    fn file(pts: &[(f64, f64, f64)], scale: f64, offset: f64, laz: bool) -> Vec<u8> {
        let mut b = las::Builder::from((1, 2));
        b.point_format = las::point::Format::new(2).unwrap();
        b.point_format.is_compressed = laz;
        b.transforms = las::Vector {
            x: las::Transform { scale, offset },
            y: las::Transform { scale, offset },
            z: las::Transform { scale, offset },
        };
        let header = b.into_header().unwrap();
        let mut w = las::Writer::new(Cursor::new(Vec::new()), header).unwrap();
        {
            for &(x, y, z) in pts {
                let p = las::Point {
                    x,
                    y,
                    z,
                    intensity: 7,
                    color: Some(las::Color {
                        red: 1,
                        green: 2,
                        blue: 65535,
                    }),
                    ..Default::default()
                };
                w.write_point(p).unwrap();
            }
        }
        w.into_inner().unwrap().into_inner()
    }

    fn parse(b: &[u8]) -> Result<PointSet, String> {
        parse_las(Path::new("s.las"), b, &ReadOptions::default()).map_err(|e| e.to_string())
    }

    #[test]
    fn scale_and_offset_applied_with_one_rounding() {
        let b = las_file(&[(1000.01, 2000.02, 3.03), (1000.5, 2000.25, -3.0)], 0.01, 1000.0);
        let s = parse(&b).unwrap();
        assert_eq!(s.points.len(), 2);
        // 1000.01 is stored as round((1000.01 - 1000) / 0.01) = 1.
        assert_eq!(s.points[0][0], 1f64.mul_add(0.01, 1000.0));
        assert_eq!(s.points[1][2], (-100300f64).mul_add(0.01, 1000.0));
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["intensity", "classification", "rgb"]);
        assert_eq!(s.fields[2].values[..3], [1.0, 2.0, 65535.0]);
    }

    #[test]
    fn laz_reads_as_its_las() {
        let pts: Vec<(f64, f64, f64)> = (0..5000)
            .map(|i| (i as f64 * 0.01, (i % 7) as f64, -(i as f64) * 0.002))
            .collect();
        let las = parse(&file(&pts, 0.001, 0.0, false)).unwrap();
        let laz_bytes = file(&pts, 0.001, 0.0, true);
        let laz = parse_las(Path::new("s.laz"), &laz_bytes, &ReadOptions::default()).unwrap();
        assert_eq!(laz.points, las.points);
        assert_eq!(laz.fields, las.fields);
        assert!(
            laz_bytes.len() < las.points.len() * 26 / 2,
            "LAZ of {} bytes",
            laz_bytes.len()
        );
        // Truncated compressed data is an error, not a panic.
        let cut = &laz_bytes[..laz_bytes.len() * 2 / 3];
        let e = parse_las(Path::new("s.laz"), cut, &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.laz: "), "{e}");
    }

    #[test]
    fn bad_files() {
        let mut b = las_file(&[(1.0, 2.0, 3.0)], 0.001, 0.0);
        let e = parse(&b[..b.len() - 5]).unwrap_err();
        assert!(e.starts_with("s.las: truncated: the header announces 1 points"), "{e}");
        b[0] = b'X';
        let e = parse(&b).unwrap_err();
        assert!(e.starts_with("s.las: not a readable LAS/LAZ file: "), "{e}");
        assert!(parse(b"LASF")
            .unwrap_err()
            .starts_with("s.las: not a readable LAS/LAZ file"));
        // A LAS 1.4 count whose bytes pass 2^64 (the crate would overflow on it).
        let mut b = las_file(&[(1.0, 2.0, 3.0)], 0.001, 0.0);
        b[25] = 4;
        b[107..111].copy_from_slice(&[0; 4]);
        b.resize(b.len().max(255), 0);
        b[247..255].copy_from_slice(&u64::MAX.to_le_bytes());
        let e = parse(&b).unwrap_err();
        assert!(
            e.starts_with("s.las: not a readable LAS/LAZ file: the header announces 18446744073709551615 points"),
            "{e}"
        );
    }

    /// A LAS 1.4 file whose extended VLR announces more bytes than the file has
    /// (found by the `parse_points` fuzz target: 2.8·10¹⁴ bytes, which the `las`
    /// crate allocated before reading, and the process aborted): an error naming
    /// the record; one that fits is read.
    #[test]
    fn an_extended_vlr_longer_than_the_file_is_an_error() {
        let mut b = las::Builder::from((1, 4));
        b.point_format = las::point::Format::new(0).unwrap();
        b.evlrs.push(las::Vlr {
            user_id: "tetflip".into(),
            record_id: 7,
            description: "test".into(),
            data: vec![1, 2, 3],
        });
        let header = b.into_header().unwrap();
        let mut w = las::Writer::new(Cursor::new(Vec::new()), header).unwrap();
        w.write_point(las::Point {
            x: 1.0,
            y: 2.0,
            z: 3.0,
            ..Default::default()
        })
        .unwrap();
        let mut bytes = w.into_inner().unwrap().into_inner();
        let (start, len) = first_evlr(&bytes).unwrap();
        assert_eq!((start as usize + 63, len), (bytes.len(), 3));
        assert_eq!(parse(&bytes).unwrap().points, [[1.0, 2.0, 3.0]]);
        for huge in [4u64, 279_275_953_389_572, u64::MAX - 10] {
            bytes[start as usize + 20..start as usize + 28].copy_from_slice(&huge.to_le_bytes());
            let e = parse(&bytes).unwrap_err();
            assert!(
                e.starts_with(&format!(
                    "s.las: truncated: the extended VLR at byte {start} announces {huge} bytes of data"
                )),
                "{e}"
            );
        }
    }
}
