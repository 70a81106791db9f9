//! Fuzz target: every point-file reader (text, .node, PLY, PCD, OFF, OBJ, LAS, .npy)
//! on arbitrary bytes; the first byte picks the format and the options. Each must
//! return finite points with per-point fields of the right length, or an error
//! naming the file, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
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

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let format = FORMATS[usize::from(pick & 7)];
    let opts = ReadOptions {
        format: Some(format),
        columns: match (pick >> 3) & 3 {
            1 => Some("2,3,1".parse().unwrap()),
            2 => Some("x,z,y".parse().unwrap()),
            _ => None,
        },
        skip_non_finite: pick & 32 != 0,
    };
    match parse_points(Path::new("fuzz.in"), bytes, format, &opts, pick & 64 != 0) {
        Ok(set) => {
            assert!(!set.points.is_empty());
            assert!(set.points.iter().flatten().all(|x| x.is_finite()));
            for f in &set.fields {
                assert_eq!(f.values.len(), f.components * set.points.len(), "field {}", f.name);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.in"), "{e}"),
    }
});
