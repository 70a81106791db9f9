//! The short fuzzing run of CI: every parser on thousands of seeded mutations of
//! valid files (bytes flipped, inserted, deleted, chunks repeated, hostile
//! tokens spliced in). Each must return a result that keeps its promises or an
//! error naming the file — never panic. The open-ended runs use the cargo-fuzz
//! targets in `fuzz/` (`cargo +nightly fuzz run parse_plain`, `parse_node`,
//! `parse_ele`, `parse_vtu`).

use std::path::Path;

use tetflip_core::Rng;
use tetflip_io::{points, tetgen, vtu};

/// `0..n` from the project's one generator.
fn below(rng: &mut Rng, n: usize) -> usize {
    rng.below(n.max(1) as u64) as usize
}

const TOKENS: &[&str] = &[
    "nan",
    "-inf",
    "inf",
    "1e999",
    "-0",
    "0x10",
    "1e-400",
    "18446744073709551616",
    "-1",
    "4294967295",
    "\n",
    "\r\n",
    "#",
    ",",
    "<",
    ">",
    "\"",
    "</DataArray>",
    "<Piece NumberOfPoints=\"9\" NumberOfCells=\"2\">",
    "\u{0}",
    "é",
    "  ",
];

/// One mutation of `seed`.
fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + below(rng, 4) {
        let at = below(rng, v.len() + 1);
        match below(rng, 5) {
            0 if !v.is_empty() => {
                let i = below(rng, v.len());
                v[i] ^= 1 << below(rng, 8);
            }
            1 => v.insert(at, rng.next_u64() as u8),
            2 if at < v.len() => {
                let end = (at + 1 + below(rng, 16)).min(v.len());
                v.drain(at..end);
            }
            3 if at < v.len() => {
                let end = (at + 1 + below(rng, 64)).min(v.len());
                let chunk = v[at..end].to_vec();
                for _ in 0..1 + below(rng, 3) {
                    v.splice(at..at, chunk.iter().copied());
                }
            }
            _ => {
                let t = TOKENS[below(rng, TOKENS.len())].as_bytes();
                v.splice(at..at, t.iter().copied());
            }
        }
    }
    v
}

fn plain_seed() -> Vec<u8> {
    b"# points\n0 0 0\n1, 0, 0\n0 1 0 # third\n0 0 1\n0.25 0.25 0.25\n1e-300 2e300 -0.0\n".to_vec()
}

fn node_seed() -> Vec<u8> {
    b"5 3 1 1\n1 0 0 0 7 0\n2 1 0 0 7 1\n3 0 1 0 7 0\n4 0 0 1 7 1\n5 0.2 0.2 0.2 7 0\n".to_vec()
}

fn ele_seed() -> Vec<u8> {
    b"2 4 0\n0 0 1 2 3\n1 1 2 3 4\n# end\n".to_vec()
}

fn vtu_seed(encoding: vtu::VtuEncoding) -> Vec<u8> {
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let mut out = std::io::Cursor::new(Vec::new());
    let mesh = tetflip_io::MeshData::new(&pts, &[[0, 1, 2, 3], [1, 2, 3, 4]]);
    vtu::write(&mut out, &mesh, encoding).unwrap();
    out.into_inner()
}

const RUNS: usize = 20_000;

#[test]
fn plain_and_node_parsers_never_panic() {
    let mut rng = Rng::new(1);
    for (seed, node) in [(plain_seed(), false), (node_seed(), true)] {
        for _ in 0..RUNS {
            let data = mutate(&mut rng, &seed);
            let r = if node {
                points::parse_node(Path::new("m.node"), &data)
            } else {
                points::parse_plain(Path::new("m.txt"), &data)
            };
            match r {
                Ok(set) => assert!(set.points.iter().flatten().all(|x| x.is_finite())),
                Err(e) => {
                    let m = e.to_string();
                    assert!(m.starts_with("m.node") || m.starts_with("m.txt"), "{m}");
                }
            }
        }
    }
}

#[test]
fn ele_parser_never_panics() {
    let mut rng = Rng::new(2);
    let seed = ele_seed();
    for _ in 0..RUNS {
        let data = mutate(&mut rng, &seed);
        let (base, n) = (below(&mut rng, 2) as u64, below(&mut rng, 8));
        match tetgen::parse_ele(Path::new("m.ele"), &data, base, n) {
            Ok(tets) => assert!(tets.iter().flatten().all(|&v| (v as usize) < n)),
            Err(e) => assert!(e.to_string().starts_with("m.ele"), "{e}"),
        }
    }
}

#[test]
fn vtu_parser_never_panics() {
    let mut rng = Rng::new(3);
    use vtu::VtuEncoding::*;
    for encoding in [Ascii, Raw, RawZlib, Base64] {
        let seed = vtu_seed(encoding);
        assert!(vtu::parse_vtu(Path::new("m.vtu"), &seed).is_ok());
        for _ in 0..RUNS / 4 {
            let data = mutate(&mut rng, &seed);
            match vtu::parse_vtu(Path::new("m.vtu"), &data) {
                Ok(m) => assert!(m.tets.iter().flatten().all(|&v| (v as usize) < m.n_points)),
                Err(e) => assert!(e.to_string().starts_with("m.vtu"), "{e}"),
            }
        }
    }
}
