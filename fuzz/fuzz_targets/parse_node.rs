//! Fuzz target: the node point-file parser on arbitrary bytes. It must return a
//! point set of finite coordinates or an error naming the file, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match tetflip_io::points::parse_node(Path::new("fuzz.in"), data) {
        Ok(set) => assert!(set.points.iter().flatten().all(|x| x.is_finite())),
        Err(e) => assert!(e.to_string().starts_with("fuzz.in"), "{e}"),
    }
});
