//! # tetflip-io
//!
//! The file formats of tetflip, shared by the `tetflip` binary and the Python
//! package (the core library does no I/O). Reading and writing files: point sets
//! ([`points`]), TetGen meshes ([`tetgen`]), VTK XML unstructured grids ([`vtu`]),
//! legacy VTK ([`vtk`]), Gmsh MSH 4.1 ([`gmsh`]), Medit ([`medit`]) and numpy
//! archives ([`npz`]), plus the error type every reader and writer returns, the
//! all-or-nothing output writer ([`OutputSet`]) and the front door for writing a
//! mesh in any of them ([`MeshFiles`]).
//!
//! Every mesh writer takes a [`MeshData`]: points, positively oriented tetrahedra
//! (`det[b−a, c−a, d−a] > 0`), and per-point and per-cell [`Field`]s. Each module
//! documents how its format's vertex order relates to that convention (all of
//! them agree with it: tetrahedra are written unchanged).
//!
//! Nothing here panics on user data: every malformed input becomes an
//! [`Error::Input`] naming the file and, where there is one, the 1-based line.

mod encode;
pub mod field;
pub mod gmsh;
pub mod las;
pub mod medit;
pub mod npy;
pub mod npz;
pub mod offobj;
pub mod pcd;
pub mod ply;
pub mod point_writer;
pub mod points;
pub mod polyhedra;
pub mod scalar;
pub mod tetgen;
pub mod text;
pub mod vtk;
pub mod vtu;

use std::fmt;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub use field::Field;

/// A point in space; the same type as `tetflip_core::Point`.
pub type Point = [f64; 3];

/// What went wrong while reading or writing a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Error {
    /// The content is unusable (parse error, non-finite coordinate, inconsistent
    /// counts, unknown file type). Exit code 2.
    Input(String),
    /// The file system refused (cannot open, read, write or rename). Exit code 3.
    Io(String),
}

impl Error {
    /// A content error located at `line` (1-based) of `path`.
    pub fn at(path: &Path, line: usize, msg: impl fmt::Display) -> Error {
        Error::Input(format!("{}:{line}: {msg}", path.display()))
    }

    /// A content error about `path` as a whole.
    pub fn in_file(path: &Path, msg: impl fmt::Display) -> Error {
        Error::Input(format!("{}: {msg}", path.display()))
    }

    /// A file-system error on `path` while doing `what` ("cannot read", ...).
    pub fn io(what: &str, path: &Path, err: &std::io::Error) -> Error {
        Error::Io(format!("{what} {}: {err}", path.display()))
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(m) | Error::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

/// Lowercased extension of `path`, or "" when it has none.
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default()
}

/// Read a whole file as bytes, mapping failure to [`Error::Io`].
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, Error> {
    fs::read(path).map_err(|e| Error::io("cannot read", path, &e))
}

/// The lines of a text file as `(1-based line number, line)`, with `#` comments
/// stripped and surrounding whitespace (including a `\r`) trimmed; blank lines
/// are skipped. Invalid UTF-8 is an [`Error::Input`] at its line.
pub fn content_lines<'a>(
    path: &'a Path,
    bytes: &'a [u8],
) -> impl Iterator<Item = Result<(usize, &'a str), Error>> + 'a {
    bytes.split(|&b| b == b'\n').enumerate().filter_map(move |(i, raw)| {
        let line = match std::str::from_utf8(raw) {
            Ok(s) => s,
            Err(_) => return Some(Err(Error::at(path, i + 1, "invalid UTF-8"))),
        };
        let line = match line.find('#') {
            Some(k) => &line[..k],
            None => line,
        };
        let line = line.trim();
        if line.is_empty() {
            None
        } else {
            Some(Ok((i + 1, line)))
        }
    })
}

/// Parse one coordinate (or other real number) token; `line` locates errors.
pub fn parse_coord(path: &Path, line: usize, tok: &str) -> Result<f64, Error> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(Error::at(path, line, format!("non-finite coordinate \"{tok}\""))),
        Err(_) => Err(Error::at(path, line, format!("invalid number \"{tok}\""))),
    }
}

