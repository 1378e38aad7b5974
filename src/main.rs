fn main() {
    std::process::exit(soft_skin::cli::main());
}
