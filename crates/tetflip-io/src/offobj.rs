//! The vertices of polygon-mesh files: OFF and Wavefront OBJ. Faces are not read.
//!
//! OFF: a keyword `[ST][C][N]OFF` (`4OFF`/`nOFF`, other dimensions, and `OFF
//! BINARY` are refused), the counts `#vertices #faces [#edges]` (on the keyword's
//! line or the next), then one vertex per line: `x y z`, then the normal with `N`,
//! the colour (3 or 4 numbers) with `C`. `#` starts a comment.
//!
//! OBJ: every `v x y z [w]` line is a vertex (`v x y z r g b`, the colour extension
//! of MeshLab and others, adds a per-point `rgb` when every vertex has it); other
//! statements are ignored.

use std::path::Path;

use super::points::{no_columns, Collector, PointSet, ReadOptions};
use super::{content_lines, parse_coord, parse_index, Error};

/// Parse an OFF file's vertices.
pub fn parse_off(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    no_columns(path, opts, "OFF")?;
    let mut lines = content_lines(path, bytes);
    let (kl, first) = lines
        .next()
        .transpose()?
        .ok_or_else(|| Error::in_file(path, "empty OFF file (no OFF keyword)"))?;
    let mut words = first.split_whitespace();
    let key = words.next().unwrap_or("");
    let Some(prefix) = key.strip_suffix("OFF") else {
        return Err(Error::at(
            path,
            kl,
            format!("not an OFF file (the first word is \"{key}\", not OFF)"),
        ));
    };
    let (mut st, mut colour, mut normal) = (false, false, false);
    let mut rest = prefix;
    for (tag, flag) in [("ST", &mut st), ("C", &mut colour), ("N", &mut normal)] {
        if let Some(r) = rest.strip_prefix(tag) {
            *flag = true;
            rest = r;
        }
    }
    if !rest.is_empty() {
        return Err(Error::at(
            path,
            kl,
            format!("unsupported OFF variant \"{key}\" (only 3-D [ST][C][N]OFF)"),
        ));
    }
    let mut counts: Vec<(usize, String)> = words.map(|w| (kl, w.to_string())).collect();
    if counts.first().is_some_and(|(_, w)| w == "BINARY") {
        return Err(Error::at(
            path,
            kl,
            "binary OFF is not supported; convert it to text OFF",
        ));
    }
    while counts.is_empty() {
        let (ln, line) = lines
            .next()
            .transpose()?
            .ok_or_else(|| Error::in_file(path, "the OFF file ends before its vertex count"))?;
        counts = line.split_whitespace().map(|w| (ln, w.to_string())).collect();
    }
    let (cl, nv) = &counts[0];
    let nv = parse_index(path, *cl, nv, "vertex count")?;
    super::points::check_count(path, nv)?;
    let extra = if normal { 3 } else { 0 };
    let mut out = Collector::new(extra, nv.min(1 << 20) as usize, opts);
    let mut colours: Vec<f64> = Vec::new();
    let mut colour_comps = 0usize;
    for v in 0..nv {
        let (ln, line) = lines
            .next()
            .transpose()?
            .ok_or_else(|| Error::in_file(path, format!("the header announces {nv} vertices but the file has {v}")))?;
        let toks: Vec<&str> = line.split_whitespace().collect();
        let need = 3 + extra;
        if toks.len() < need {
            return Err(Error::at(
                path,
                ln,
                format!("expected at least {need} numbers for vertex {v}, found {}", toks.len()),
            ));
        }
        let mut nums = Vec::with_capacity(toks.len());
        for t in &toks {
            nums.push(
                t.parse::<f64>()
                    .map_err(|_| Error::at(path, ln, format!("invalid number \"{t}\"")))?,
            );
        }
        if colour {
            // Geomview's order: x y z [normal] [colour] [s t]; the colour has what is left.
            let c = toks.len().saturating_sub(need + if st { 2 } else { 0 }).min(4);
            if v == 0 {
                if c < 3 {
                    return Err(Error::at(path, ln, "a COFF vertex needs 3 or 4 colour numbers"));
                }
                colour_comps = c;
            } else if c < colour_comps {
                return Err(Error::at(
                    path,
                    ln,
                    format!("expected {colour_comps} colour numbers as on the first vertex"),
                ));
            }
            colours.extend_from_slice(&nums[need..need + colour_comps]);
        }
        let p = [nums[0], nums[1], nums[2]];
        if out.push(p, nums[3..3 + extra].iter().copied()).is_err() {
            for t in &toks[..3] {
                parse_coord(path, ln, t)?;
            }
        }
    }
    let names = if normal {
        ["nx", "ny", "nz"].map(String::from).to_vec()
    } else {
        Vec::new()
    };
    let mut set = out.finish(names, Vec::new());
    // A COFF file without vertices has no colour count, and so no colour field.
    if colour && nv > 0 && set.notes.is_empty() {
        let name = if colour_comps == 4 { "rgba" } else { "rgb" };
        set.fields.push(super::Field::new(name, colour_comps, colours));
    } else if colour && nv > 0 {
        set.notes
            .push("the vertex colours were left out (points were skipped)".into());
    }
    Ok(set)
}