/// The numbering of the rows of a TetGen file (`.node`, `.ele`): the first row's
/// index (0 or 1) fixes the base, and every row must continue it.
#[derive(Default)]
pub struct Numbering {
    /// Index of the first row.
    pub base: u64,
    count: usize,
}

impl Numbering {
    /// Check one row: `fields` fields (described by `layout` in the message) and the
    /// next index. Returns the row's fields.
    pub fn row<'a>(
        &mut self,
        path: &Path,
        line: usize,
        text: &'a str,
        fields: u64,
        layout: &str,
        what: &str,
    ) -> Result<Vec<&'a str>, Error> {
        let toks: Vec<&str> = text.split_whitespace().collect();
        if toks.len() as u64 != fields {
            return Err(Error::at(
                path,
                line,
                format!("expected {fields} fields ({layout}), found {}", toks.len()),
            ));
        }
        let idx = parse_index(path, line, toks[0], &format!("{what} index"))?;
        if self.count == 0 {
            if idx > 1 {
                return Err(Error::at(
                    path,
                    line,
                    format!("first {what} index must be 0 or 1, found {idx}"),
                ));
            }
            self.base = idx;
        } else if idx != self.base + self.count as u64 {
            return Err(Error::at(
                path,
                line,
                format!("expected {what} index {}, found {idx}", self.base + self.count as u64),
            ));
        }
        self.count += 1;
        Ok(toks)
    }
}

/// Parse a non-negative integer token (an index or a count).
pub fn parse_index(path: &Path, line: usize, tok: &str, what: &str) -> Result<u64, Error> {
    tok.parse::<u64>()
        .map_err(|_| Error::at(path, line, format!("invalid {what} \"{tok}\"")))
}

/// Format a coordinate so that it reads back to the same `f64` (shortest
/// round-trip representation, exponent for very large or small magnitudes).
pub fn fmt_f64(v: f64) -> String {
    format!("{v:?}")
}

/// A set of output files written all-or-nothing.
///
/// Each file is first written to a temporary file in its destination directory;
/// [`OutputSet::commit`] renames them all into place. If anything fails before
/// that (or the set is dropped uncommitted), every temporary file is removed, so no
/// output file appears.
#[derive(Default)]
pub struct OutputSet {
    /// (temporary path, final path) of each file written so far.
    files: Vec<(PathBuf, PathBuf)>,
    /// Their slots in the interrupt table (see [`remove_temporaries_on_interrupt`]).
    slots: Vec<usize>,
    committed: bool,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> OutputSet {
        OutputSet::default()
    }

    /// Write `target` (through a temporary file) with `fill`. The parent directory
    /// is created if missing.
    pub fn write<F>(&mut self, target: &Path, fill: F) -> Result<(), Error>
    where
        F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&dir).map_err(|e| Error::io("cannot create directory", &dir, &e))?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| Error::Input(format!("{}: not a file name", target.display())))?;
        let (tmp, file, slot) = create_temp(&dir, &name)?;
        // Record first so a failed write is cleaned up too.
        self.files.push((tmp.clone(), target.to_path_buf()));
        self.slots.extend(slot);
        let mut w = BufWriter::with_capacity(1 << 20, file);
        fill(&mut w)
            .and_then(|()| w.flush())
            .map_err(|e| Error::io("cannot write", target, &e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io("cannot write", target, e.error()))?;
        file.sync_all().map_err(|e| Error::io("cannot write", target, &e))?;
        Ok(())
    }

    /// Rename every temporary file into place. On failure, files already renamed
    /// are removed again (best effort) along with the remaining temporaries.
    ///
    /// An interrupt (see [`remove_temporaries_on_interrupt`]) that arrives while
    /// the files are renamed waits until the last rename is done (or undone), so
    /// that it never leaves a part of the set in place: the process then dies with
    /// the whole set written.
    pub fn commit(mut self) -> Result<(), Error> {
        #[cfg(unix)]
        let _hold = interrupt::Hold::new();
        let pause = commit_pause();
        for (done, (tmp, target)) in self.files.iter().enumerate() {
            if done > 0 {
                if let Some(d) = pause {
                    std::thread::sleep(d);
                }
            }
            if let Err(e) = fs::rename(tmp, target) {
                for (_, t) in &self.files[..done] {
                    let _ = fs::remove_file(t);
                }
                return Err(Error::io("cannot rename into place", target, &e));
            }
        }
        self.committed = true;
        Ok(())
    }
}

