fn main() {
    let threads: usize = std::env::args().nth(1).map_or(1, |s| s.parse().unwrap());
    for case in rheolab::bench::Case::ALL {
        let m = rheolab::bench::rheolab(case, threads, 1);
        println!("{m:?}");
    }
}
