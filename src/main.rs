//! The `bolus` executable; see `bolus --help`.

fn main() {
    bolus::malloc::fix_mmap_threshold();
    std::process::exit(bolus::cli::main());
}