/// A pause between the renames of [`OutputSet::commit`], for the test that
/// interrupts a commit half-way (`TETFLIP_COMMIT_PAUSE_MS`; none otherwise).
fn commit_pause() -> Option<std::time::Duration> {
    let ms: u64 = std::env::var("TETFLIP_COMMIT_PAUSE_MS").ok()?.parse().ok()?;
    Some(std::time::Duration::from_millis(ms.min(10_000)))
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.committed {
            for (tmp, _) in &self.files {
                let _ = fs::remove_file(tmp);
            }
        }
        #[cfg(unix)]
        for &i in &self.slots {
            interrupt::unregister(i);
        }
    }
}

/// Temporary files removed if the process is interrupted (SIGINT, SIGTERM, SIGHUP)
/// before they are committed or dropped: a fixed table of C strings that the
/// signal handler can walk with async-signal-safe calls only (`unlink`, then the
/// default action re-raised).
#[cfg(unix)]
mod interrupt {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    use std::path::Path;
    use std::ptr::null_mut;
    use std::sync::atomic::{AtomicI32, AtomicPtr, AtomicUsize, Ordering};

    const SLOTS: usize = 32;
    static TEMPS: [AtomicPtr<libc::c_char>; SLOTS] = [const { AtomicPtr::new(null_mut()) }; SLOTS];

    /// Remember `path` for the handler; `None` if the table is full (the file is
    /// then only removed on ordinary failure).
    pub(crate) fn register(path: &Path) -> Option<usize> {
        let c = CString::new(path.as_os_str().as_bytes()).ok()?.into_raw();
        for (i, slot) in TEMPS.iter().enumerate() {
            if slot
                .compare_exchange(null_mut(), c, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok()
            {
                return Some(i);
            }
        }
        // SAFETY: `c` came from CString::into_raw just above and was not stored.
        drop(unsafe { CString::from_raw(c) });
        None
    }

    /// Forget slot `i` (the file was renamed into place or removed).
    pub(crate) fn unregister(i: usize) {
        let p = TEMPS[i].swap(null_mut(), Ordering::SeqCst);
        if !p.is_null() {
            // SAFETY: every pointer in the table came from CString::into_raw.
            drop(unsafe { CString::from_raw(p) });
        }
    }

    /// How many commits are renaming files now, and the signal that arrived
    /// meanwhile (0: none).
    static HOLDING: AtomicUsize = AtomicUsize::new(0);
    static HELD: AtomicI32 = AtomicI32::new(0);

    /// While one lives, an interrupt is held back: the handler only notes it, and
    /// the last `Hold` to go acts on it (removes the temporaries left, dies).
    pub(crate) struct Hold(());

    impl Hold {
        pub(crate) fn new() -> Hold {
            HOLDING.fetch_add(1, Ordering::SeqCst);
            Hold(())
        }
    }

    impl Drop for Hold {
        fn drop(&mut self) {
            if HOLDING.fetch_sub(1, Ordering::SeqCst) == 1 {
                let sig = HELD.swap(0, Ordering::SeqCst);
                if sig != 0 {
                    die(sig);
                }
            }
        }
    }

    extern "C" fn on_signal(sig: libc::c_int) {
        if HOLDING.load(Ordering::SeqCst) > 0 {
            HELD.store(sig, Ordering::SeqCst);
            // The Hold may have gone between the load and the store: then no one
            // would act on the signal, so act on it here.
            if HOLDING.load(Ordering::SeqCst) > 0 || HELD.swap(0, Ordering::SeqCst) == 0 {
                return;
            }
        }
        die(sig);
    }

    /// Remove every registered temporary and die of `sig` (async-signal-safe calls
    /// only).
    fn die(sig: libc::c_int) {
        for slot in &TEMPS {
            let p = slot.load(Ordering::SeqCst);
            if !p.is_null() {
                // SAFETY: p is a NUL-terminated path; unlink is async-signal-safe.
                unsafe { libc::unlink(p) };
            }
        }
        // SAFETY: restoring the default action and re-raising are async-signal-safe.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }

    pub(crate) fn install() {
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            // SAFETY: installing a handler that only makes async-signal-safe calls.
            unsafe { libc::signal(sig, handler) };
        }
    }
}

/// Make an interrupted process (Ctrl-C, SIGTERM, SIGHUP) remove the temporary
/// files of every uncommitted [`OutputSet`] before it dies, so that no partial
/// file is left behind. For programs (the `tetflip` binary); a library embedded
/// in another runtime (Python) leaves signals to its host. No effect off Unix.
pub fn remove_temporaries_on_interrupt() {
    #[cfg(unix)]
    interrupt::install();
}

/// Create a fresh temporary file `.NAME.tmp-PID-K` in `dir`, and its slot in
/// the interrupt table. The name is registered before the file is created, so
/// that no moment exists when an interrupt would leave it behind: unlinking a
/// name not created yet does nothing, and one that exists already is a stale
/// temporary of a dead process with this process's id.
fn create_temp(dir: &Path, name: &str) -> Result<(PathBuf, File, Option<usize>), Error> {
    let pid = std::process::id();
    let mut last = None;
    for k in 0..100u32 {
        let tmp = dir.join(format!(".{name}.tmp-{pid}-{k}"));
        #[cfg(unix)]
        let slot = interrupt::register(&tmp);
        #[cfg(not(unix))]
        let slot = None;
        match fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f, slot)),
            Err(e) => {
                #[cfg(unix)]
                if let Some(i) = slot {
                    interrupt::unregister(i);
                }
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    last = Some(e);
                } else {
                    return Err(Error::io("cannot create", &tmp, &e));
                }
            }
        }
    }
    let e = last.unwrap_or_else(|| std::io::Error::other("no free temporary name"));
    Err(Error::io("cannot create a temporary file in", dir, &e))
}

