fn main() {
    let threads: usize = std::env::args().nth(1).map_or(1, |s| s.parse().unwrap());
    let case = if std::env::args().nth(2).as_deref() == Some("e") { rheolab::bench::Case::SphElastic } else { rheolab::bench::Case::Sph };
    let m = rheolab::bench::rheolab(case, threads, 1);
    println!("{} {:.3e}", m.case, m.particle_steps_per_s);
}
