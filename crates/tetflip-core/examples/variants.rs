//! Quick look at TRSPH2/3 and TRMMSA1/2/3 on the 60 problems of §7.
//! Run: cargo run --release -p tetflip-core --example variants
use tetflip_core::certificate::certify;
use tetflip_core::geometry::solid_angle::msa;
use tetflip_core::improve;
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::{triangulate, Algorithm, Criterion, Options};

fn main() {
    let algs = [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3];
    let mut nondel = [0; 3];
    for k in 1..=12u8 {
        for n in paper_sizes(k) {
            let pts = problems::generate(k, n, default_seed(k, n));
            let mut line = format!("P{k:<2} {n:>4}");
            for (i, &a) in algs.iter().enumerate() {
                let t = triangulate(&pts, &Options::new(a).criterion(Criterion::Sphere)).unwrap();
                let c = certify(&pts, &t.tets);
                assert!(c.valid && c.pseudo_locally_optimal);
                if !c.delaunay {
                    nondel[i] += 1;
                }
                line += &format!(
                    " | {} nlo {:>3} ltp {:>5}",
                    a.name(),
                    c.non_locally_optimal,
                    t.stats.ltp
                );
            }
            let de = triangulate(&pts, &Options::new(Algorithm::Trsph1).criterion(Criterion::Sphere)).unwrap();
            let msade = msa(&pts, &de.tets);
            let m3a = improve(&pts, &de.tets, Criterion::SolidAngle).unwrap();
            let mut ms = Vec::new();
            for &a in &algs {
                let t = triangulate(&pts, &Options::new(a).criterion(Criterion::SolidAngle)).unwrap();
                assert!(certify(&pts, &t.tets).valid);
                ms.push(msa(&pts, &t.tets));
            }
            line += &format!(
                " | MSA1 {:.7} MSA2 {:.7} MSA3 {:.7} MSADe1 {:.7} MSA3a {:.7}",
                ms[0],
                ms[1],
                ms[2],
                msade,
                msa(&pts, &m3a.tets)
            );
            println!("{line}");
        }
    }
    println!(
        "non-Delaunay: trsph1 {} trsph2 {} trsph3 {}",
        nondel[0], nondel[1], nondel[2]
    );
}
