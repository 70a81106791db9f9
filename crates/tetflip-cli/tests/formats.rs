//! The input formats end to end: the real scans of `../shared/realdata/orig`
//! triangulated from their own formats and certified, malformed files refused
//! with their messages, standard input, `--input-format`, `--columns`.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_tetflip");

fn run(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    let mut cmd = Command::new(BIN);
    for a in args {
        cmd.arg(a);
    }
    cmd.output().expect("run tetflip")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `../shared/realdata/orig` beside the checkout (or `$TETFLIP_REALDATA`), if present.
fn realdata() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("TETFLIP_REALDATA") {
        return Some(PathBuf::from(d));
    }
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|a| a.join("shared/realdata"))
        .find(|d| d.join("SOURCES.md").is_file())
}

/// The `| `name` | bytes | points | duplicates | ...` rows of SOURCES.md.
fn sources(dir: &Path) -> Vec<(String, usize, usize)> {
    let text = fs::read_to_string(dir.join("SOURCES.md")).unwrap();
    text.lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let name = cells.get(1)?.strip_prefix('`')?.strip_suffix('`')?;
            let points = cells.get(3)?.parse().ok()?;
            let dups = cells.get(4)?.parse().ok()?;
            Some((name.to_string(), points, dups))
        })
        .collect()
}

fn stat(json: &str, key: &str) -> usize {
    let at = json
        .find(&format!("\"{key}\": "))
        .unwrap_or_else(|| panic!("no {key} in {json}"));
    let rest = &json[at + key.len() + 4..];
    rest[..rest.find(|c: char| !c.is_ascii_digit()).unwrap()]
        .parse()
        .unwrap()
}

#[test]
fn real_scans_from_their_own_formats_are_certified() {
    let Some(dir) = realdata() else {
        eprintln!("no ../shared/realdata beside the checkout: real-scan test skipped");
        return;
    };
    let rows = sources(&dir);
    assert!(rows.len() >= 7, "SOURCES.md lists {} files", rows.len());
    let tmp = tempfile::tempdir().unwrap();
    for (name, points, dups) in rows {
        let input = dir.join("orig").join(&name);
        let out = tmp.path().join(format!("{name}.vtu"));
        let o = run(&[&"triangulate", &input, &"-o", &out, &"--stats"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let json = String::from_utf8_lossy(&o.stdout);
        assert_eq!(stat(&json, "n_input"), points, "{name}: points read");
        assert_eq!(stat(&json, "n_duplicates"), dups, "{name}: exact duplicates");
        let v = run(&[&"verify", &input, &out]);
        assert!(
            v.status.success(),
            "{name}: {}{}",
            String::from_utf8_lossy(&v.stdout),
            stderr(&v)
        );
    }
}

/// A binary little-endian PLY of `n` vertices announced, `have` written.
fn ply(n: usize, have: usize) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    )
    .into_bytes();
    for i in 0..have {
        let p = [
            (i % 2) as f32,
            ((i / 2) % 2) as f32,
            (i / 4) as f32 + 0.25 * (i % 3) as f32,
        ];
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b
}

fn refused(dir: &Path, name: &str, bytes: &[u8], extra: &[&str], expect: &str) {
    let input = dir.join(name);
    fs::write(&input, bytes).unwrap();
    let out = dir.join(format!("{name}.vtu"));
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"triangulate", &input, &"-o", &out];
    for e in extra {
        args.push(e);
    }
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    let want = format!("tetflip: error: {}{expect}\n", input.display());
    assert_eq!(stderr(&o), want, "{name}");
    assert!(!out.exists(), "{name}: output written");
}

#[test]
fn malformed_files_are_refused_with_their_messages() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let full = ply(8, 8);
    refused(
        d,
        "truncated.ply",
        &full[..full.len() - 7],
        &[],
        &format!(
            ": byte {}: truncated: the header announces 8 vertices of 12 bytes (96 bytes) but 89 bytes follow",
            full.len() - 7
        ),
    );
    refused(
        d,
        "count.ply",
        &ply(9, 8),
        &[],
        &format!(
            ": byte {}: truncated: the header announces 9 vertices of 12 bytes (108 bytes) but 96 bytes follow",
            full.len()
        ),
    );
    refused(
        d,
        "count.off",
        b"OFF\n5 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n",
        &[],
        ": the header announces 5 vertices but the file has 4",
    );
    refused(
        d,
        "word.xyz",
        b"0 0 0\n1 0 0\n0 1 0\n0 0 one\n",
        &[],
        ":4: invalid number \"one\"",
    );
    refused(
        d,
        "word.pcd",
        b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4\nPOINTS 4\nDATA ascii\n0 0 0\n1 0 0\n0 1 0\n0 0 x\n",
        &[],
        ":10: invalid number \"x\"",
    );
    refused(
        d,
        "cols.csv",
        b"a,b,c\n1,2,3\n",
        &["--columns", "x,y,z"],
        ":2: no column named \"x\" (the file has a, b, c)",
    );
    // A LAS whose header claims a newer major version.
    let mut las = las_file(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    las[24] = 9;
    refused(
        d,
        "bad.las",
        &las,
        &[],
        ": not a readable LAS/LAZ file: version 9.2 does not support format point format 0",
    );
    las[0] = b'X';
    refused(
        d,
        "sig.las",
        &las,
        &["--input-format", "las"],
        ": not a readable LAS/LAZ file: the file signature is not 'LASF': [88, 65, 83, 70]",
    );
}