/// The longest field name written, in bytes (zip entry names, as `.npz` stores
/// fields, have a 16-bit length).
pub const MAX_FIELD_NAME: usize = 1024;

/// A mesh to write: points, tetrahedra and the fields that go with them.
#[derive(Clone, Copy, Debug)]
pub struct MeshData<'a> {
    /// Every point (vertices of the tetrahedra and any unused ones).
    pub points: &'a [Point],
    /// The tetrahedra, indices into `points`, positively oriented
    /// (`det[b−a, c−a, d−a] > 0`).
    pub tets: &'a [[u32; 4]],
    /// Per-point fields, one item per point each.
    pub point_data: &'a [Field],
    /// Per-tetrahedron fields, one item per tetrahedron each.
    pub cell_data: &'a [Field],
}

impl<'a> MeshData<'a> {
    /// A mesh without fields.
    pub fn new(points: &'a [Point], tets: &'a [[u32; 4]]) -> MeshData<'a> {
        MeshData {
            points,
            tets,
            point_data: &[],
            cell_data: &[],
        }
    }

    /// Check that every field has one item per point (or cell), at least one
    /// component, and a name that is non-empty, at most [`MAX_FIELD_NAME`] bytes
    /// long and not used twice.
    pub fn check(&self) -> Result<(), Error> {
        for (fields, items, what) in [
            (self.point_data, self.points.len(), "point"),
            (self.cell_data, self.tets.len(), "cell"),
        ] {
            for (k, f) in fields.iter().enumerate() {
                if f.name.trim().is_empty() {
                    return Err(Error::Input(format!("{what} field {k} has no name")));
                }
                if f.name.len() > MAX_FIELD_NAME {
                    return Err(Error::Input(format!(
                        "{what} field {k}'s name is {} bytes long (at most {MAX_FIELD_NAME})",
                        f.name.len()
                    )));
                }
                if f.components == 0 || f.values.len() % f.components != 0 || f.len() != items {
                    return Err(Error::Input(format!(
                        "{what} field \"{}\" has {} values of {} components, expected {items} {what}s",
                        f.name,
                        f.values.len(),
                        f.components
                    )));
                }
                if fields[..k].iter().any(|g| g.name == f.name) {
                    return Err(Error::Input(format!("two {what} fields are named \"{}\"", f.name)));
                }
            }
        }
        Ok(())
    }
}

