//! Byte-level helpers shared by the binary writers and readers: numbers written
//! through a 64 KiB buffer, a streaming base64 encoder, a base64 decoder, and a
//! byte-counting writer.

use std::io::{self, Write};

/// Buffer size of [`write_items`].
const CHUNK: usize = 1 << 16;

/// Write each item of `items` through `put` (which appends its bytes to a buffer),
/// flushing the buffer to `w` every 64 KiB: one `write_all` per chunk, not per number.
pub(crate) fn write_items<W, I, F>(w: &mut W, items: I, mut put: F) -> io::Result<()>
where
    W: Write + ?Sized,
    I: IntoIterator,
    F: FnMut(&mut Vec<u8>, I::Item),
{
    let mut buf = Vec::with_capacity(CHUNK + 256);
    for it in items {
        put(&mut buf, it);
        if buf.len() >= CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// A writer that base64-encodes (standard alphabet, `=` padding, no line breaks)
/// what it is given into `inner`; [`Base64Writer::finish`] writes the last group.
pub(crate) struct Base64Writer<'a, W: Write + ?Sized> {
    inner: &'a mut W,
    pending: [u8; 3],
    n_pending: usize,
    out: Vec<u8>,
}

impl<'a, W: Write + ?Sized> Base64Writer<'a, W> {
    pub(crate) fn new(inner: &'a mut W) -> Self {
        Base64Writer {
            inner,
            pending: [0; 3],
            n_pending: 0,
            out: Vec::with_capacity(CHUNK + 8),
        }
    }

    fn group(out: &mut Vec<u8>, g: [u8; 3], n: usize) {
        let v = (u32::from(g[0]) << 16) | (u32::from(g[1]) << 8) | u32::from(g[2]);
        let c = [(v >> 18) & 63, (v >> 12) & 63, (v >> 6) & 63, v & 63].map(|k| B64[k as usize]);
        out.extend_from_slice(&c[..n + 1]);
        out.extend(std::iter::repeat_n(b'=', 3 - n));
    }

    /// Write the final (padded) group and flush.
    pub(crate) fn finish(mut self) -> io::Result<()> {
        if self.n_pending > 0 {
            let mut g = [0u8; 3];
            g[..self.n_pending].copy_from_slice(&self.pending[..self.n_pending]);
            Self::group(&mut self.out, g, self.n_pending);
        }
        self.inner.write_all(&self.out)
    }
}

impl<W: Write + ?Sized> Write for Base64Writer<'_, W> {
    fn write(&mut self, mut data: &[u8]) -> io::Result<usize> {
        let n = data.len();
        while self.n_pending > 0 && self.n_pending < 3 && !data.is_empty() {
            self.pending[self.n_pending] = data[0];
            self.n_pending += 1;
            data = &data[1..];
        }
        if self.n_pending == 3 {
            Self::group(&mut self.out, self.pending, 3);
            self.n_pending = 0;
        }
        if self.n_pending > 0 {
            return Ok(n);
        }
        let mut chunks = data.chunks_exact(3);
        for g in &mut chunks {
            Self::group(&mut self.out, [g[0], g[1], g[2]], 3);
            if self.out.len() >= CHUNK {
                self.inner.write_all(&self.out)?;
                self.out.clear();
            }
        }
        let rest = chunks.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.n_pending = rest.len();
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Decode base64 (standard alphabet; whitespace ignored; `=` padding ends a group).
/// `None` on any other character or a dangling single character.
pub(crate) fn base64_decode(text: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let mut acc = 0u32;
    let mut n = 0;
    for &c in text {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' => {
                // Padding: flush the partial group, start afresh (VTK concatenates
                // separately encoded header and data).
                match n {
                    0 => {}
                    2 => out.push((acc >> 4) as u8),
                    3 => out.extend_from_slice(&[(acc >> 10) as u8, (acc >> 2) as u8]),
                    _ => return None,
                }
                acc = 0;
                n = 0;
                continue;
            }
            c if c.is_ascii_whitespace() => continue,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        n += 1;
        if n == 4 {
            out.extend_from_slice(&[(acc >> 16) as u8, (acc >> 8) as u8, acc as u8]);
            acc = 0;
            n = 0;
        }
    }
    match n {
        0 => {}
        2 => out.push((acc >> 4) as u8),
        3 => out.extend_from_slice(&[(acc >> 10) as u8, (acc >> 2) as u8]),
        _ => return None,
    }
    Some(out)
}

/// A writer that counts the bytes passed on to `inner`.
pub(crate) struct Counting<'a, W: Write + ?Sized> {
    pub(crate) inner: &'a mut W,
    pub(crate) count: u64,
}

impl<W: Write + ?Sized> Write for Counting<'_, W> {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(data)?;
        self.count += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enc(parts: &[&[u8]]) -> String {
        let mut v = Vec::new();
        let mut w = Base64Writer::new(&mut v);
        for p in parts {
            w.write_all(p).unwrap();
        }
        w.finish().unwrap();
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn base64_known_values() {
        assert_eq!(enc(&[b""]), "");
        assert_eq!(enc(&[b"f"]), "Zg==");
        assert_eq!(enc(&[b"fo"]), "Zm8=");
        assert_eq!(enc(&[b"foo"]), "Zm9v");
        assert_eq!(enc(&[b"fo", b"ob", b"a", b"r"]), "Zm9vYmFy");
        assert_eq!(base64_decode(b"Zm9v YmFy\n").unwrap(), b"foobar");
        assert_eq!(base64_decode(b"Zg==Zm8=").unwrap(), b"ffo");
        assert_eq!(base64_decode(b"Z"), None);
        assert_eq!(base64_decode(b"Zm9*"), None);
    }

    #[test]
    fn base64_round_trip_across_chunks() {
        let data: Vec<u8> = (0..200_001u32).map(|i| (i * 7 + i / 3) as u8).collect();
        let pieces: Vec<&[u8]> = data.chunks(1001).collect();
        assert_eq!(base64_decode(enc(&pieces).as_bytes()).unwrap(), data);
    }
}