fn las_file(pts: &[[f64; 3]]) -> Vec<u8> {
    let mut b = las::Builder::from((1, 2));
    b.transforms = las::Vector {
        x: las::Transform {
            scale: 0.001,
            offset: 0.0,
        },
        y: las::Transform {
            scale: 0.001,
            offset: 0.0,
        },
        z: las::Transform {
            scale: 0.001,
            offset: 0.0,
        },
    };
    let mut w = las::Writer::new(std::io::Cursor::new(Vec::new()), b.into_header().unwrap()).unwrap();
    for p in pts {
        w.write_point(las::Point {
            x: p[0],
            y: p[1],
            z: p[2],
            ..Default::default()
        })
        .unwrap();
    }
    w.into_inner().unwrap().into_inner()
}

#[test]
fn las_and_stdin_and_input_format() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.25, 0.25, 0.25],
    ];
    let input = d.join("s.las");
    fs::write(&input, las_file(&pts)).unwrap();
    let out = d.join("s.node");
    let o = run(&[&"triangulate", &input, &"-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read_to_string(&out).unwrap().contains("\n5 3 0 0\n"));
    // The same points as a PLY on standard input, named by --input-format.
    let mut child = Command::new(BIN)
        .args(["triangulate", "-", "--input-format", "ply", "-o"])
        .arg(d.join("stdin.node"))
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&ply(8, 8)).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // Standard input without a format: sniffed from the content.
    let mut child = Command::new(BIN)
        .args(["triangulate", "-", "-o"])
        .arg(d.join("sniffed.node"))
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"0 0 0\n1 0 0\n0 1 0\n0 0 one\n")
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(stderr(&o), "tetflip: error: <stdin>:4: invalid number \"one\"\n");
    let o = run(&[&"triangulate", &input, &"--input-format", &"dwg", &"-o", &out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown input format \"dwg\""), "{}", stderr(&o));
}

