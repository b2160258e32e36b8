use std::process::ExitCode;

fn main() -> ExitCode {
    riedel::cli::main()
}
