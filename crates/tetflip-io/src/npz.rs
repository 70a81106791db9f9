//! numpy `.npz` writer: a zip archive of `.npy` arrays, as `numpy.savez` writes.
//!
//! Arrays: `points` (`float64`, shape `(n, 3)`), `tetrahedra` (`int32`, or
//! `int64` past 2³¹ points; shape `(m, 4)`), `point_data/NAME` and
//! `cell_data/NAME` (`float64`, shape `(n,)`/`(m,)` for one component, else
//! `(count, components)`); all little-endian, C order, `.npy` format 1.0.
//! `numpy.load(path)["cell_data/volume"]` reads one back.
//!
//! The archive is written here rather than with a zip crate: entries are
//! *stored* (numpy does not compress `savez` either, and floating-point data
//! barely compresses), so all it takes is the local headers, the central
//! directory and the end record; every size is known before its data is
//! written, and only the CRC-32 is patched in afterwards (one seek per entry),
//! so nothing is buffered. Entries or offsets of 4 GiB or more get zip64 extra
//! fields and the archive the zip64 end records (10⁸ tetrahedra already make a
//! 1.6 GB array).
//!
//! Orientation: `tetrahedra` rows are tetflip's positively oriented tetrahedra,
//! `det[b−a, c−a, d−a] > 0`, unchanged (`scipy.spatial.Delaunay`'s simplices have
//! no fixed orientation).

use std::io::{self, Seek, SeekFrom, Write};

use super::encode::{write_items, Counting};
use super::MeshData;

/// One array: name, numpy dtype, shape, and how to write its bytes.
struct Entry<'a> {
    name: String,
    descr: &'static str,
    shape: Vec<usize>,
    data: Data<'a>,
}

