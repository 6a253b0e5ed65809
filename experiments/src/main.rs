//! The `tisim` command; see the library's documentation for the commands.

fn main() -> std::process::ExitCode {
    tisim::cli::main()
}
