//! The hostile-input table of docs/hostile-inputs.md, row by row: each input is
//! either triangulated and certified (`tetflip verify` exits 0), or refused with
//! exit code 2 and the exact message, and no output file.

use std::fs;
use std::path::Path;
use std::process::Command;

use tetflip_core::Rng;

const BIN: &str = env!("CARGO_BIN_EXE_tetflip");

/// What a row must do.
enum Expect {
    /// Triangulated with every algorithm, written, and certified Delaunay.
    Certified,
    /// Refused: exit code 2 and this message after `tetflip: error: FILE`.
    Refused(&'static str),
}

/// `tetflip triangulate INPUT -o OUT`.
fn triangulate(input: &Path, out: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        "triangulate".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    c
}

/// `name` in `dir`: `n` uniform random points (seeded), as text.
fn random_input(dir: &Path, name: &str, n: usize, seed: u64) -> std::path::PathBuf {
    let mut u = Rng::new(seed);
    let pts: Vec<[f64; 3]> = (0..n).map(|_| [u.uniform(), u.uniform(), u.uniform()]).collect();
    let input = dir.join(name);
    fs::write(&input, text(&pts)).unwrap();
    input
}

/// The names of the files in `dir`, sorted (none if it does not exist).
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn text(rows: &[[f64; 3]]) -> String {
    rows.iter()
        .map(|p| format!("{:?} {:?} {:?}\n", p[0], p[1], p[2]))
        .collect()
}

/// The rows: name, file content, expectation.
fn rows() -> Vec<(&'static str, String, Expect)> {
    let mut u = Rng::new(1);
    let cube: Vec<[f64; 3]> = (0..60).map(|_| [u.uniform(), u.uniform(), u.uniform()]).collect();
    let scaled = |s: f64| -> Vec<[f64; 3]> { cube.iter().map(|p| p.map(|x| x * s)).collect() };
    let with = |extra: &str| format!("{}{extra}", text(&cube));
    let mut far: Vec<[f64; 3]> = cube.clone();
    far.extend((0..10).map(|_| {
        [
            (u.uniform() - 0.5) * 1e150,
            (u.uniform() - 0.5) * 1e150,
            (u.uniform() - 0.5) * 1e150,
        ]
    }));
    let big = (1u64 << 53) as f64;
    let near53: Vec<[f64; 3]> = (0..60)
        .map(|_| {
            [
                big - (u.uniform() * 16.0).floor(),
                big - (u.uniform() * 16.0).floor(),
                big - (u.uniform() * 16.0).floor(),
            ]
        })
        .collect();
    let subnormal: Vec<[f64; 3]> = cube.iter().map(|p| p.map(|x| (x * 1000.0).round() * 5e-324)).collect();
    let flat = |s: f64| -> Vec<[f64; 3]> { cube.iter().map(|p| [p[0] * s, p[1] * s, s]).collect() };
    let line: Vec<[f64; 3]> = cube.iter().map(|p| [p[0], 2.0 * p[0], 4.0 * p[0]]).collect();
    vec![
        (
            "NaN",
            with("0.5 nan 0.5\n"),
            Expect::Refused(":61: non-finite coordinate \"nan\""),
        ),
        (
            "+inf",
            with("0.5 0.5 inf\n"),
            Expect::Refused(":61: non-finite coordinate \"inf\""),
        ),
        (
            "-inf",
            with("-inf 0.5 0.5\n"),
            Expect::Refused(":61: non-finite coordinate \"-inf\""),
        ),
        ("1e300", text(&scaled(1e300)), Expect::Certified),
        ("1e-300", text(&scaled(1e-300)), Expect::Certified),
        ("subnormals", text(&subnormal), Expect::Certified),
        ("mixed 1 and 1e150", text(&far), Expect::Certified),
        ("integers near 2^53", text(&near53), Expect::Certified),
        (
            "-0.0 and 0.0",
            with("-0.0 0.0 -0.0\n0.0 0.0 0.0\n0.0 -0.0 0.0\n"),
            Expect::Certified,
        ),
        (
            "all duplicates",
            "0.5 0.25 0.125\n".repeat(20),
            Expect::Refused(": need at least 4 distinct points to triangulate, got 1"),
        ),
        (
            "3 points",
            text(&cube[..3]),
            Expect::Refused(": need at least 4 distinct points to triangulate, got 3"),
        ),
        (
            "all co-planar",
            text(&flat(1.0)),
            Expect::Refused(": all points are co-planar: there is no tetrahedron to build"),
        ),
        (
            "all co-planar at 1e300",
            text(&flat(1e300)),
            Expect::Refused(": all points are co-planar: there is no tetrahedron to build"),
        ),
        (
            "all collinear",
            text(&line),
            Expect::Refused(": all points are collinear: there is no tetrahedron to build"),
        ),
        (
            "empty file",
            String::new(),
            Expect::Refused(": no points found (the file is empty or only comments)"),
        ),
        (
            "a huge line without newline",
            vec!["1.0"; 3_000_000].join(" "),
            Expect::Refused(":1: more than 1024 columns; a point file has one point per line"),
        ),
    ]
}

#[test]
fn every_row_of_the_hostile_input_table() {
    let dir = tempfile::tempdir().unwrap();
    for (k, (name, content, expect)) in rows().into_iter().enumerate() {
        let input = dir.path().join(format!("row{k}.txt"));
        fs::write(&input, &content).unwrap();
        match expect {
            Expect::Certified => {
                for alg in ["fast", "trsph1", "fast-flips"] {
                    let out = dir.path().join(format!("row{k}-{alg}.ele"));
                    let o = triangulate(&input, &out).args(["--algorithm", alg]).output().unwrap();
                    assert_eq!(
                        o.status.code(),
                        Some(0),
                        "{name} {alg}: {}",
                        String::from_utf8_lossy(&o.stderr)
                    );
                    let v = Command::new(BIN)
                        .args(["verify".as_ref(), input.as_os_str(), out.as_os_str()])
                        .output()
                        .unwrap();
                    assert_eq!(
                        v.status.code(),
                        Some(0),
                        "{name} {alg}: {}",
                        String::from_utf8_lossy(&v.stdout)
                    );
                }
            }
            Expect::Refused(msg) => {
                let out = dir.path().join(format!("row{k}.ele"));
                let o = triangulate(&input, &out).output().unwrap();
                assert_eq!(o.status.code(), Some(2), "{name}");
                let want = format!("tetflip: error: {}{msg}\n", input.display());
                assert_eq!(String::from_utf8_lossy(&o.stderr), want, "{name}");
                assert!(!Path::new(&out).exists(), "{name}: no partial output");
                assert!(!out.with_extension("node").exists(), "{name}: no partial output");
            }
        }
    }
}

/// Ctrl-C at any moment (reading, triangulating or writing) leaves no file
/// behind: neither output nor temporary.
#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_no_file() {
    use std::time::{Duration, Instant};
    let dir = tempfile::tempdir().unwrap();
    let input = random_input(dir.path(), "big.txt", 150_000, 5);
    let out_dir = dir.path().join("out");
    // A full run, to know how long one takes here.
    let t0 = Instant::now();
    let full = triangulate(&input, &out_dir.join("m.ele"))
        .args(["--neigh", "--face"])
        .output()
        .unwrap();
    assert_eq!(full.status.code(), Some(0));
    let total = t0.elapsed();
    fs::remove_dir_all(&out_dir).unwrap();
    for frac in [0.1, 0.3, 0.5, 0.7, 0.85, 0.95] {
        let mut child = triangulate(&input, &out_dir.join("m.ele"))
            .args(["--neigh", "--face"])
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_secs_f64(total.as_secs_f64() * frac));
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let status = child.wait().unwrap();
        let left = names_in(&out_dir);
        if status.success() {
            // Finished before the signal: the complete set, nothing else.
            assert_eq!(left.len(), 4, "{left:?}");
            fs::remove_dir_all(&out_dir).unwrap();
        } else if !left.is_empty() {
            // The signal came after the last rename (the run was ending): the
            // complete set, never a part of it or a temporary file.
            assert_eq!(left.len(), 4, "after Ctrl-C at {frac} of the run: {left:?}");
            assert!(left.iter().all(|f| !f.contains(".tmp")), "{left:?}");
            fs::remove_dir_all(&out_dir).unwrap();
        }
    }
}