/// Parse an OBJ file's `v` lines.
pub fn parse_obj(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    no_columns(path, opts, "OBJ")?;
    let mut out = Collector::new(3, 1 << 10, opts);
    let mut all_rgb = true;
    for item in content_lines(path, bytes) {
        let (ln, line) = item?;
        let mut toks = line.split_whitespace();
        if toks.next() != Some("v") {
            continue;
        }
        let nums: Vec<&str> = toks.collect();
        if !(3..=7).contains(&nums.len()) {
            return Err(Error::at(
                path,
                ln,
                format!("a vertex line needs 3 to 7 numbers, found {}", nums.len()),
            ));
        }
        let mut v = [0.0f64; 7];
        for (slot, t) in v.iter_mut().zip(&nums) {
            *slot = t
                .parse::<f64>()
                .map_err(|_| Error::at(path, ln, format!("invalid number \"{t}\"")))?;
        }
        all_rgb &= nums.len() == 6;
        if out.push([v[0], v[1], v[2]], v[3..6].iter().copied()).is_err() {
            for t in &nums[..3] {
                parse_coord(path, ln, t)?;
            }
        }
    }
    let names = ["red", "green", "blue"].map(String::from).to_vec();
    let mut set = out.finish(names, Vec::new());
    if !all_rgb || set.points.is_empty() {
        set.fields.clear();
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn off(text: &str) -> Result<PointSet, String> {
        parse_off(Path::new("m.off"), text.as_bytes(), &ReadOptions::default()).map_err(|e| e.to_string())
    }

    fn obj(text: &str) -> Result<PointSet, String> {
        parse_obj(Path::new("m.obj"), text.as_bytes(), &ReadOptions::default()).map_err(|e| e.to_string())
    }

    #[test]
    fn off_variants() {
        let s = off("OFF\n# comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(s.points, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let s = off("OFF 2 0 0\n1 2 3\n4 5 6\n").unwrap();
        assert_eq!(s.points.len(), 2);
        let s = off("CNOFF\n2 0 0\n1 2 3 0 0 1 255 0 0 255\n4 5 6 1 0 0 0 255 0 255\n").unwrap();
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["normals", "rgba"]);
        assert_eq!(s.fields[1].values, vec![255.0, 0.0, 0.0, 255.0, 0.0, 255.0, 0.0, 255.0]);
    }

    #[test]
    fn off_errors() {
        assert_eq!(
            off("OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap_err(),
            "m.off: the header announces 3 vertices but the file has 2"
        );
        assert_eq!(
            off("4OFF\n1 0 0\n0 0 0 0\n").unwrap_err(),
            "m.off:1: unsupported OFF variant \"4OFF\" (only 3-D [ST][C][N]OFF)"
        );
        assert_eq!(
            off("OFF BINARY\n").unwrap_err(),
            "m.off:1: binary OFF is not supported; convert it to text OFF"
        );
        assert_eq!(
            off("PLY\n").unwrap_err(),
            "m.off:1: not an OFF file (the first word is \"PLY\", not OFF)"
        );
        assert_eq!(off("OFF\n1 0 0\n1 x 3\n").unwrap_err(), "m.off:3: invalid number \"x\"");
        assert_eq!(
            off("OFF\n1 0 0\n1 inf 3\n").unwrap_err(),
            "m.off:3: non-finite coordinate \"inf\""
        );
    }

    #[test]
    fn off_colour_edge_cases_found_by_fuzzing() {
        // An empty COFF file has no colour count (it asserted in Field::new).
        let s = off("COFF\n0\n").unwrap();
        assert!(s.points.is_empty() && s.fields.is_empty());
        // ST with too few numbers for the texture coordinates (it underflowed).
        assert_eq!(
            off("STCOFF\n1 0 0\n1 2 3\n").unwrap_err(),
            "m.off:3: a COFF vertex needs 3 or 4 colour numbers"
        );
        let s = off("STCOFF\n1 0 0\n1 2 3 0.5 0.5 0.5 0 1\n").unwrap();
        assert_eq!(s.fields[0].values, vec![0.5, 0.5, 0.5]);
    }

    #[test]
    fn obj_vertices() {
        let s = obj("# made\nmtllib a.mtl\nv 1 2 3\nvn 0 0 1\nv 4 5 6 1.0\nf 1 2 2\n").unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert!(s.fields.is_empty());
        let s = obj("v 1 2 3 0.5 0.25 1\nv 4 5 6 0 0 0\n").unwrap();
        assert_eq!(s.fields[0].name, "rgb");
        assert_eq!(
            obj("v 1 2\n").unwrap_err(),
            "m.obj:1: a vertex line needs 3 to 7 numbers, found 2"
        );
        assert_eq!(obj("v 1 2 z\n").unwrap_err(), "m.obj:1: invalid number \"z\"");
    }
}
