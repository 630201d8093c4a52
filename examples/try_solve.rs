fn main() {
    let path = std::env::args().nth(1).unwrap();
    let p = trackopt::problem::Problem::from_file(std::path::Path::new(&path)).unwrap();
    let spec = trackopt::opt::spec::OptSpec::from_problem(p).unwrap();
    let t = std::time::Instant::now();
    let s = trackopt::opt::solve::solve(&spec, &|| {}).unwrap();
    println!("time {:?}", t.elapsed());
    println!("{:?} obj {} stats {:?}", s.status, s.objective, s.stats);
    for b in &s.branches {
        println!("{:?}", b);
    }
    for c in &s.constraints {
        println!("{:?}", c);
    }
    for v in &s.variables {
        println!("{:?}", v);
    }
    println!("{:?}", s.design);
}