/// Ctrl-C while the output set is being renamed into place (a pause between the
/// renames makes the moment wide): the interrupt waits for the last rename, so
/// the whole set is left, never a part of it, and the process still dies of it.
#[cfg(unix)]
#[test]
fn an_interrupt_during_the_renames_leaves_the_whole_set() {
    use std::os::unix::process::ExitStatusExt;
    use std::time::{Duration, Instant};
    let dir = tempfile::tempdir().unwrap();
    let input = random_input(dir.path(), "small.txt", 2_000, 6);
    let out_dir = dir.path().join("out");
    let mut child = triangulate(&input, &out_dir.join("m.ele"))
        .args(["--neigh", "--face"])
        .env("TETFLIP_COMMIT_PAUSE_MS", "400")
        .spawn()
        .unwrap();
    let finals = || -> Vec<String> { names_in(&out_dir).into_iter().filter(|f| !f.contains(".tmp")).collect() };
    // Wait for the first file renamed into place: the others are 400 ms apart.
    let t0 = Instant::now();
    while finals().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no output appeared");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(finals().len() < 4, "the pause did not hold the renames apart");
    let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(libc::SIGINT),
        "the process dies of the interrupt: {status:?}"
    );
    let left = names_in(&out_dir);
    assert_eq!(
        left,
        ["m.ele", "m.face", "m.neigh", "m.node"],
        "the whole set, nothing else"
    );
}
