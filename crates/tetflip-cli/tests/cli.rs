//! End-to-end tests of the `tetflip` binary.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_tetflip");

fn run(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    let mut cmd = Command::new(BIN);
    for a in args {
        cmd.arg(a);
    }
    cmd.output().expect("run tetflip")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The 8 corners of the unit cube (scaled by 2) and its centre.
const CUBE: &str = "# cube corners and centre\n\
0 0 0\n2 0 0\n0 2 0\n2 2 0\n0 0 2\n2 0 2\n0 2 2\n2 2 2\n1 1 1 # centre\n";

fn cube_points() -> Vec<[f64; 3]> {
    CUBE.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// Names of the files in `dir` (sorted).
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn det(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])
}

/// Data lines (after the comment and header lines) of a TetGen file, as integers.
fn table(path: &Path) -> (Vec<i64>, Vec<Vec<i64>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let header = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    let rows = lines
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn cube_to_tetgen_and_verify() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    let out = dir.path().join("mesh/cube.ele");
    let o = run(&[&"triangulate", &input, &"-o", &out, &"--neigh", &"--face"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        files(&dir.path().join("mesh")),
        ["cube.ele", "cube.face", "cube.neigh", "cube.node"]
    );

    let pts = cube_points();
    let stem = dir.path().join("mesh/cube");
    // .node: all points, 0-based.
    let node = fs::read_to_string(stem.with_extension("node")).unwrap();
    assert!(
        node.starts_with("# written by tetflip\n9 3 0 0\n0 0.0 0.0 0.0\n"),
        "{node}"
    );
    // .ele: positively oriented tetrahedra.
    let (h, tets) = table(&stem.with_extension("ele"));
    assert_eq!(h, [tets.len() as i64, 4, 0]);
    assert!(
        tets.len() >= 12,
        "the centre is a vertex of every tetrahedron: {}",
        tets.len()
    );
    for (i, t) in tets.iter().enumerate() {
        assert_eq!(t[0], i as i64);
        let p = |k: usize| pts[t[k] as usize];
        assert!(det(p(1), p(2), p(3), p(4)) > 0.0, "tet {i} {t:?}");
    }
    // .neigh: neighbour k opposite node k, symmetric, -1 on the hull.
    let (h, nb) = table(&stem.with_extension("neigh"));
    assert_eq!(h, [tets.len() as i64, 4]);
    let mut hull = 0;
    for (i, row) in nb.iter().enumerate() {
        for k in 0..4 {
            let n = row[k + 1];
            if n == -1 {
                hull += 1;
                continue;
            }
            let shared: Vec<i64> = (0..4).filter(|&j| j != k).map(|j| tets[i][j + 1]).collect();
            let other = &tets[n as usize][1..];
            assert!(shared.iter().all(|v| other.contains(v)), "tet {i} face {k}");
            assert!(nb[n as usize][1..].contains(&(i as i64)));
        }
    }
    // .face: the hull faces, outward: every point on or behind each face.
    let (h, faces) = table(&stem.with_extension("face"));
    assert_eq!(h, [faces.len() as i64, 0]);
    assert_eq!(faces.len(), hull);
    assert_eq!(faces.len(), 12, "two triangles per cube side");
    for f in &faces {
        let q = |k: usize| pts[f[k] as usize];
        for p in &pts {
            assert!(det(q(1), q(2), q(3), *p) <= 0.0, "face {f:?} not outward");
        }
        assert!(det(q(1), q(2), q(3), [1.0, 1.0, 1.0]) < 0.0);
    }

    let o = run(&[&"verify", &input, &out]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("OK: valid Delaunay triangulation"),
        "{}",
        stdout(&o)
    );
    let o = run(&[&"verify", &input, &out, &"--json"]);
    assert_eq!(code(&o), 0);
    let j = stdout(&o);
    assert!(
        j.contains("\"valid\": true") && j.contains("\"delaunay\": true") && j.contains("\"ntet\": "),
        "{j}"
    );

    // Verifying against the written .node works too (and a .node OUT names the same files).
    let o = run(&[&"verify", &stem.with_extension("node"), &out]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn node_output_name_and_one_based_node_input() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("# one-based\n9 3 1 1\n");
    for (i, p) in cube_points().iter().enumerate() {
        text += &format!("{} {} {} {} 0.5 {}\n", i + 1, p[0], p[1], p[2], i % 2);
    }
    let input = write(dir.path(), "in.node", &text);
    let out = dir.path().join("out.node");
    let o = run(&[&"triangulate", &input, &"-o", &out]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(files(dir.path()), ["in.node", "out.ele", "out.node"]);
    // out.ele is 0-based (its sibling out.node says so), whatever IN is.
    let o = run(&[&"verify", &input, &dir.path().join("out.ele")]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));

    // A 1-based .ele with no sibling .node takes IN's base.
    let (_, tets) = table(&dir.path().join("out.ele"));
    let mut ele = format!("{} 4 0\n", tets.len());
    for t in &tets {
        ele += &format!("{} {} {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1, t[4] + 1);
    }
    let one = write(dir.path(), "one.ele", &ele);
    let o = run(&[&"verify", &input, &one]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
}

#[test]
fn cube_to_vtu_and_verify() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.xyz", CUBE);
    let out = dir.path().join("a/b/cube.vtu");
    let o = run(&[&"triangulate", &input, &"-o", &out, &"--stats"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let vtu = String::from_utf8_lossy(&fs::read(&out).unwrap()).into_owned();
    assert!(vtu.contains("<VTKFile type=\"UnstructuredGrid\""));
    assert!(vtu.contains("NumberOfPoints=\"9\""));
    // Binary (appended raw) by default, with the quality cell data.
    assert!(vtu.contains("<AppendedData encoding=\"raw\">"), "{vtu}");
    for name in ["volume", "min_solid_angle", "radius_ratio"] {
        assert!(
            vtu.contains(&format!("Name=\"{name}\" NumberOfComponents=\"1\" format=\"appended\"")),
            "{vtu}"
        );
    }
    let s = stdout(&o);
    for key in [
        "\"algorithm\": \"fast\"",
        "\"n_input\": 9",
        "\"n_vertices\": 9",
        "\"n_duplicates\": 0",
        "\"ntet\": ",
        "\"nfac\": ",
        "\"nbfc\": 12",
        "\"lop\": ",
        "\"ltp\": ",
        "\"ntf\": ",
        "\"flips23\": ",
        "\"flips32\": ",
        "\"flips22\": ",
        "\"flips44\": ",
        "\"tinit\": ",
        "\"tim\": ",
        "\"duplicates\": []",
        "\"read_seconds\": ",
        "\"cell_data_seconds\": ",
        "\"write_seconds\": ",
    ] {
        assert!(s.contains(key), "{key} missing from {s}");
    }
    let o = run(&[&"verify", &input, &out]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));

    // The .vtu's point count must match IN's.
    let fewer = write(dir.path(), "fewer.txt", &CUBE.replace("1 1 1 # centre\n", ""));
    let o = run(&[&"verify", &fewer, &out]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("has 9 points but"), "{}", stderr(&o));
}

#[test]
fn corrupted_orientation_fails_unless_reoriented() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    let out = dir.path().join("cube.ele");
    assert_eq!(code(&run(&[&"triangulate", &input, &"-o", &out])), 0);
    let (h, tets) = table(&out);
    let mut text = format!("{} {} {}\n", h[0], h[1], h[2]);
    for (i, t) in tets.iter().enumerate() {
        let (a, b) = if i == 3 { (t[2], t[1]) } else { (t[1], t[2]) };
        text += &format!("{} {a} {b} {} {}\n", t[0], t[3], t[4]);
    }
    let bad = write(dir.path(), "bad.ele", &text);
    let o = run(&[&"verify", &input, &bad]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("FAILED"), "{}", stdout(&o));
    let o = run(&[&"verify", &input, &bad, &"--json"]);
    assert_eq!(code(&o), 1);
    assert!(stdout(&o).contains("\"valid\": false"));
    let o = run(&[&"verify", &input, &bad, &"--reorient"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("reoriented tetrahedra:"), "{}", stdout(&o));
    let o = run(&[&"verify", &input, &bad, &"--reorient", &"--json"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("\"reoriented\": 1"), "{}", stdout(&o));

    // A flat tetrahedron cannot be reoriented.
    let flat = write(dir.path(), "flat.ele", "1 4 0\n0 0 1 2 3\n");
    let o = run(&[&"verify", &input, &flat, &"--reorient"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("tetrahedron 0 is flat"), "{}", stderr(&o));
    // Out-of-range node index: bad input.
    let oob = write(dir.path(), "oob.ele", "1 4 0\n0 0 1 2 9\n");
    let o = run(&[&"verify", &input, &oob]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("oob.ele:2: node index 9 out of range"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn non_delaunay_is_allowed_on_request() {
    // Two tetrahedra abcd + abce sharing face abc whose circumsphere contains e:
    // valid, but the 2-3 flip would be Delaunay.
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "five.txt", "0 0 0\n2 0 0\n2 2 0\n1.5 0.5 2\n1.5 0.5 -0.5\n");
    // Let the CLI find a valid mesh first, to know the Delaunay one...
    let out = dir.path().join("d.ele");
    assert_eq!(code(&run(&[&"triangulate", &input, &"-o", &out])), 0);
    let o = run(&[&"verify", &input, &out]);
    assert_eq!(code(&o), 0);
    // ...then the two-tetrahedron one, oriented by --reorient.
    let two = write(dir.path(), "two.ele", "2 4 0\n0 0 1 2 3\n1 0 1 2 4\n");
    let o = run(&[&"verify", &input, &two, &"--reorient"]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("valid but not Delaunay"), "{}", stdout(&o));
    let o = run(&[&"verify", &input, &two, &"--reorient", &"--allow-non-delaunay"]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

#[test]
fn duplicates_are_merged_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "dup.txt", &format!("{CUBE}0 0 0\n2,2,2\n0 0 0\n"));
    let out = dir.path().join("dup.vtu");
    let o = run(&[&"triangulate", &input, &"-o", &out, &"--stats"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("\"n_input\": 12"), "{s}");
    assert!(s.contains("\"n_vertices\": 9"), "{s}");
    assert!(s.contains("\"n_duplicates\": 3"), "{s}");
    assert!(s.contains("\"duplicates\": [[9, 0], [10, 7], [11, 0]]"), "{s}");
    // All 12 points are written, so tet indices are input indices.
    assert!(String::from_utf8_lossy(&fs::read(&out).unwrap()).contains("NumberOfPoints=\"12\""));
    let o = run(&[&"verify", &input, &out]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
}

/// Run `triangulate` on `text` and expect exit 2, a message containing `msg`, and
/// no output file.
fn bad_input(name: &str, text: &str, msg: &str) {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), name, text);
    for out in ["out/mesh.ele", "out/mesh.vtu"] {
        let o = run(&[&"triangulate", &input, &"-o", &dir.path().join(out)]);
        assert_eq!(code(&o), 2, "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.starts_with("tetflip: error: "), "{err}");
        assert!(err.contains(msg), "{name}: expected {msg:?} in {err:?}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(files(dir.path()), [name], "{name}: output left behind");
    }
}

#[test]
fn too_few_distinct_points() {
    bad_input(
        "same.txt",
        "1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n",
        "need at least 4 distinct points",
    );
    bad_input("three.txt", "0 0 0\n1 0 0\n0 1 0\n", "need at least 4 distinct points");
}

#[test]
fn coplanar_points() {
    bad_input("plane.txt", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 3 0\n", "co-planar");
}

#[test]
fn collinear_points() {
    bad_input("line.txt", "0 0 0\n1 1 1\n2 2 2\n3 3 3\n4 4 4\n", "collinear");
}

#[test]
fn nan_coordinate() {
    bad_input(
        "nan.txt",
        "0 0 0\n1 0 0\n0 1 0\n0 0 1\nnan 1 1\n",
        "nan.txt:5: non-finite coordinate \"nan\"",
    );
}

#[test]
fn inf_coordinate() {
    bad_input(
        "inf.txt",
        "0 0 0\n1 0 0\n# c\n0 inf 0\n0 0 1\n",
        "inf.txt:4: non-finite coordinate \"inf\"",
    );
}

#[test]
fn malformed_number() {
    bad_input("bad.txt", "0 0 0\n1.0 abc 2\n", "bad.txt:2: invalid number \"abc\"");
    bad_input(
        "dots.txt",
        "0 0 0\n1 1 1\n1.2.3 0 0\n",
        "dots.txt:3: invalid number \"1.2.3\"",
    );
}

#[test]
fn two_coordinates() {
    bad_input(
        "two.txt",
        "0 0 0\n1 0 0\n0 1 0\n\n# x\n\n1 2\n",
        "two.txt:7: expected 3 columns as on line 1, found 2",
    );
}

#[test]
fn empty_file() {
    bad_input("empty.txt", "", "empty.txt: no points");
    bad_input("comments.txt", "# nothing\n\n", "comments.txt: no points");
}

#[test]
fn malformed_node_file() {
    bad_input(
        "p.node",
        "3 3 0 0\n0 0 0 0\n2 1 1 1\n",
        "p.node:3: expected point index 1, found 2",
    );
    bad_input("q.node", "2 3 0 0\n0 0 0 0\n", "q.node: the header announces 2 points");
}

#[test]
fn unknown_output_extension() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    let o = run(&[&"triangulate", &input, &"-o", &dir.path().join("mesh.obj")]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("unknown output type \".obj\""), "{}", stderr(&o));
    let o = run(&[&"triangulate", &input, &"-o", &dir.path().join("mesh")]);
    assert_eq!(code(&o), 2);
    let o = run(&[&"verify", &input, &dir.path().join("mesh.obj")]);
    assert_eq!(code(&o), 2);
    assert_eq!(files(dir.path()), ["cube.txt"]);
}

#[test]
fn missing_files_are_io_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.txt");
    let o = run(&[&"triangulate", &missing, &"-o", &dir.path().join("out.vtu")]);
    assert_eq!(code(&o), 3);
    assert!(stderr(&o).starts_with("tetflip: error: cannot read "), "{}", stderr(&o));
    assert!(stderr(&o).contains("nope.txt"));
    let input = write(dir.path(), "cube.txt", CUBE);
    let o = run(&[&"verify", &input, &dir.path().join("nope.ele")]);
    assert_eq!(code(&o), 3);
    assert_eq!(files(dir.path()), ["cube.txt"]);
}

#[test]
fn unwritable_output_is_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    // A regular file where the output directory should be.
    write(dir.path(), "blocker", "");
    let o = run(&[&"triangulate", &input, &"-o", &dir.path().join("blocker/out.vtu")]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert_eq!(files(dir.path()), ["blocker", "cube.txt"]);
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(code(&run(&[&"triangulate"])), 2);
    assert_eq!(code(&run(&[&"frobnicate"])), 2);
    assert_eq!(
        code(&run(&[
            &"triangulate",
            &"a.txt",
            &"-o",
            &"b.vtu",
            &"--algorithm",
            &"nope"
        ])),
        2
    );
    let o = run(&[&"triangulate", &"--help"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("det[b-a, c-a, d-a] > 0"));
}

#[test]
fn bundled_example_triangulates() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cube.xyz");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out/cube.vtu");
    let o = run(&[&"triangulate", &example, &"-o", &out, &"--stats"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("\"n_input\": 197"), "{}", stdout(&o));
    let o = run(&[&"verify", &example, &out]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
}

#[test]
fn algorithms_and_criteria() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    for (alg, crit, name) in [
        ("fast", "sphere", "fast"),
        ("fast", "solid-angle", "fast+improve-solid-angle"),
        ("trsph1", "sphere", "trsph1"),
        ("trsph2", "sphere", "trsph2"),
        ("trsph3", "sphere", "trsph3"),
        ("trsph1", "solid-angle", "trmmsa1"),
        ("trsph2", "solid-angle", "trmmsa2"),
        ("trsph3", "solid-angle", "trmmsa3"),
        ("fast-flips", "sphere", "fast-flips"),
    ] {
        let out = dir.path().join(format!("{name}.vtu"));
        let o = run(&[
            &"triangulate",
            &input,
            &"-o",
            &out,
            &"--algorithm",
            &alg,
            &"--criterion",
            &crit,
            &"--stats",
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert!(
            stdout(&o).contains(&format!("\"algorithm\": \"{name}\"")),
            "{}",
            stdout(&o)
        );
        let o = run(&[&"verify", &input, &out, &"--allow-non-delaunay"]);
        assert_eq!(code(&o), 0, "{name}: {}", stdout(&o));
    }
    let o = run(&[
        &"triangulate",
        &input,
        &"-o",
        &dir.path().join("x.vtu"),
        &"--criterion",
        &"nope",
    ]);
    assert_eq!(code(&o), 2);
}

/// The five points of §2: a, b, c, d, e with abcd + abce not Delaunay.
const FIVE: &str = "0 0 0\n2 0 0\n2 2 0\n1.5 0.5 2\n1.5 0.5 -0.5\n";

#[test]
fn improve_flips_to_locally_optimal() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "five.txt", FIVE);
    // Positively oriented abcd and acbe: valid, not Delaunay.
    let two = write(dir.path(), "two.ele", "2 4 0\n0 0 1 2 3\n1 0 2 1 4\n");
    assert_eq!(code(&run(&[&"verify", &input, &two])), 1);
    let out = dir.path().join("out/better.ele");
    let o = run(&[
        &"improve",
        &"--criterion",
        &"sphere",
        &input,
        &two,
        &"-o",
        &out,
        &"--stats",
        &"--neigh",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("\"algorithm\": \"improve-sphere\""),
        "{}",
        stdout(&o)
    );
    assert!(stdout(&o).contains("\"ntet\": 3"), "{}", stdout(&o));
    assert!(dir.path().join("out/better.neigh").is_file());
    let o = run(&[&"verify", &input, &out]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));

    // Solid-angle criterion (the default) on a TRSPH1 mesh, .vtu in and out.
    let cube = write(dir.path(), "cube.txt", CUBE);
    let de = dir.path().join("de.vtu");
    assert_eq!(code(&run(&[&"triangulate", &cube, &"-o", &de])), 0);
    let sa = dir.path().join("sa.vtu");
    let o = run(&[
        &"improve",
        &"--criterion",
        &"solid-angle",
        &cube,
        &de,
        &"-o",
        &sa,
        &"--stats",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("\"algorithm\": \"improve-solid-angle\""),
        "{}",
        stdout(&o)
    );
    let o = run(&[&"verify", &cube, &sa, &"--allow-non-delaunay"]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

#[test]
fn improve_rejects_invalid_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "five.txt", FIVE);
    let out = dir.path().join("out.vtu");
    // Negatively oriented.
    let neg = write(dir.path(), "neg.ele", "1 4 0\n0 0 2 1 3\n");
    let o = run(&[&"improve", &input, &neg, &"-o", &out]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("neg.ele: tetrahedron 0 is negatively oriented"),
        "{}",
        stderr(&o)
    );
    // Out-of-range node index (reader error).
    let oob = write(dir.path(), "oob.ele", "1 4 0\n0 0 1 2 9\n");
    let o = run(&[&"improve", &input, &oob, &"-o", &out]);
    assert_eq!(code(&o), 2);
    // Unknown mesh type, missing mesh file.
    assert_eq!(
        code(&run(&[&"improve", &input, &dir.path().join("m.txt"), &"-o", &out])),
        2
    );
    assert_eq!(
        code(&run(&[
            &"improve",
            &input,
            &dir.path().join("missing.ele"),
            &"-o",
            &out
        ])),
        3
    );
    // --neigh needs TetGen output.
    let two = write(dir.path(), "two.ele", "2 4 0\n0 0 1 2 3\n1 0 2 1 4\n");
    assert_eq!(code(&run(&[&"improve", &input, &two, &"-o", &out, &"--neigh"])), 2);
    assert!(!out.exists(), "no partial output");
}

#[test]
fn ties_choose_among_the_delaunay_triangulations_of_cospherical_points() {
    // The integer points on the sphere x² + y² + z² = 25.
    let mut text = String::new();
    for x in -5i32..=5 {
        for y in -5i32..=5 {
            for z in -5i32..=5 {
                if x * x + y * y + z * z == 25 {
                    text += &format!("{x} {y} {z}\n");
                }
            }
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "sphere.txt", &text);
    let count = |ties: &str| {
        let out = dir.path().join(format!("{ties}.ele"));
        let o = run(&[&"triangulate", &input, &"-o", &out, &"--ties", &ties]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let v = run(&[&"verify", &input, &out]);
        assert_eq!(code(&v), 0, "{}", stdout(&v));
        table(&out).1.len()
    };
    let (auto, strict, pull) = (count("auto"), count("strict"), count("pull"));
    assert_eq!(auto, pull, "all points co-spherical: auto pulls");
    assert!(pull < strict, "pull {pull} strict {strict}");
    let o = run(&[
        &"triangulate",
        &input,
        &"-o",
        &dir.path().join("x.ele"),
        &"--ties",
        &"pull",
        &"--algorithm",
        &"trsph1",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("ties"), "{}", stderr(&o));
}

#[test]
fn seed_is_an_option_of_the_fast_engine() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.txt", CUBE);
    for seed in ["1", "99"] {
        let out = dir.path().join(format!("s{seed}.vtu"));
        let o = run(&[&"triangulate", &input, &"-o", &out, &"--seed", &seed, &"--stats"]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert!(stdout(&o).contains("\"algorithm\": \"fast\""), "{}", stdout(&o));
        let v = run(&[&"verify", &input, &out]);
        assert_eq!(code(&v), 0, "{}", stdout(&v));
    }
    let o = run(&[
        &"triangulate",
        &input,
        &"-o",
        &dir.path().join("x.vtu"),
        &"--seed",
        &"minus",
    ]);
    assert_eq!(code(&o), 2);
}

/// Same input and options, byte-identical files: every algorithm and format.
#[test]
fn output_files_are_deterministic() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cube.xyz");
    let dir = tempfile::tempdir().unwrap();
    for alg in ["fast", "trsph1", "trsph2", "trsph3", "fast-flips"] {
        for (ext, extra) in [("ele", vec!["--neigh", "--face"]), ("vtu", vec![])] {
            let mut outs = Vec::new();
            for run_no in 0..2 {
                let out = dir.path().join(format!("{alg}-{run_no}.{ext}"));
                let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> =
                    vec![&"triangulate", &example, &"-o", &out, &"--algorithm", &alg];
                for e in &extra {
                    args.push(e);
                }
                let o = run(&args);
                assert_eq!(code(&o), 0, "{alg}: {}", stderr(&o));
                let files: Vec<Vec<u8>> = match ext {
                    "ele" => ["node", "ele", "neigh", "face"]
                        .iter()
                        .map(|x| fs::read(out.with_extension(x)).unwrap())
                        .collect(),
                    _ => vec![fs::read(&out).unwrap()],
                };
                outs.push(files);
            }
            assert!(outs[0] == outs[1], "{alg} .{ext}: two runs differ");
        }
    }
}

/// `--threads`: every count of 2 or more writes the same files, byte for byte
/// (a 40³ grid: degenerate, large enough for the parallel passes), and each
/// output is certified; one thread runs the sequential engine.
#[test]
fn any_thread_count_of_two_or_more_writes_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::new();
    for i in 0..40 {
        for j in 0..40 {
            for k in 0..40 {
                text += &format!("{i} {j} {k}\n");
            }
        }
    }
    let input = write(dir.path(), "grid.txt", &text);
    let mut outputs = Vec::new();
    for threads in ["1", "2", "3"] {
        let out = dir.path().join(format!("t{threads}/grid.ele"));
        let o = run(&[&"triangulate", &input, &"-o", &out, &"--neigh", &"--threads", &threads]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let v = run(&[&"verify", &input, &out]);
        assert_eq!(code(&v), 0, "--threads {threads}: {}", stdout(&v));
        outputs.push([out.clone(), out.with_extension("neigh")].map(|p| fs::read(p).unwrap()));
    }
    assert_eq!(outputs[1], outputs[2], "2 and 3 threads wrote different files");
    let bad = run(&[
        &"triangulate",
        &input,
        &"-o",
        &dir.path().join("x.ele"),
        &"--threads",
        &"many",
    ]);
    assert_eq!(code(&bad), 2);
}

#[test]
fn every_format_and_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.xyz", CUBE);
    let cases: [(&str, &[&str]); 6] = [
        ("vtu", &["binary", "zlib", "base64", "ascii"]),
        ("vtk", &["binary", "ascii"]),
        ("msh", &["binary", "ascii"]),
        ("mesh", &["ascii"]),
        ("npz", &["binary"]),
        ("ele", &["ascii"]),
    ];
    for (ext, encodings) in cases {
        for enc in ["binary", "zlib", "base64", "ascii"] {
            let out = dir.path().join(format!("{enc}/m.{ext}"));
            let o = run(&[&"triangulate", &input, &"-o", &out, &"--encoding", &enc]);
            if encodings.contains(&enc) {
                assert_eq!(code(&o), 0, "{ext} {enc}: {}", stderr(&o));
                assert!(out.exists(), "{ext} {enc}");
                if ext == "vtu" || ext == "ele" {
                    let v = run(&[&"verify", &input, &out]);
                    assert_eq!(code(&v), 0, "{ext} {enc}: {}{}", stdout(&v), stderr(&v));
                }
            } else {
                assert_eq!(code(&o), 2, "{ext} {enc}: {}", stderr(&o));
                assert!(
                    stderr(&o).contains(&format!("cannot be written as {enc}")),
                    "{}",
                    stderr(&o)
                );
                assert!(!out.exists());
            }
        }
    }
    // Default encodings: binary where the format has it.
    let text = |p: &Path| String::from_utf8_lossy(&fs::read(p).unwrap()).into_owned();
    let out = dir.path().join("d/m.vtk");
    assert_eq!(code(&run(&[&"triangulate", &input, &"-o", &out])), 0);
    assert!(text(&out).contains("\nBINARY\n"));
    assert!(text(&out).contains("\nFIELD FieldData 3\nvolume 1 "), "{}", text(&out));
    let out = dir.path().join("d/m.msh");
    assert_eq!(code(&run(&[&"triangulate", &input, &"-o", &out])), 0);
    assert!(text(&out).starts_with("$MeshFormat\n4.1 1 8\n"));
    assert!(text(&out).contains("\"radius_ratio\""));
    // --no-cell-data; fields never go to TetGen or Medit files.
    let out = dir.path().join("n/m.msh");
    assert_eq!(code(&run(&[&"triangulate", &input, &"-o", &out, &"--no-cell-data"])), 0);
    assert!(!text(&out).contains("$ElementData"));
    // --neigh / --face stay TetGen-only.
    let o = run(&[&"triangulate", &input, &"-o", &dir.path().join("x.msh"), &"--neigh"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("need TetGen output"), "{}", stderr(&o));
    let o = run(&[&"triangulate", &input, &"-o", &dir.path().join("x.stl")]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains(".vtu, .vtk, .msh, .mesh or .npz"), "{}", stderr(&o));
}

#[test]
fn improve_reads_and_writes_binary_vtu() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "cube.xyz", CUBE);
    let de = dir.path().join("de.vtu");
    assert_eq!(
        code(&run(&[&"triangulate", &input, &"-o", &de, &"--encoding", &"zlib"])),
        0
    );
    let sa = dir.path().join("sa.vtu");
    let o = run(&[&"improve", &input, &de, &"-o", &sa, &"--encoding", &"base64"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = run(&[&"verify", &input, &sa, &"--allow-non-delaunay"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
}

/// The LTP of `tetflip triangulate P12.xyz --algorithm trsph1 [--tolerance EPS] --stats`.
fn p12_ltp(dir: &Path, n: usize, tolerance: Option<&str>) -> u64 {
    let xyz = dir.join(format!("P12_{n}.xyz"));
    let o = run(&[&"gen", &"p12", &"-n", &n.to_string(), &"-o", &xyz]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = dir.join("p12.ele");
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
        &"triangulate",
        &xyz,
        &"-o",
        &out,
        &"-q",
        &"--algorithm",
        &"trsph1",
        &"--stats",
    ];
    if let Some(t) = &tolerance {
        args.extend([&"--tolerance" as &dyn AsRef<std::ffi::OsStr>, t]);
    }
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    let at = s.find("\"ltp\": ").expect("ltp in --stats") + 7;
    s[at..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn tolerance_reproduces_table_11_and_the_default_stays_exact() {
    let dir = tempfile::tempdir().unwrap();
    let paper = [(50, 274), (100, 1199), (150, 2700), (200, 4800), (250, 7624)];
    let exact = [288, 1230, 2752, 4886, 7744];
    for (&(n, ltp), &ex) in paper.iter().zip(&exact) {
        let got = p12_ltp(dir.path(), n, Some("1e-10"));
        assert!(got.abs_diff(ltp) <= 1, "n = {n}: LTP {got}, the paper {ltp}");
        assert_eq!(p12_ltp(dir.path(), n, None), ex, "exact default, n = {n}");
    }
    // The fast engine refuses a tolerance, and so does a negative one.
    let xyz = dir.path().join("P12_50.xyz");
    let out = dir.path().join("f.ele");
    let o = run(&[&"triangulate", &xyz, &"-o", &out, &"--tolerance", &"1e-10"]);
    assert_ne!(code(&o), 0);
    assert!(stderr(&o).contains("paper's algorithms"), "{}", stderr(&o));
    let o = run(&[
        &"triangulate",
        &xyz,
        &"-o",
        &out,
        &"--algorithm",
        &"trsph1",
        &"--tolerance=-1",
    ]);
    assert_ne!(code(&o), 0);
    assert!(stderr(&o).contains("not negative"), "{}", stderr(&o));
}

#[test]
fn voronoi_cells_of_a_grid_in_a_box() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                text.push_str(&format!("{i} {j} {k}\n"));
            }
        }
    }
    let input = write(dir.path(), "grid.xyz", &text);
    let (vtu, csv) = (dir.path().join("cells.vtu"), dir.path().join("cells.csv"));
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &vtu,
        &"--box",
        &"-0.5",
        &"-0.5",
        &"-0.5",
        &"2.5",
        &"2.5",
        &"2.5",
        &"--measures",
        &csv,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let vtu_text = fs::read_to_string(&vtu).unwrap();
    assert!(vtu_text.contains("NumberOfCells=\"27\"") && vtu_text.contains("Name=\"faceoffsets\""));
    let rows: Vec<String> = fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect();
    assert_eq!(rows.len(), 27);
    for row in &rows {
        let cols: Vec<&str> = row.split(',').collect();
        assert_eq!(cols[4].parse::<f64>().unwrap(), 1.0, "{row}");
        assert_eq!(cols[5], "6");
    }
    // The origin's cell: three walls (-1, -3, -5) and three neighbours.
    let mut first: Vec<i64> = rows[0]
        .split(',')
        .nth(7)
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    first.sort();
    assert_eq!(first, vec![-5, -3, -1, 1, 3, 9]);
    // A point outside the box, a periodic request, a wrong extension: exit 2, nothing written.
    let out2 = dir.path().join("other.vtu");
    let o = run(&[
        &"voronoi", &input, &"-o", &out2, &"--box", &"0", &"0", &"0", &"2", &"2", &"1",
    ]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("point 2 (0 0 2) is outside the box"),
        "{}",
        stderr(&o)
    );
    let o = run(&[&"voronoi", &input, &"-o", &out2, &"--periodic", &"xyz"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--periodic needs --box"), "{}", stderr(&o));
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &out2,
        &"--box",
        &"0",
        &"0",
        &"0",
        &"3",
        &"3",
        &"3",
        &"--periodic",
        &"xw",
    ]);
    assert_eq!(code(&o), 2);
    // The measures as .npz: every array of VoronoiCells.
    let npz = dir.path().join("cells.npz");
    let o = run(&[&"voronoi", &input, &"-o", &vtu, &"--measures", &npz]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let bytes = fs::read(&npz).unwrap();
    for name in [
        "volumes.npy",
        "cell_faces.npy",
        "face_neighbors.npy",
        "face_shifts.npy",
        "vertices.npy",
    ] {
        assert!(bytes.windows(name.len()).any(|w| w == name.as_bytes()), "{name}");
    }
    // Periodic: the 3 x 3 x 3 grid in a 3-periodic box is 27 unit cubes.
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &vtu,
        &"--box",
        &"0",
        &"0",
        &"0",
        &"3",
        &"3",
        &"3",
        &"--periodic",
        &"xyz",
        &"--measures",
        &csv,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for row in fs::read_to_string(&csv).unwrap().lines().skip(1) {
        assert_eq!(row.split(',').nth(4).unwrap().parse::<f64>().unwrap(), 1.0, "{row}");
    }
    // Triclinic: b = (1, 3, 0) tilts the box, and the grid's images are still Z³
    // (27 residues of the lattice), so the cells are unit cubes again.
    let tri = ["-0.75", "0", "-0.5", "2.25", "3", "2.5"];
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"voronoi", &input, &"-o", &vtu, &"--box"];
    args.extend(tri.iter().map(|s| s as &dyn AsRef<std::ffi::OsStr>));
    args.extend([
        &"--periodic" as &dyn AsRef<std::ffi::OsStr>,
        &"xyz",
        &"--tilt",
        &"1",
        &"0",
        &"0",
        &"--measures",
        &csv,
    ]);
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for row in fs::read_to_string(&csv).unwrap().lines().skip(1) {
        let v = row.split(',').nth(4).unwrap().parse::<f64>().unwrap();
        assert!((v - 1.0).abs() < 1e-12, "{row}");
    }
    // Tilts need all three axes periodic; a point beyond the tilted face is named.
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &out2,
        &"--box",
        &"0",
        &"0",
        &"0",
        &"3",
        &"3",
        &"3",
        &"--periodic",
        &"xy",
        &"--tilt",
        &"1",
        &"0",
        &"0",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--tilt needs --periodic xyz"), "{}", stderr(&o));
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &out2,
        &"--box",
        &"0",
        &"0",
        &"0",
        &"3",
        &"3",
        &"3",
        &"--periodic",
        &"xyz",
        &"--tilt",
        &"1",
        &"0",
        &"0",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("outside the box"), "{}", stderr(&o));
    let o = run(&[&"voronoi", &input, &"-o", &dir.path().join("cells.msh")]);
    assert_eq!(code(&o), 2);
    assert!(!out2.exists());
    // -o OUT.csv: the measures alone, the same rows as --measures gives (each
    // cell's neighbours listed in increasing order); a .npz without the polyhedra.
    let (full, alone) = (dir.path().join("full.csv"), dir.path().join("alone.csv"));
    let boxed = ["--box", "-0.5", "-0.25", "-0.5", "2.5", "2.5", "2.125"];
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"voronoi", &input, &"-o", &vtu, &"--measures", &full];
    args.extend(boxed.iter().map(|s| s as &dyn AsRef<std::ffi::OsStr>));
    assert_eq!(code(&run(&args)), 0);
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"voronoi", &input, &"-o", &alone];
    args.extend(boxed.iter().map(|s| s as &dyn AsRef<std::ffi::OsStr>));
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = |p: &std::path::Path| -> Vec<(f64, f64, Vec<i64>)> {
        fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|row| {
                let cols: Vec<&str> = row.split(',').collect();
                let mut nb: Vec<i64> = cols[7].split(' ').map(|x| x.parse().unwrap()).collect();
                let sorted = {
                    let mut s = nb.clone();
                    s.sort();
                    s
                };
                if p.ends_with("alone.csv") {
                    assert_eq!(nb, sorted, "{row}");
                }
                nb = sorted;
                (cols[4].parse().unwrap(), cols[6].parse().unwrap(), nb)
            })
            .collect()
    };
    let (a, b) = (rows(&full), rows(&alone));
    assert_eq!(a.len(), 27);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.2, y.2);
        assert!((x.0 - y.0).abs() < 1e-12 && (x.1 - y.1).abs() < 1e-12, "{x:?} {y:?}");
    }
    let npz = dir.path().join("alone.npz");
    let o = run(&[&"voronoi", &input, &"-o", &npz]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let bytes = fs::read(&npz).unwrap();
    assert!(bytes.windows(14).any(|w| w == b"face_areas.npy"));
    assert!(!bytes.windows(12).any(|w| w == b"vertices.npy"));
    let o = run(&[&"voronoi", &input, &"-o", &alone, &"--measures", &full]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("writes the measures already"), "{}", stderr(&o));
    // Periodic, the measures alone: 27 unit cubes, six faces each.
    let o = run(&[
        &"voronoi",
        &input,
        &"-o",
        &alone,
        &"--box",
        &"0",
        &"0",
        &"0",
        &"3",
        &"3",
        &"3",
        &"--periodic",
        &"xyz",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let cubes = rows(&alone);
    assert_eq!(cubes.len(), 27);
    assert!(cubes
        .iter()
        .all(|(v, a, nb)| (v - 1.0).abs() < 1e-12 && (a - 6.0).abs() < 1e-12 && nb.len() == 6));
}