#[test]
fn columns_and_skipped_points_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let input = d.join("c.csv");
    fs::write(
        &input,
        "id,intensity,X,Y,Z\n1,5,0,0,0\n2,5,1,0,0\n3,5,0,1,0\n4,5,nan,0,1\n5,5,0,0,1\n",
    )
    .unwrap();
    let out = d.join("c.node");
    let o = run(&[&"triangulate", &input, &"-o", &out]);
    assert_eq!(
        stderr(&o),
        format!("tetflip: error: {}:5: non-finite coordinate \"nan\"\n", input.display())
    );
    let o = run(&[&"triangulate", &input, &"-o", &out, &"--skip-non-finite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "tetflip: note: {}: skipped 1 point with a non-finite coordinate\n",
            input.display()
        )
    );
    let node = fs::read_to_string(&out).unwrap();
    assert!(node.contains("\n4 3 0 0\n"), "{node}");
    // By number: columns 3,4,5 are X,Y,Z.
    let o = run(&[
        &"triangulate",
        &input,
        &"-o",
        &out,
        &"--skip-non-finite",
        &"--columns",
        &"3,4,5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(&out).unwrap(), node);
}

#[test]
fn gen_writes_every_point_format_and_info_reads_it_back() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for ext in ["xyz", "csv", "node", "ply", "pcd", "npy"] {
        let out = d.join(format!("g.{ext}"));
        let o = run(&[&"gen", &"gaussian", &"-n", &"500", &"-o", &out, &"--duplicates", &"0.1"]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
        let o = run(&[&"info", &out, &"--json"]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
        let json = String::from_utf8_lossy(&o.stdout);
        assert_eq!(stat(&json, "points"), 550, "{ext}: {json}");
        assert_eq!(stat(&json, "duplicates"), 50, "{ext}: {json}");
    }
    // Deterministic: the same command writes the same bytes.
    let again = d.join("again.ply");
    let o = run(&[
        &"gen",
        &"gaussian",
        &"-n",
        &"500",
        &"-o",
        &again,
        &"--duplicates",
        &"0.1",
    ]);
    assert!(o.status.success());
    assert_eq!(fs::read(&again).unwrap(), fs::read(d.join("g.ply")).unwrap());
    // Every family triangulates and certifies.
    for fam in [
        "p1", "p5", "p8", "p11", "p12", "uniform", "clusters", "sphere", "offset", "grid", "cosphere", "layers",
    ] {
        let pts = d.join(format!("{fam}.npy"));
        let mesh = d.join(format!("{fam}.vtu"));
        assert!(
            run(&[&"gen", &fam, &"-n", &"300", &"-o", &pts]).status.success(),
            "{fam}"
        );
        let o = run(&[&"triangulate", &pts, &"-o", &mesh]);
        assert!(o.status.success(), "{fam}: {}", stderr(&o));
        let v = run(&[&"verify", &pts, &mesh]);
        assert!(v.status.success(), "{fam}: {}", String::from_utf8_lossy(&v.stdout));
    }
    let o = run(&[&"gen", &"uniform", &"-n", &"10", &"-o", &d.join("u.las")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown point output type \".las\""),
        "{}",
        stderr(&o)
    );
}

#[test]
fn info_names_fields_and_meshes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let input = d.join("n.xyz");
    fs::write(
        &input,
        "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n0 0 1 1 0 0\n0 0 0 1 0 0\n",
    )
    .unwrap();
    let o = run(&[&"info", &input]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("points: 5 (1 exact duplicates)\n"), "{text}");
    assert!(text.contains("fields: normals (3)\n"), "{text}");
    let mesh = d.join("n.vtu");
    assert!(run(&[&"triangulate", &input, &"-o", &mesh]).status.success());
    let o = run(&[&"info", &mesh, &"--json"]);
    let json = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stat(&json, "tetrahedra"), 1, "{json}");
    assert_eq!(stat(&json, "points"), 5, "{json}");
    assert_eq!(stat(&json, "vertices_used"), 4, "{json}");
}

