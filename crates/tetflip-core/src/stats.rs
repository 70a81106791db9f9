//! The counters of a construction, and the one list of their names.

/// The counters of §7 of the paper, plus bookkeeping about the input.
///
/// `lop + ltp + ntf` is the number of faces taken off the stack and tested.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Algorithm that produced the triangulation.
    pub algorithm: &'static str,
    /// Number of input points.
    pub n_input: usize,
    /// Number of distinct points (vertices).
    pub n_vertices: usize,
    /// Number of input points merged into an earlier identical point.
    pub n_duplicates: usize,
    /// NTET: tetrahedra.
    pub ntet: usize,
    /// NFAC: faces (interior and boundary).
    pub nfac: usize,
    /// NBFC: boundary faces.
    pub nbfc: usize,
    /// LOP: faces found locally optimal when tested.
    pub lop: u64,
    /// LTP: applications of the local transformation procedure (a 4-4 swap counts once).
    pub ltp: u64,
    /// NTF: faces found non-locally optimal and non-transformable when tested.
    pub ntf: u64,
    /// Of LTP: 2-3 flips.
    pub flips23: u64,
    /// Of LTP: 3-2 flips.
    pub flips32: u64,
    /// Of LTP: 2-2 flips on the hull.
    pub flips22: u64,
    /// Of LTP: simultaneous 4-4 flips.
    pub flips44: u64,
    /// Faces re-pushed by the final sweep (see `trsph::Trsph::sweep`); 0 when the
    /// paper's statement (D) already left nothing to do.
    pub nsweep: u64,
    /// TInit: seconds spent sorting and building the preliminary tetrahedra (step (A)).
    pub tinit: f64,
    /// TIM: seconds for the whole construction, the final sweep included.
    pub tim: f64,
    /// Of TIM: seconds of the final sweep (`trsph::Trsph::sweep`), which the
    /// paper's algorithms do not have; `tim − tsweep` is the paper's TIM. 0 for
    /// the fast engines.
    pub tsweep: f64,
}

/// A counter's or certificate entry's value, for writers that do not know the
/// field list (the CLI's JSON, Python's dicts, the experiment report).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A name.
    Str(&'static str),
    /// A count.
    Int(u64),
    /// Seconds, or a measure.
    Float(f64),
    /// A yes or no.
    Bool(bool),
}

/// One named entry of [`Stats::fields`] or [`crate::Certificate::fields`].
pub type Field = (&'static str, Value);

impl Stats {
    /// Every counter under its name, in a fixed order: the one field list that
    /// every writer reads.
    pub fn fields(&self) -> [Field; 18] {
        use Value::{Float, Int, Str};
        [
            ("algorithm", Str(self.algorithm)),
            ("n_input", Int(self.n_input as u64)),
            ("n_vertices", Int(self.n_vertices as u64)),
            ("n_duplicates", Int(self.n_duplicates as u64)),
            ("ntet", Int(self.ntet as u64)),
            ("nfac", Int(self.nfac as u64)),
            ("nbfc", Int(self.nbfc as u64)),
            ("lop", Int(self.lop)),
            ("ltp", Int(self.ltp)),
            ("ntf", Int(self.ntf)),
            ("flips23", Int(self.flips23)),
            ("flips32", Int(self.flips32)),
            ("flips22", Int(self.flips22)),
            ("flips44", Int(self.flips44)),
            ("nsweep", Int(self.nsweep)),
            ("tinit", Float(self.tinit)),
            ("tim", Float(self.tim)),
            ("tsweep", Float(self.tsweep)),
        ]
    }
}