enum Data<'a> {
    Points(&'a [[f64; 3]]),
    Tets(&'a [[u32; 4]], bool),
    Reals(&'a [f64]),
    Ints(&'a [i64]),
    Sizes(&'a [usize]),
    Small(&'a [u32]),
    Shifts(&'a [[i8; 3]]),
}

/// A named array for [`write_arrays`].
pub enum NpzArray<'a> {
    /// `float64`, shape `(n,)`.
    F64(&'a str, &'a [f64]),
    /// `float64`, shape `(n, 3)`.
    Points(&'a str, &'a [[f64; 3]]),
    /// `int64`, shape `(n,)`.
    I64(&'a str, &'a [i64]),
    /// `int64` (offsets), shape `(n,)`.
    Offsets(&'a str, &'a [usize]),
    /// `int32` (indices below 2³¹), shape `(n,)`.
    Indices(&'a str, &'a [u32]),
    /// `int8`, shape `(n, 3)`.
    Shifts(&'a str, &'a [[i8; 3]]),
}

impl Data<'_> {
    fn nbytes(&self) -> u64 {
        (match self {
            Data::Points(p) => 24 * p.len(),
            Data::Tets(t, wide) => t.len() * if *wide { 32 } else { 16 },
            Data::Reals(v) => 8 * v.len(),
            Data::Ints(v) => 8 * v.len(),
            Data::Sizes(v) => 8 * v.len(),
            Data::Small(v) => 4 * v.len(),
            Data::Shifts(v) => 3 * v.len(),
        }) as u64
    }

    fn write<W: Write + ?Sized>(&self, w: &mut W) -> io::Result<()> {
        match self {
            Data::Points(p) => write_items(w, p.iter(), |b, p| {
                for x in p {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }),
            Data::Tets(t, true) => write_items(w, t.iter().flatten(), |b, &v| {
                b.extend_from_slice(&i64::from(v).to_le_bytes())
            }),
            Data::Tets(t, false) => write_items(w, t.iter().flatten(), |b, &v| {
                b.extend_from_slice(&(v as i32).to_le_bytes())
            }),
            Data::Reals(v) => write_items(w, v.iter(), |b, x| b.extend_from_slice(&x.to_le_bytes())),
            Data::Ints(v) => write_items(w, v.iter(), |b, x| b.extend_from_slice(&x.to_le_bytes())),
            Data::Sizes(v) => write_items(w, v.iter(), |b, &x| b.extend_from_slice(&(x as i64).to_le_bytes())),
            Data::Small(v) => write_items(w, v.iter(), |b, &x| b.extend_from_slice(&(x as i32).to_le_bytes())),
            Data::Shifts(v) => write_items(w, v.iter(), |b, x| b.extend(x.iter().map(|&k| k as u8))),
        }
    }
}

/// The `.npy` (format 1.0) header of an array: magic, version, header length,
/// the dict padded with spaces to a multiple of 64 bytes, ending in a newline.
pub(crate) fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let total = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat(total.next_multiple_of(64) - total));
    dict.push('\n');
    let mut h = b"\x93NUMPY\x01\x00".to_vec();
    h.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    h.extend_from_slice(dict.as_bytes());
    h
}

/// Passes bytes on and keeps their CRC-32.
struct Crc<'a, W: Write + ?Sized> {
    inner: &'a mut W,
    crc: crc32fast::Hasher,
}

impl<W: Write + ?Sized> Write for Crc<'_, W> {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(data)?;
        self.crc.update(&data[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

const ZIP64: u32 = 0xFFFF_FFFF;
/// 1980-01-01 00:00, the earliest DOS date.
const DOS_DATE: u16 = 0x21;

/// Write `mesh` as a `.npz` archive (stored entries, zip64 where needed).
pub fn write<W: Write + Seek + ?Sized>(w: &mut W, mesh: &MeshData<'_>) -> io::Result<()> {
    let wide = mesh.points.len() > i32::MAX as usize;
    let mut entries = vec![
        Entry {
            name: "points".into(),
            descr: "<f8",
            shape: vec![mesh.points.len(), 3],
            data: Data::Points(mesh.points),
        },
        Entry {
            name: "tetrahedra".into(),
            descr: if wide { "<i8" } else { "<i4" },
            shape: vec![mesh.tets.len(), 4],
            data: Data::Tets(mesh.tets, wide),
        },
    ];
    for (prefix, fields) in [("point_data", mesh.point_data), ("cell_data", mesh.cell_data)] {
        for f in fields {
            let shape = if f.components == 1 {
                vec![f.len()]
            } else {
                vec![f.len(), f.components]
            };
            entries.push(Entry {
                name: format!("{prefix}/{}", f.name),
                descr: "<f8",
                shape,
                data: Data::Reals(&f.values),
            });
        }
    }

    write_entries(w, &entries)
}

/// Write named arrays as a `.npz` archive, as `numpy.savez(path, **arrays)` would.
pub fn write_arrays<W: Write + Seek + ?Sized>(w: &mut W, arrays: &[NpzArray<'_>]) -> io::Result<()> {
    let entries: Vec<Entry> = arrays
        .iter()
        .map(|a| {
            let (name, descr, shape, data) = match *a {
                NpzArray::F64(n, v) => (n, "<f8", vec![v.len()], Data::Reals(v)),
                NpzArray::Points(n, v) => (n, "<f8", vec![v.len(), 3], Data::Points(v)),
                NpzArray::I64(n, v) => (n, "<i8", vec![v.len()], Data::Ints(v)),
                NpzArray::Offsets(n, v) => (n, "<i8", vec![v.len()], Data::Sizes(v)),
                NpzArray::Indices(n, v) => (n, "<i4", vec![v.len()], Data::Small(v)),
                NpzArray::Shifts(n, v) => (n, "|i1", vec![v.len(), 3], Data::Shifts(v)),
            };
            Entry {
                name: name.to_string(),
                descr,
                shape,
                data,
            }
        })
        .collect();
    write_entries(w, &entries)
}

/// The archive of `entries`, stored.
fn write_entries<W: Write + Seek + ?Sized>(w: &mut W, entries: &[Entry<'_>]) -> io::Result<()> {
    let start = w.stream_position()?;
    let mut c = Counting {
        inner: &mut *w,
        count: 0,
    };
    // (name, crc, size, local header offset) for the central directory.
    let mut central = Vec::new();
    for e in entries {
        let header = npy_header(e.descr, &e.shape);
        let size = header.len() as u64 + e.data.nbytes();
        let offset = c.count;
        let name = format!("{}.npy", e.name);
        let big = size >= u64::from(ZIP64);
        let mut local = Vec::with_capacity(30 + name.len() + 20);
        local.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        local.extend_from_slice(&(if big { 45u16 } else { 20 }).to_le_bytes());
        local.extend_from_slice(&[0, 0, 0, 0]); // flags, method: stored
        local.extend_from_slice(&0u16.to_le_bytes()); // time
        local.extend_from_slice(&DOS_DATE.to_le_bytes());
        local.extend_from_slice(&0u32.to_le_bytes()); // CRC-32, patched below
        let small = if big { ZIP64 } else { size as u32 };
        local.extend_from_slice(&small.to_le_bytes());
        local.extend_from_slice(&small.to_le_bytes());
        local.extend_from_slice(&(name.len() as u16).to_le_bytes());
        local.extend_from_slice(&(if big { 20u16 } else { 0 }).to_le_bytes());
        local.extend_from_slice(name.as_bytes());
        if big {
            local.extend_from_slice(&1u16.to_le_bytes());
            local.extend_from_slice(&16u16.to_le_bytes());
            local.extend_from_slice(&size.to_le_bytes());
            local.extend_from_slice(&size.to_le_bytes());
        }
        c.write_all(&local)?;
        let mut crc = Crc {
            inner: &mut c,
            crc: crc32fast::Hasher::new(),
        };
        crc.write_all(&header)?;
        e.data.write(&mut crc)?;
        let crc = crc.crc.finalize();
        c.inner.seek(SeekFrom::Start(start + offset + 14))?;
        c.inner.write_all(&crc.to_le_bytes())?;
        c.inner.seek(SeekFrom::Start(start + c.count))?;
        central.push((name, crc, size, offset));
    }

    let cd_start = c.count;
    for (name, crc, size, offset) in &central {
        let mut extra = Vec::new();
        if *size >= u64::from(ZIP64) {
            extra.extend_from_slice(&size.to_le_bytes());
            extra.extend_from_slice(&size.to_le_bytes());
        }
        if *offset >= u64::from(ZIP64) {
            extra.extend_from_slice(&offset.to_le_bytes());
        }
        let mut d = Vec::with_capacity(46 + name.len() + 28);
        d.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        let version: u16 = if extra.is_empty() { 20 } else { 45 };
        d.extend_from_slice(&version.to_le_bytes()); // made by (MS-DOS attributes)
        d.extend_from_slice(&version.to_le_bytes()); // needed
        d.extend_from_slice(&[0, 0, 0, 0]);
        d.extend_from_slice(&0u16.to_le_bytes());
        d.extend_from_slice(&DOS_DATE.to_le_bytes());
        d.extend_from_slice(&crc.to_le_bytes());
        let small = if *size >= u64::from(ZIP64) { ZIP64 } else { *size as u32 };
        d.extend_from_slice(&small.to_le_bytes());
        d.extend_from_slice(&small.to_le_bytes());
        d.extend_from_slice(&(name.len() as u16).to_le_bytes());
        let extra_len = if extra.is_empty() { 0 } else { 4 + extra.len() as u16 };
        d.extend_from_slice(&extra_len.to_le_bytes());
        d.extend_from_slice(&[0; 8]); // comment length, disk, internal and external attributes
        d.extend_from_slice(&[0; 2]);
        let off = if *offset >= u64::from(ZIP64) {
            ZIP64
        } else {
            *offset as u32
        };
        d.extend_from_slice(&off.to_le_bytes());
        d.extend_from_slice(name.as_bytes());
        if !extra.is_empty() {
            d.extend_from_slice(&1u16.to_le_bytes());
            d.extend_from_slice(&(extra.len() as u16).to_le_bytes());
            d.extend_from_slice(&extra);
        }
        c.write_all(&d)?;
    }
    let cd_size = c.count - cd_start;
    let n = central.len() as u64;
    let zip64 = cd_start >= u64::from(ZIP64) || cd_size >= u64::from(ZIP64) || n >= 0xFFFF;
    if zip64 {
        let record = c.count;
        let mut z = Vec::with_capacity(76);
        z.extend_from_slice(&0x0606_4b50u32.to_le_bytes());
        z.extend_from_slice(&44u64.to_le_bytes());
        z.extend_from_slice(&45u16.to_le_bytes());
        z.extend_from_slice(&45u16.to_le_bytes());
        z.extend_from_slice(&[0; 8]); // this disk, the central directory's disk
        z.extend_from_slice(&n.to_le_bytes());
        z.extend_from_slice(&n.to_le_bytes());
        z.extend_from_slice(&cd_size.to_le_bytes());
        z.extend_from_slice(&cd_start.to_le_bytes());
        z.extend_from_slice(&0x0706_4b50u32.to_le_bytes());
        z.extend_from_slice(&0u32.to_le_bytes());
        z.extend_from_slice(&record.to_le_bytes());
        z.extend_from_slice(&1u32.to_le_bytes());
        c.write_all(&z)?;
    }
    let mut end = Vec::with_capacity(22);
    end.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    end.extend_from_slice(&[0; 4]);
    let n16 = n.min(0xFFFF) as u16;
    end.extend_from_slice(&n16.to_le_bytes());
    end.extend_from_slice(&n16.to_le_bytes());
    end.extend_from_slice(&(cd_size.min(u64::from(ZIP64)) as u32).to_le_bytes());
    end.extend_from_slice(&(cd_start.min(u64::from(ZIP64)) as u32).to_le_bytes());
    end.extend_from_slice(&0u16.to_le_bytes());
    c.write_all(&end)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Field;
    use std::io::Cursor;

    fn u32_at(b: &[u8], k: usize) -> u32 {
        u32::from_le_bytes(b[k..k + 4].try_into().unwrap())
    }

    #[test]
    fn npy_headers() {
        let h = npy_header("<f8", &[5, 3]);
        assert_eq!(h.len() % 64, 0);
        assert!(h.starts_with(b"\x93NUMPY\x01\x00"));
        let dict = std::str::from_utf8(&h[10..]).unwrap();
        assert!(dict.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (5, 3), }"));
        assert!(dict.ends_with(" \n"));
        assert_eq!(u16::from_le_bytes([h[8], h[9]]) as usize, h.len() - 10);
        assert!(std::str::from_utf8(&npy_header("<f8", &[7])[10..])
            .unwrap()
            .contains("'shape': (7,)"));
    }

    #[test]
    fn archive_layout() {
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let vol = [Field::new("volume", 1, vec![1.0 / 6.0])];
        let mesh = MeshData {
            points: &pts,
            tets: &[[0, 1, 2, 3]],
            point_data: &[],
            cell_data: &vol,
        };
        let mut cur = Cursor::new(Vec::new());
        write(&mut cur, &mesh).unwrap();
        let b = cur.into_inner();
        // First entry: points.npy, stored, CRC of its bytes.
        assert_eq!(u32_at(&b, 0), 0x0403_4b50);
        let size = u32_at(&b, 18) as usize;
        assert_eq!(&b[30..40], b"points.npy");
        let data = &b[40..40 + size];
        assert_eq!(size, 128 + 96);
        assert_eq!(u32_at(&b, 14), crc32fast::hash(data));
        assert_eq!(&data[128 + 24..128 + 32], &1.0f64.to_le_bytes());
        // End record: 3 entries, central directory where it says.
        let end = b.len() - 22;
        assert_eq!(u32_at(&b, end), 0x0605_4b50);
        assert_eq!(u16::from_le_bytes([b[end + 10], b[end + 11]]), 3);
        let cd = u32_at(&b, end + 16) as usize;
        assert_eq!(u32_at(&b, cd), 0x0201_4b50);
        assert_eq!(cd + u32_at(&b, end + 12) as usize, end);
        let names: Vec<&[u8]> = ["points.npy", "tetrahedra.npy", "cell_data/volume.npy"]
            .map(str::as_bytes)
            .to_vec();
        for n in names {
            assert!(b.windows(n.len()).any(|w| w == n));
        }
    }
}