#[test]
fn render_writes_a_png_of_the_requested_size_that_is_not_blank() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pts = d.join("g.xyz");
    assert!(run(&[&"gen", &"p5", &"-n", &"400", &"-o", &pts]).status.success());
    let png = d.join("g.png");
    let o = run(&[
        &"render",
        &pts,
        &"-o",
        &png,
        &"--width",
        &"300",
        &"--height",
        &"200",
        &"--azimuth",
        &"-20",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (300, 200));
    let px = &buf[..info.buffer_size()];
    let drawn = px.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    assert!(drawn > 300 * 200 / 10, "{drawn} pixels drawn");
    // A mesh given explicitly, and a bad size.
    let mesh = d.join("g.vtu");
    assert!(run(&[&"triangulate", &pts, &"-o", &mesh]).status.success());
    assert!(run(&[&"render", &pts, &mesh, &"-o", &png]).status.success());
    let o = run(&[&"render", &pts, &"-o", &png, &"--width", &"2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--width and --height must be 16 to 16384 pixels"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn completions_and_every_command_has_an_example() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let o = run(&[&"completions", &shell]);
        assert!(o.status.success(), "{shell}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("triangulate") && text.contains("render"), "{shell}");
    }
    for cmd in [
        "triangulate",
        "verify",
        "improve",
        "info",
        "gen",
        "render",
        "completions",
    ] {
        let o = run(&[&cmd, &"--help"]);
        let text = String::from_utf8_lossy(&o.stdout);
        let example = text.split_once("Example").map(|(_, rest)| rest).unwrap_or("");
        assert!(
            example.contains(&format!("\n  tetflip {cmd} ")),
            "{cmd} --help has no example:\n{text}"
        );
    }
}

/// Run tetflip with stderr on a pseudo-terminal; what the terminal received.
#[cfg(unix)]
fn on_a_terminal(args: &[&std::ffi::OsStr]) -> (bool, String) {
    use std::io::Read as _;
    use std::os::fd::{FromRawFd, OwnedFd};
    let (mut master, mut slave) = (0, 0);
    // SAFETY: openpty writes two new descriptors into the two integers.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty failed");
    // SAFETY: both descriptors are fresh and owned here.
    let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    let mut child = Command::new(BIN)
        .args(args)
        .stderr(Stdio::from(slave))
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut out = Vec::new();
    let mut m = fs::File::from(master);
    let mut buf = [0u8; 4096];
    // The terminal's reads end (EIO) once the child, the last holder of the slave, exits.
    while let Ok(k) = m.read(&mut buf) {
        if k == 0 {
            break;
        }
        out.extend_from_slice(&buf[..k]);
    }
    let ok = child.wait().unwrap().success();
    (ok, String::from_utf8_lossy(&out).into_owned())
}

#[cfg(unix)]
#[test]
fn the_progress_bar_shows_on_a_terminal_and_not_on_a_pipe() {
    let tmp = tempfile::tempdir().unwrap();
    let pts = tmp.path().join("u.npy");
    assert!(run(&[&"gen", &"uniform", &"-n", &"300000", &"-o", &pts])
        .status
        .success());
    let out = tmp.path().join("u.vtu");
    let args = [
        "triangulate".as_ref(),
        pts.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--threads".as_ref(),
        "1".as_ref(),
    ];
    let (ok, tty) = on_a_terminal(&args);
    assert!(ok, "{tty}");
    assert!(tty.contains("triangulating ["), "no bar on the terminal: {tty:?}");
    assert!(tty.contains("/300,000"), "no count on the terminal: {tty:?}");
    // The same on a pipe: nothing on stderr.
    let o = run(&[&"triangulate", &pts, &"-o", &out, &"--threads", &"1"]);
    assert!(o.status.success());
    assert_eq!(stderr(&o), "");
    // --quiet: nothing on the terminal either; --verbose: summaries on the pipe.
    let mut quiet = vec!["-q".as_ref()];
    quiet.extend_from_slice(&args);
    let (ok, tty) = on_a_terminal(&quiet);
    assert!(ok);
    assert_eq!(tty, "");
    let o = run(&[&"--verbose", &"triangulate", &pts, &"-o", &out, &"--threads", &"1"]);
    let e = stderr(&o);
    assert!(e.starts_with("tetflip: reading: 300000 points from "), "{e}");
    assert!(
        e.contains("\ntetflip: triangulating: ") && e.contains("\ntetflip: writing: "),
        "{e}"
    );
}

#[test]
fn quality_prints_a_table_json_and_histograms_of_the_requested_size() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pts = d.join("g.xyz");
    assert!(run(&[&"gen", &"grid", &"-n", &"125", &"-o", &pts]).status.success());
    let o = run(&[&"quality", &pts]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("tetrahedra: "), "{text}");
    for row in [
        "volume",
        "min dihedral (deg)",
        "max dihedral (deg)",
        "min solid angle (sr)",
        "radius ratio",
        "aspect ratio",
    ] {
        assert!(text.contains(&format!("\n{row} ")), "{row} missing:\n{text}");
    }
    let o = run(&[&"quality", &pts, &"--json"]);
    let json = String::from_utf8_lossy(&o.stdout);
    let n = stat(&json, "tetrahedra");
    assert!(n >= 64 * 5, "{json}");
    // Every tetrahedron of a grid's Delaunay triangulation is in some histogram bin.
    let counts = json.split("\"histogram_radius_ratio\"").nth(1).unwrap();
    let counts = &counts[counts.find('[').unwrap() + 1..counts.find(']').unwrap()];
    let total: usize = counts.split(", ").map(|c| c.parse::<usize>().unwrap()).sum();
    assert_eq!(total, n);
    for (ext, magic) in [("png", &b"\x89PNG"[..]), ("svg", &b"<svg"[..])] {
        let plot = d.join(format!("q.{ext}"));
        let o = run(&[&"quality", &pts, &"--plot", &plot, &"--size", &"640x400"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let bytes = fs::read(&plot).unwrap();
        assert!(bytes.starts_with(magic), "{ext}");
        if ext == "png" {
            let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
            let mut reader = decoder.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.width, info.height), (640, 400));
            let drawn = buf[..info.buffer_size()]
                .chunks(3)
                .filter(|p| p != &[255, 255, 255])
                .count();
            assert!(drawn > 640 * 400 / 50, "{drawn} pixels drawn");
        } else {
            let svg = String::from_utf8(bytes).unwrap();
            assert!(svg.contains("width=\"640\" height=\"400\""));
            assert!(svg.matches("<rect").count() > 4 * 10, "too few bars");
        }
    }
    let o = run(&[&"quality", &pts, &"--plot", &d.join("q.jpg")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown plot type \".jpg\""), "{}", stderr(&o));
}