/// The mesh formats [`MeshFiles`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// TetGen `NAME.node` + `NAME.ele` (+ `.neigh`, `.face` on request); text only, no fields.
    TetGen,
    /// VTK XML UnstructuredGrid `.vtu` ([`vtu`]).
    Vtu,
    /// Legacy VTK `.vtk`, version 4.2 ([`vtk`]).
    Vtk,
    /// Gmsh `.msh`, version 4.1 ([`gmsh`]).
    Gmsh,
    /// Medit `.mesh` ([`medit`]); text only, no fields.
    Medit,
    /// numpy `.npz` archive ([`npz`]); binary only.
    Npz,
}

impl MeshFormat {
    /// The format an output path's extension names (`.node`/`.ele`, `.vtu`, `.vtk`,
    /// `.msh`, `.mesh`, `.npz`, any case).
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        Some(match extension(path).as_str() {
            "node" | "ele" => MeshFormat::TetGen,
            "vtu" => MeshFormat::Vtu,
            "vtk" => MeshFormat::Vtk,
            "msh" => MeshFormat::Gmsh,
            "mesh" => MeshFormat::Medit,
            "npz" => MeshFormat::Npz,
            _ => return None,
        })
    }

    /// The encodings the format can be written in; the first is the default.
    pub fn encodings(self) -> &'static [Encoding] {
        use Encoding::*;
        match self {
            MeshFormat::TetGen | MeshFormat::Medit => &[Ascii],
            MeshFormat::Vtu => &[Binary, Zlib, Base64, Ascii],
            MeshFormat::Vtk | MeshFormat::Gmsh => &[Binary, Ascii],
            MeshFormat::Npz => &[Binary],
        }
    }

    fn name(self) -> &'static str {
        match self {
            MeshFormat::TetGen => "TetGen",
            MeshFormat::Vtu => ".vtu",
            MeshFormat::Vtk => ".vtk",
            MeshFormat::Gmsh => ".msh",
            MeshFormat::Medit => ".mesh",
            MeshFormat::Npz => ".npz",
        }
    }
}

/// How a mesh file stores its numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Native binary: `.vtu` appended raw, `.vtk` big-endian binary, `.msh` binary,
    /// `.npz`. The default where the format has it.
    Binary,
    /// `.vtu` only: appended raw binary, zlib-compressed.
    Zlib,
    /// `.vtu` only: inline base64 (pure text, valid XML).
    Base64,
    /// Text (shortest round-trip decimals).
    Ascii,
}

impl Encoding {
    /// The encoding's name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Binary => "binary",
            Encoding::Zlib => "zlib",
            Encoding::Base64 => "base64",
            Encoding::Ascii => "ascii",
        }
    }
}

/// Where, in which format and encoding a mesh is written: TetGen (`NAME.node` or
/// `NAME.ele`: the files `NAME.node`, `NAME.ele`, and on request `NAME.neigh`,
/// `NAME.face`), or one file of `.vtu`, `.vtk`, `.msh`, `.mesh` or `.npz`. The
/// format comes from the output path's extension unless [`MeshFiles::format`]
/// overrides it; the encoding is the format's default (binary where it has one)
/// unless [`MeshFiles::encoding`] chooses another.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshFiles {
    path: PathBuf,
    format: MeshFormat,
    encoding: Encoding,
    neigh: bool,
    face: bool,
}

