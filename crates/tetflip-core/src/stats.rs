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
    /// TIM: seconds for the whole construction.
    pub tim: f64,
}
