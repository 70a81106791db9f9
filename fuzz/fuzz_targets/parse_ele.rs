//! Fuzz target: the TetGen .ele parser on arbitrary bytes (node base and point
//! count from the first two bytes). Every tetrahedron it returns names existing
//! points; otherwise an error naming the file; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let (base, n) = ((data[0] & 1) as u64, data[1] as usize);
    match tetflip_io::tetgen::parse_ele(Path::new("fuzz.ele"), &data[2..], base, n) {
        Ok(tets) => assert!(tets.iter().flatten().all(|&v| (v as usize) < n)),
        Err(e) => assert!(e.to_string().starts_with("fuzz.ele"), "{e}"),
    }
});