impl MeshFiles {
    /// The files for output path `out`, with the TetGen extras `neigh` (the
    /// neighbour array) and `face` (the hull faces); checked before any work.
    pub fn new(out: &Path, neigh: bool, face: bool) -> Result<MeshFiles, Error> {
        let format = MeshFormat::from_path(out)
            .ok_or_else(|| unknown_type(out, "output", ".node, .ele, .vtu, .vtk, .msh, .mesh or .npz"))?;
        MeshFiles {
            path: out.to_path_buf(),
            format,
            encoding: format.encodings()[0],
            neigh,
            face,
        }
        .checked()
    }

    /// Write `format` whatever the extension (its default encoding unless
    /// [`MeshFiles::encoding`] follows).
    pub fn format(mut self, format: MeshFormat) -> Result<MeshFiles, Error> {
        self.format = format;
        self.encoding = format.encodings()[0];
        self.checked()
    }

    /// Write in `encoding`; an error if the format has no such encoding.
    pub fn encoding(mut self, encoding: Encoding) -> Result<MeshFiles, Error> {
        self.encoding = encoding;
        self.checked()
    }

    /// The format written.
    pub fn mesh_format(&self) -> MeshFormat {
        self.format
    }

    /// The encoding written.
    pub fn mesh_encoding(&self) -> Encoding {
        self.encoding
    }

    fn checked(self) -> Result<MeshFiles, Error> {
        if self.format != MeshFormat::TetGen && (self.neigh || self.face) {
            return Err(Error::Input(
                "--neigh and --face need TetGen output (.node or .ele)".into(),
            ));
        }
        if !self.format.encodings().contains(&self.encoding) {
            let names: Vec<&str> = self.format.encodings().iter().map(|e| e.name()).collect();
            return Err(Error::Input(format!(
                "{} output cannot be written as {}; it can be: {}",
                self.format.name(),
                self.encoding.name(),
                names.join(", ")
            )));
        }
        Ok(self)
    }

    /// Write the mesh, all or nothing: `mesh` (its tetrahedra positively
    /// oriented, its fields checked by [`MeshData::check`]), the tetrahedra's
    /// `neighbors` (for `.neigh`) and the `hull` faces oriented outwards (for
    /// `.face`). Formats without fields (TetGen, Medit) leave them out. Returns
    /// the paths written.
    pub fn write(&self, mesh: &MeshData<'_>, neighbors: &[[u32; 4]], hull: &[[u32; 3]]) -> Result<Vec<PathBuf>, Error> {
        mesh.check()?;
        let mut out = OutputSet::new();
        let mut paths = Vec::new();
        let binary = self.encoding != Encoding::Ascii;
        let path = self.path.clone();
        let mut one = |out: &mut OutputSet, f: &dyn Fn(&mut BufWriter<File>) -> std::io::Result<()>| {
            let r = out.write(&path, f);
            paths.push(path.clone());
            r
        };
        match self.format {
            MeshFormat::TetGen => {
                let stem = self.path.with_extension("");
                let mut file =
                    |out: &mut OutputSet, p: PathBuf, f: &dyn Fn(&mut BufWriter<File>) -> std::io::Result<()>| {
                        let r = out.write(&p, f);
                        paths.push(p);
                        r
                    };
                file(&mut out, with_ext(&stem, "node"), &|w| {
                    tetgen::write_node(w, mesh.points)
                })?;
                file(&mut out, with_ext(&stem, "ele"), &|w| tetgen::write_ele(w, mesh.tets))?;
                if self.neigh {
                    file(&mut out, with_ext(&stem, "neigh"), &|w| {
                        tetgen::write_neigh(w, neighbors)
                    })?;
                }
                if self.face {
                    file(&mut out, with_ext(&stem, "face"), &|w| tetgen::write_face(w, hull))?;
                }
            }
            MeshFormat::Vtu => {
                let enc = match self.encoding {
                    Encoding::Binary => vtu::VtuEncoding::Raw,
                    Encoding::Zlib => vtu::VtuEncoding::RawZlib,
                    Encoding::Base64 => vtu::VtuEncoding::Base64,
                    Encoding::Ascii => vtu::VtuEncoding::Ascii,
                };
                one(&mut out, &|w| vtu::write(w, mesh, enc))?
            }
            MeshFormat::Vtk => one(&mut out, &|w| vtk::write(w, mesh, binary))?,
            MeshFormat::Gmsh => one(&mut out, &|w| gmsh::write(w, mesh, binary))?,
            MeshFormat::Medit => one(&mut out, &|w| medit::write(w, mesh))?,
            MeshFormat::Npz => one(&mut out, &|w| npz::write(w, mesh))?,
        }
        out.commit()?;
        Ok(paths)
    }
}

