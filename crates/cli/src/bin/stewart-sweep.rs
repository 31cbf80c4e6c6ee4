//! The `stewart-sweep` command (see the library's docs for what it does and its exit
//! statuses).

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(stewart_sweep::main(std::env::args_os()))
}
