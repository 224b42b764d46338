#[test]
fn scratch() {
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    pool.install(|| {
        let r = bolus::verify::amr::moving::run(true, 1.2);
        println!("{r:?}");
    });
}