/// The error for a file whose extension names no format of this kind
/// (`what`: "output", "mesh"; `choices`: the extensions that do).
pub fn unknown_type(path: &Path, what: &str, choices: &str) -> Error {
    let ext = extension(path);
    let shown = if ext.is_empty() {
        "(no extension)".to_string()
    } else {
        format!("\".{ext}\"")
    };
    Error::Input(format!(
        "{}: unknown {what} type {shown}; use {choices}",
        path.display()
    ))
}

/// `stem` + `.ext` (keeping any dots already in the stem's file name).
fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_os_string();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_strip_comments_and_blanks() {
        let p = Path::new("x.txt");
        let text = b"# header\n\n 1 2 3 # trailing\r\n   \n4 5 6\n";
        let got: Vec<_> = content_lines(p, text).collect::<Result<_, _>>().unwrap();
        assert_eq!(got, vec![(3, "1 2 3"), (5, "4 5 6")]);
    }

    #[test]
    fn invalid_utf8_is_located() {
        let p = Path::new("x.txt");
        let text = b"1 2 3\n\xff\xfe 1 2\n";
        let err = content_lines(p, text).collect::<Result<Vec<_>, _>>().unwrap_err();
        assert_eq!(err, Error::Input("x.txt:2: invalid UTF-8".into()));
    }

    #[test]
    fn floats_round_trip() {
        for v in [
            0.1,
            1.0,
            -0.0,
            1e-300,
            1e300,
            123456.789,
            f64::MIN_POSITIVE,
            2.0f64.sqrt(),
        ] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
    }

    const PTS: [Point; 5] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    const TETS: [[u32; 4]; 2] = [[0, 1, 2, 3], [1, 2, 3, 4]];

    #[test]
    fn mesh_files_formats_and_encodings() {
        let dir = tempfile::tempdir().unwrap();
        let p = |name: &str| dir.path().join(name);
        let f = MeshFiles::new(&p("m.VTU"), false, false).unwrap();
        assert_eq!(
            (f.mesh_format(), f.mesh_encoding()),
            (MeshFormat::Vtu, Encoding::Binary)
        );
        let f = MeshFiles::new(&p("m.mesh"), false, false).unwrap();
        assert_eq!(
            (f.mesh_format(), f.mesh_encoding()),
            (MeshFormat::Medit, Encoding::Ascii)
        );
        let e = MeshFiles::new(&p("m.npz"), false, false)
            .unwrap()
            .encoding(Encoding::Ascii)
            .unwrap_err();
        assert_eq!(
            e,
            Error::Input(".npz output cannot be written as ascii; it can be: binary".into())
        );
        let e = MeshFiles::new(&p("m.msh"), true, false).unwrap_err();
        assert!(e.to_string().contains("need TetGen output"), "{e}");
        assert!(MeshFiles::new(&p("m.obj"), false, false)
            .unwrap_err()
            .to_string()
            .contains("unknown output type"));
        // An explicit format: TetGen files named after the stem.
        let f = MeshFiles::new(&p("m.vtu"), false, false)
            .unwrap()
            .format(MeshFormat::TetGen)
            .unwrap();
        let written = f.write(&MeshData::new(&PTS, &TETS), &[], &[]).unwrap();
        assert_eq!(written, vec![p("m.node"), p("m.ele")]);
    }

    #[test]
    fn fields_are_checked_before_anything_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("m.vtk");
        let files = MeshFiles::new(&out, false, false).unwrap();
        let short = [Field::new("rgb", 3, vec![0.0; 12])];
        let mesh = MeshData {
            point_data: &short,
            ..MeshData::new(&PTS, &TETS)
        };
        let e = files.write(&mesh, &[], &[]).unwrap_err().to_string();
        assert_eq!(
            e,
            "point field \"rgb\" has 12 values of 3 components, expected 5 points"
        );
        let twice = [Field::new("q", 1, vec![1.0, 2.0]), Field::new("q", 1, vec![1.0, 2.0])];
        let mesh = MeshData {
            cell_data: &twice,
            ..MeshData::new(&PTS, &TETS)
        };
        assert!(files
            .write(&mesh, &[], &[])
            .unwrap_err()
            .to_string()
            .contains("two cell fields"));
        let unnamed = [Field::new(" ", 1, vec![1.0, 2.0])];
        let mesh = MeshData {
            cell_data: &unnamed,
            ..MeshData::new(&PTS, &TETS)
        };
        assert!(files
            .write(&mesh, &[], &[])
            .unwrap_err()
            .to_string()
            .contains("has no name"));
        let long = [Field::new("n".repeat(70_000), 1, vec![1.0, 2.0])];
        let mesh = MeshData {
            cell_data: &long,
            ..MeshData::new(&PTS, &TETS)
        };
        let e = files.write(&mesh, &[], &[]).unwrap_err().to_string();
        assert_eq!(e, "cell field 0's name is 70000 bytes long (at most 1024)");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn every_format_writes_with_fields() {
        let dir = tempfile::tempdir().unwrap();
        let pd = [Field::new("rgb", 3, (0..15).map(f64::from).collect())];
        let cd = [Field::new("volume", 1, vec![1.0 / 6.0, 0.5])];
        let mesh = MeshData {
            points: &PTS,
            tets: &TETS,
            point_data: &pd,
            cell_data: &cd,
        };
        for ext in ["vtu", "vtk", "msh", "mesh", "npz", "ele"] {
            let format = MeshFormat::from_path(Path::new(&format!("x.{ext}"))).unwrap();
            for &enc in format.encodings() {
                let out = dir.path().join(format!("{}/m.{ext}", enc.name()));
                let files = MeshFiles::new(&out, false, false).unwrap().encoding(enc).unwrap();
                let written = files.write(&mesh, &[], &[]).unwrap();
                let bytes = fs::read(&written[0]).unwrap();
                assert!(!bytes.is_empty(), "{ext} {enc:?}");
                let has = |s: &str| bytes.windows(s.len()).any(|w| w == s.as_bytes());
                if matches!(
                    format,
                    MeshFormat::Vtu | MeshFormat::Vtk | MeshFormat::Gmsh | MeshFormat::Npz
                ) {
                    assert!(has("rgb") && has("volume"), "{ext} {enc:?}");
                } else {
                    assert!(!has("rgb") && !has("volume"), "{ext} {enc:?}");
                }
                if format == MeshFormat::Vtu {
                    let m = vtu::read_vtu(&out).unwrap();
                    assert_eq!(
                        (m.points.as_slice(), m.tets.as_slice()),
                        (&PTS[..], &TETS[..]),
                        "{enc:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn output_set_is_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("sub/a.txt");
        let b = dir.path().join("sub/b.txt");
        {
            let mut set = OutputSet::new();
            set.write(&a, |w| w.write_all(b"a")).unwrap();
            let err = set.write(&b, |_| Err(std::io::Error::other("boom")));
            assert!(matches!(err, Err(Error::Io(_))));
        }
        let left: Vec<_> = fs::read_dir(dir.path().join("sub")).unwrap().collect();
        assert!(left.is_empty(), "leftovers: {left:?}");
        let mut set = OutputSet::new();
        set.write(&a, |w| w.write_all(b"a")).unwrap();
        set.write(&b, |w| w.write_all(b"b")).unwrap();
        assert!(!a.exists());
        set.commit().unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"a");
        assert_eq!(fs::read(&b).unwrap(), b"b");
        assert_eq!(fs::read_dir(dir.path().join("sub")).unwrap().count(), 2);
    }
}
