//! Fuzz target: the VTK .vtu reader on arbitrary bytes: a mesh whose tetrahedra
//! name existing points, or an error naming the file; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match tetflip_io::vtu::parse_vtu(Path::new("fuzz.vtu"), data) {
        Ok(m) => assert!(m.tets.iter().flatten().all(|&v| (v as usize) < m.n_points)),
        Err(e) => assert!(e.to_string().starts_with("fuzz.vtu"), "{e}"),
    }
});
