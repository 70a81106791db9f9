//! The short fuzzing run of CI: every parser on thousands of seeded mutations of
//! valid files (bytes flipped, inserted, deleted, chunks repeated, hostile
//! tokens spliced in). Each must return a result that keeps its promises or an
//! error naming the file — never panic. The open-ended runs use the cargo-fuzz
//! targets in `fuzz/` (`cargo +nightly fuzz run parse_plain`, `parse_node`,
//! `parse_ele`, `parse_vtu`).

use std::path::Path;

use tetflip_io::{points, tetgen, vtu};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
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
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(5) {
            0 if !v.is_empty() => {
                let i = rng.below(v.len());
                v[i] ^= 1 << rng.below(8);
            }
            1 => v.insert(at, rng.next() as u8),
            2 if at < v.len() => {
                let end = (at + 1 + rng.below(16)).min(v.len());
                v.drain(at..end);
            }
            3 if at < v.len() => {
                let end = (at + 1 + rng.below(64)).min(v.len());
                let chunk = v[at..end].to_vec();
                for _ in 0..1 + rng.below(3) {
                    v.splice(at..at, chunk.iter().copied());
                }
            }
            _ => {
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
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

fn vtu_seed() -> Vec<u8> {
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let mut out = Vec::new();
    vtu::write_vtu(&mut out, &pts, &[[0, 1, 2, 3], [1, 2, 3, 4]]).unwrap();
    out
}

const RUNS: usize = 20_000;

#[test]
fn plain_and_node_parsers_never_panic() {
    let mut rng = Rng(1);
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
    let mut rng = Rng(2);
    let seed = ele_seed();
    for _ in 0..RUNS {
        let data = mutate(&mut rng, &seed);
        let (base, n) = (rng.below(2) as u64, rng.below(8));
        match tetgen::parse_ele(Path::new("m.ele"), &data, base, n) {
            Ok(tets) => assert!(tets.iter().flatten().all(|&v| (v as usize) < n)),
            Err(e) => assert!(e.to_string().starts_with("m.ele"), "{e}"),
        }
    }
}

#[test]
fn vtu_parser_never_panics() {
    let mut rng = Rng(3);
    let seed = vtu_seed();
    assert!(vtu::parse_vtu(Path::new("m.vtu"), &seed).is_ok());
    for _ in 0..RUNS {
        let data = mutate(&mut rng, &seed);
        match vtu::parse_vtu(Path::new("m.vtu"), &data) {
            Ok(m) => assert!(m.tets.iter().flatten().all(|&v| (v as usize) < m.n_points)),
            Err(e) => assert!(e.to_string().starts_with("m.vtu"), "{e}"),
        }
    }
}
