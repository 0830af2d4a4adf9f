fn main() -> std::process::ExitCode {
    covalid::cli::main()
}
