//! The fuzz seeds of `parse_points` (fuzz/seeds/parse_points) are valid files of
//! each format, so the fuzzer starts from inputs that reach deep into every reader.

use std::path::Path;
use tetflip_io::points::{parse_points, PointFormat, ReadOptions};

const FORMATS: [PointFormat; 8] = [
    PointFormat::Text,
    PointFormat::Node,
    PointFormat::Ply,
    PointFormat::Pcd,
    PointFormat::Off,
    PointFormat::Obj,
    PointFormat::Las,
    PointFormat::Npy,
];

#[test]
fn every_seed_reads_as_five_points() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds/parse_points");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        let format = FORMATS[usize::from(data[0] & 7)];
        let opts = ReadOptions {
            format: Some(format),
            ..Default::default()
        };
        let set =
            parse_points(&path, &data[1..], format, &opts, false).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(set.points.len(), 5, "{}", path.display());
        assert_eq!(set.points[4], [0.5, 0.5, 0.5], "{}", path.display());
        for f in &set.fields {
            assert_eq!(f.len(), 5, "{}: field {}", path.display(), f.name);
        }
        seen += 1;
    }
    assert!(seen >= 11, "only {seen} seeds in {}", dir.display());
}

#[test]
fn more_points_than_a_triangulation_can_have_is_refused_at_the_header() {
    assert_eq!(tetflip_io::points::MAX_POINTS, tetflip_core::MAX_POINTS as u64);
    let n = tetflip_io::points::MAX_POINTS + 1;
    let files: [(&str, String); 4] = [
        ("a.node", format!("{n} 3 0 0\n0 0 0 0\n")),
        ("a.ply", format!("ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n")),
        ("a.pcd", format!("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH {n}\nPOINTS {n}\nDATA binary\n")),
        ("a.off", format!("OFF\n{n} 0 0\n0 0 0\n")),
    ];
    for (name, text) in files {
        let path = Path::new(name);
        let format = PointFormat::from_extension(&name[2..]).unwrap();
        let e = parse_points(path, text.as_bytes(), format, &ReadOptions::default(), false).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{name}: the file announces {n} points, more than the {} a triangulation can have",
                n - 1
            ),
            "{name}"
        );
    }
}
